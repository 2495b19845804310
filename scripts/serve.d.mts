// Types of scripts/serve.mjs, for the TypeScript tests that start the server.
import type { Server } from 'node:http';
export function serveStatic(root: string, port?: number): Promise<{ server: Server; url: string }>;
