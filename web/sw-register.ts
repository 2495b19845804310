// Registers the service worker (dist/sw.js, written by the `railopt-offline` plugin of
// vite.config.ts from web/sw.js) that makes the built page work offline once loaded. Only in a
// production build served over http(s): the vite dev server has no sw.js, and file:// pages and
// unit tests have no service workers. A registration that fails leaves the page working online
// and says so in the console as a warning (not an error: nothing the user has asked for broke).

/**
 * Registers dist/sw.js. `onUpdate` is called when a newer build took over a page that an older
 * build's cache served (the page on screen is the old build until it is reloaded).
 */
export function registerServiceWorker(onUpdate?: () => void): void {
  if (!import.meta.env.PROD) return;
  if (!('serviceWorker' in navigator)) return;
  if (location.protocol !== 'http:' && location.protocol !== 'https:') return;
  const servedByCache = navigator.serviceWorker.controller !== null;
  navigator.serviceWorker.addEventListener('controllerchange', () => {
    if (servedByCache) onUpdate?.();
  });
  navigator.serviceWorker.register(new URL('./sw.js', location.href), { scope: './' }).catch((error: unknown) => {
    console.warn(`railopt works online only: the offline cache could not be set up (${error instanceof Error ? error.message : String(error)})`);
  });
}
