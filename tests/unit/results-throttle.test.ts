// The redraw throttle of the live results (web/results-throttle.ts): the first request draws at
// once, a burst of requests (one per evaluation) gives one more drawing at the end of the
// interval, and an explicit run draws at once and cancels the pending one.

import { afterEach, beforeEach, describe, expect, it, vi } from 'vitest';
import { Throttle } from '../../web/results-throttle';

describe('Throttle', () => {
  beforeEach(() => vi.useFakeTimers({ now: 1_000_000 }));
  afterEach(() => vi.useRealTimers());

  it('draws at most twice a second for a burst of 50 requests in 1.2 s', () => {
    let drawings = 0;
    const throttle = new Throttle(500, () => (drawings += 1));
    throttle.request();
    expect(drawings).toBe(1);
    for (let k = 0; k < 49; k += 1) {
      vi.advanceTimersByTime(24);
      throttle.request();
    }
    // 49 × 24 ms = 1176 ms after the first drawing: drawings at 0, 500 and 1000 ms, one pending.
    expect(drawings).toBe(3);
    expect(throttle.pending).toBe(true);
    vi.advanceTimersByTime(500);
    expect(drawings).toBe(4);
    expect(throttle.pending).toBe(false);
  });

  it('draws at once after a quiet interval, and run() cancels the pending drawing', () => {
    let drawings = 0;
    const throttle = new Throttle(500, () => (drawings += 1));
    throttle.request();
    vi.advanceTimersByTime(100);
    throttle.request();
    expect(drawings).toBe(1);
    throttle.run();
    expect(drawings).toBe(2);
    vi.advanceTimersByTime(1000);
    expect(drawings).toBe(2);
    throttle.request();
    expect(drawings).toBe(3);
  });
});
