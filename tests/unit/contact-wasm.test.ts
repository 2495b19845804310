// The contact view's worker methods (contact_geometry, rolling_radius_difference) on the real
// railopt wasm in Node, through the Dispatcher as the page calls them. Physics checked on the
// paper's pair (S1002 wheel on 54E1 rail at 1:40, 1435 mm gauge, r0 = 0.45 m, paper §2.3):
//   - symmetric pair centred: equal rolling radii on both wheels, Δr = 0, zero roll;
//   - Δr(y) odd in y, and zero at y = 0;
//   - at +8 mm (beyond the ≈ 7 mm flangeway clearance of S1002/54E1, reference data §5) the
//     left wheel's flange touches and the right wheel runs on its tread; mirrored at −8 mm;
//   - the equivalent conicity at 3 mm is the one the native `railopt conicity` prints
//     (determinism rule: same numbers natively and in wasm), and in the 0.1–0.3 range the
//     native suite asserts for new S1002/54E1 (crate/tests/contact_cli.rs).

import { execFileSync } from 'node:child_process';
import { existsSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { beforeAll, describe, expect, it } from 'vitest';
import { Dispatcher } from '../../worker/dispatch';
import { loadSolver } from '../../worker/load';
import type { ContactGeometry, Method, Params, Result, RollingRadiusCurve } from '../../worker/protocol';
import { parseMillimetres, touches } from '../../web/contact';

const ROOT = path.resolve(import.meta.dirname, '../..');
const WASM = path.join(ROOT, 'worker', 'pkg', 'railopt_bg.wasm');
const NATIVE = path.join(ROOT, 'target', 'debug', 'railopt');

let dispatcher: Dispatcher;
let nextId = 1;
let study = '';

async function call<M extends Method>(method: M, params: Params<M>): Promise<Result<M>> {
  const reply = await dispatcher.handle({ id: nextId++, method, params });
  if (!reply.ok) throw new Error(`${method}: ${reply.error.message}`);
  return reply.result as Result<M>;
}

beforeAll(async () => {
  if (!existsSync(WASM)) throw new Error(`${WASM} is missing: run "npm run build" first`);
  const module = await WebAssembly.compile(readFileSync(WASM));
  dispatcher = new Dispatcher(loadSolver);
  await call('init', { module });
  study = await call('default_study', {});
});

describe('contact_geometry on the real solver', () => {
  it('centred: both wheels on their treads with equal rolling radii, Δr = 0, no roll', async () => {
    const g: ContactGeometry = await call('contact_geometry', { study, lateral_shift_m: 0 });
    expect(touches(g.left_tread), `left tread gap ${g.left_tread.gap} m`).toBe(true);
    expect(touches(g.right_tread), `right tread gap ${g.right_tread.gap} m`).toBe(true);
    expect(touches(g.left_flange) || touches(g.right_flange)).toBe(false);
    const dr = g.left_tread.rolling_radius - g.right_tread.rolling_radius;
    expect(Math.abs(dr), `r_left ${g.left_tread.rolling_radius} m, r_right ${g.right_tread.rolling_radius} m`).toBeLessThan(1e-9);
    expect(Math.abs(g.rest.radius_difference), `Δr ${g.rest.radius_difference} m`).toBeLessThan(1e-9);
    expect(Math.abs(g.rest.roll), `roll ${g.rest.roll} rad`).toBeLessThan(1e-9);
    // Nominal rolling radius 0.45 m (paper): the tape-circle contact is within a millimetre of it.
    expect(Math.abs(g.left_tread.rolling_radius - 0.45), `r ${g.left_tread.rolling_radius} m vs 0.45 m`).toBeLessThan(1e-3);
    // Drawn profiles: the left ones at y > 0, the right ones mirrored (symmetric pair).
    for (const [name, points] of Object.entries({ lw: g.left_wheel, rw: g.right_wheel, lr: g.left_rail, rr: g.right_rail })) {
      expect(points.length, name).toBeGreaterThan(50);
    }
    expect(g.left_rail.every(([y]) => y > 0.6 && y < 0.85)).toBe(true);
    expect(g.right_rail.every(([y]) => y < -0.6 && y > -0.85)).toBe(true);
    g.left_rail.forEach(([y, z], i) => {
      const [ym, zm] = g.right_rail[i]!;
      expect(Math.abs(y + ym) + Math.abs(z - zm), `rail point ${i}`).toBeLessThan(1e-12);
    });
  });

  it('at +8 mm the left flange touches and the right wheel stays on its tread; mirrored at −8 mm', async () => {
    const left: ContactGeometry = await call('contact_geometry', { study, lateral_shift_m: 0.008 });
    expect(touches(left.left_flange), `left flange gap ${left.left_flange.gap} m`).toBe(true);
    expect(touches(left.right_tread), `right tread gap ${left.right_tread.gap} m`).toBe(true);
    expect(touches(left.right_flange)).toBe(false);
    // Flange contact angle: steep (S1002 flange flank ≈ 70°; > 45° at the first flange touch).
    const flangeAngle = (left.left_flange.contact_angle * 180) / Math.PI;
    expect(flangeAngle, `flange contact angle ${flangeAngle}°`).toBeGreaterThan(45);
    // The flange contact is on a larger radius than the tread contact of the other wheel.
    expect(left.rest.radius_difference, `Δr ${left.rest.radius_difference} m`).toBeGreaterThan(0.005);
    const right: ContactGeometry = await call('contact_geometry', { study, lateral_shift_m: -0.008 });
    expect(touches(right.right_flange)).toBe(true);
    expect(touches(right.left_tread)).toBe(true);
    expect(Math.abs(right.rest.radius_difference + left.rest.radius_difference), 'Δr(−y) = −Δr(y)').toBeLessThan(1e-12);
  });

  it('refuses a shift outside ±20 mm with a message naming it', async () => {
    await expect(call('contact_geometry', { study, lateral_shift_m: 0.03 })).rejects.toThrow(/lateral_shift_m/);
  });
});

describe('rolling_radius_difference on the real solver', () => {
  it('Δr(y) is odd, zero at the centre, and grows through the flange jump', async () => {
    const c: RollingRadiusCurve = await call('rolling_radius_difference', { study, amplitude_m: 0.003 });
    const n = c.lateral_shift_m.length;
    expect(n).toBe(81);
    const centre = c.lateral_shift_m.indexOf(0);
    expect(centre).toBe(40);
    expect(c.radius_difference_m[centre]).toBe(0);
    for (let i = 0; i < n; i++) {
      const a = c.radius_difference_m[i]!;
      const b = c.radius_difference_m[n - 1 - i]!;
      expect(Math.abs(a + b), `Δr(${c.lateral_shift_m[i]}) ${a} vs Δr(${c.lateral_shift_m[n - 1 - i]}) ${b}`).toBeLessThan(1e-9);
    }
    // At +10 mm the left wheel is on its flange (the jump from tread to flange contact).
    expect(c.left_candidate[n - 1]).toBe('flange');
    expect(c.left_candidate[centre]).toBe('tread');
  });

  it('gives the equivalent conicity that the native railopt conicity prints', async () => {
    if (!existsSync(NATIVE)) throw new Error(`${NATIVE} is missing: run "cargo build" (npm test stage 1 builds it)`);
    const c: RollingRadiusCurve = await call('rolling_radius_difference', { study, amplitude_m: 0.003 });
    const dir = mkdtempSync(path.join(tmpdir(), 'railopt-conicity-'));
    try {
      const file = path.join(dir, 'study.json');
      writeFileSync(file, study);
      const out = execFileSync(NATIVE, ['conicity', file, '--amplitude', '3', '--json'], { encoding: 'utf8' });
      const native = (JSON.parse(out) as { equivalent_conicity: number }).equivalent_conicity;
      // Determinism rule (TEAM.md): one study gives the same numbers natively and in wasm.
      expect(c.equivalent_conicity, `wasm γe ${c.equivalent_conicity}, native γe ${native}`).toBe(native);
    } finally {
      rmSync(dir, { recursive: true, force: true });
    }
    // New S1002 on 54E1 at 1:40: γe in 0.1–0.3 (crate/tests/contact_cli.rs asserts the same).
    expect(c.equivalent_conicity).toBeGreaterThan(0.1);
    expect(c.equivalent_conicity).toBeLessThan(0.3);
  });

  it('refuses an amplitude outside (0, 15] mm', async () => {
    await expect(call('rolling_radius_difference', { study, amplitude_m: 0.02 })).rejects.toThrow(/amplitude_m/);
    await expect(call('rolling_radius_difference', { study, amplitude_m: 0 })).rejects.toThrow(/amplitude_m: must be a number > 0/);
  });
});

describe('the view reads the typed shift as the user types', () => {
  it('accepts numbers within ±15 mm and names what is wrong otherwise', () => {
    expect(parseMillimetres('8', -15, 15, 'lateral shift')).toEqual({ ok: true, value: 8 });
    expect(parseMillimetres(' -2,5 ', -15, 15, 'lateral shift')).toEqual({ ok: true, value: -2.5 });
    expect(parseMillimetres('15', -15, 15, 'lateral shift')).toEqual({ ok: true, value: 15 });
    expect(parseMillimetres('16', -15, 15, 'lateral shift')).toEqual({ ok: false, message: 'lateral shift: 16 mm is outside [-15, 15] mm' });
    expect(parseMillimetres('abc', -15, 15, 'lateral shift')).toEqual({ ok: false, message: 'lateral shift: "abc" is not a number' });
    expect(parseMillimetres('', -15, 15, 'lateral shift')).toEqual({ ok: false, message: 'lateral shift: enter a number of mm' });
    expect(parseMillimetres('0', 0, 15, 'amplitude', true)).toEqual({ ok: false, message: 'amplitude: 0 mm is outside (0, 15] mm' });
  });
});
