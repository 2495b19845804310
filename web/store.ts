// Persistence of study runs: every StudyRecord (web/records.ts) lives in the
// IndexedDB database `railopt`, object store `studies`, keyed by `StudyRecord.key` — the FNV-1a
// 64-bit hash of the study text with its whitespace normalised (JSON.parse → JSON.stringify), so
// the same study opened from a link, a file or the editor finds its run again.
//
// The run writes the whole record (study, design, weights, GLODS state, evaluations, status) in
// one `put`, that is one IndexedDB transaction, after every evaluation that arrives: the stored
// GLODS state and the stored evaluations always agree, and a reload or a closed tab loses at most
// the evaluations still in flight (which the resumed run makes again). `put` resolves when its
// transaction has completed, with durability "strict" (flushed, not only handed to the browser):
// the run tells GLODS its next value only then (web/study-run.ts).
//
// `put` copies the record when it is called (IndexedDB's structured clone happens inside the
// call, and the transactions of one store run in the order they were opened), so the caller may
// go on changing its record at once, and successive writes land in the order they were made.
// FNV-1a rather than SHA-256: crypto.subtle exists only in secure contexts, and a static page may
// be served over plain HTTP; the key only has to tell studies apart, not resist an attacker.

import type { StudyRecord } from './records';

export const DATABASE = 'railopt';
export const STORE = 'studies';
const VERSION = 1;

/** Where study records are kept. */
export interface StudyStore {
  /** The record of `key`, or null. */
  get(key: string): Promise<StudyRecord | null>;
  /** Writes the whole record in one transaction; the record is copied during the call. */
  put(record: StudyRecord): Promise<void>;
  delete(key: string): Promise<void>;
  /** Every stored record, most recently updated first. */
  list(): Promise<StudyRecord[]>;
}

/** FNV-1a 64-bit of the UTF-8 bytes of `text`, as 16 hex digits. */
export function fnv1a64(text: string): string {
  const bytes = new TextEncoder().encode(text);
  // Two 32-bit halves with Math.imul: prime 0x100000001b3 = 2^40 + 0x1b3.
  let high = 0xcbf29ce4;
  let low = 0x84222325;
  for (const byte of bytes) {
    low ^= byte;
    // (high, low) * (0x100, 0x000001b3): low part 0x1b3 times both halves, plus 2^40 = high += low << 8.
    const lowProduct = (low & 0xffff) * 0x1b3;
    const lowCarry = (low >>> 16) * 0x1b3 + (lowProduct >>> 16);
    const newLow = ((lowCarry & 0xffff) << 16) | (lowProduct & 0xffff);
    const newHigh = (Math.imul(high, 0x1b3) + (lowCarry >>> 16) + (low << 8)) | 0;
    low = newLow >>> 0;
    high = newHigh >>> 0;
  }
  return high.toString(16).padStart(8, '0') + low.toString(16).padStart(8, '0');
}

/** The key of a study: the hash of its text with the whitespace normalised (the text if it is not JSON). */
export function studyKey(text: string): string {
  let normal = text;
  try {
    normal = JSON.stringify(JSON.parse(text));
  } catch {
    // Not JSON: the text as it is (such a study never validates, but still gets a key).
  }
  return fnv1a64(normal);
}

function requestDone<T>(request: IDBRequest<T>): Promise<T> {
  return new Promise((resolve, reject) => {
    request.onsuccess = () => resolve(request.result);
    request.onerror = () => reject(request.error ?? new Error('IndexedDB request failed'));
  });
}

function transactionDone(transaction: IDBTransaction): Promise<void> {
  return new Promise((resolve, reject) => {
    transaction.oncomplete = () => resolve();
    transaction.onerror = () => reject(transaction.error ?? new Error('IndexedDB transaction failed'));
    transaction.onabort = () => reject(transaction.error ?? new Error('IndexedDB transaction aborted'));
  });
}

/** The records in IndexedDB. */
export class IndexedDbStore implements StudyStore {
  private constructor(private readonly db: IDBDatabase) {}

  /** Opens (creating on first use) the `railopt` database. */
  static async open(name: string = DATABASE, factory: IDBFactory = globalThis.indexedDB): Promise<IndexedDbStore> {
    if (!factory) throw new Error('this browser has no IndexedDB: study runs cannot be stored');
    const request = factory.open(name, VERSION);
    request.onupgradeneeded = () => {
      const db = request.result;
      if (!db.objectStoreNames.contains(STORE)) db.createObjectStore(STORE, { keyPath: 'key' });
    };
    const db = await requestDone(request);
    // Another tab upgrading the database: let it, this tab's writes fail visibly afterwards.
    db.onversionchange = () => db.close();
    return new IndexedDbStore(db);
  }

  async get(key: string): Promise<StudyRecord | null> {
    const transaction = this.db.transaction(STORE, 'readonly');
    const found = await requestDone(transaction.objectStore(STORE).get(key) as IDBRequest<StudyRecord | undefined>);
    return found ?? null;
  }

  put(record: StudyRecord): Promise<void> {
    try {
      const transaction = this.db.transaction(STORE, 'readwrite', { durability: 'strict' });
      transaction.objectStore(STORE).put(record);
      return transactionDone(transaction);
    } catch (error) {
      return Promise.reject(error instanceof Error ? error : new Error(String(error)));
    }
  }

  delete(key: string): Promise<void> {
    const transaction = this.db.transaction(STORE, 'readwrite');
    transaction.objectStore(STORE).delete(key);
    return transactionDone(transaction);
  }

  async list(): Promise<StudyRecord[]> {
    const transaction = this.db.transaction(STORE, 'readonly');
    const all = await requestDone(transaction.objectStore(STORE).getAll() as IDBRequest<StudyRecord[]>);
    return all.sort((a, b) => b.updated - a.updated);
  }

  close(): void {
    this.db.close();
  }
}

/** Records in memory, copied in and out as IndexedDB does (for tests, and when IndexedDB is missing). */
export class MemoryStore implements StudyStore {
  private readonly records = new Map<string, StudyRecord>();
  /** Number of `put` calls so far. */
  puts = 0;

  async get(key: string): Promise<StudyRecord | null> {
    const found = this.records.get(key);
    return found ? structuredClone(found) : null;
  }

  put(record: StudyRecord): Promise<void> {
    this.records.set(record.key, structuredClone(record));
    this.puts += 1;
    return Promise.resolve();
  }

  async delete(key: string): Promise<void> {
    this.records.delete(key);
  }

  async list(): Promise<StudyRecord[]> {
    return [...this.records.values()].map((r) => structuredClone(r)).sort((a, b) => b.updated - a.updated);
  }
}
