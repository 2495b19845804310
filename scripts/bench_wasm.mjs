// Benchmark of one simulation run as wasm in Node (issue 4 §6): the default case, scenario T1
// repeated 8 times (2000 m) at NCA 0.5 (36.88 m/s), from static equilibrium to the end of the
// track, median of N runs (default 3). Build first with scripts/bench_wasm.sh, which compiles
// the crate for wasm32 in release, runs wasm-bindgen --target nodejs into target/wasm-node/
// and then this script.
//
//   node scripts/bench_wasm.mjs [target/wasm-node] [runs]
import { createRequire } from "node:module";
import path from "node:path";

const require = createRequire(import.meta.url);
const dir = path.resolve(process.argv[2] ?? "target/wasm-node");
const runs = Number(process.argv[3] ?? 3);
const railopt = require(path.join(dir, "railopt.js"));

const study = railopt.scenario_study("T1");
const walls = [];
let summary = null;
for (let k = 0; k < runs; k++) {
  const start = performance.now();
  const run = new railopt.SimulationRun(study, undefined);
  while (!run.isFinished()) run.advance(2000);
  walls.push((performance.now() - start) / 1000);
  summary = run.summary();
  run.free();
}
walls.sort((a, b) => a - b);
const median = walls[Math.floor(walls.length / 2)];
console.log(`bench (wasm, Node ${process.version}): T1 x 8 (${summary.track_length_m} m) at NCA ${summary.nca_mps2} = ${summary.speed_mps.toFixed(2)} m/s`);
console.log(`  wall times ${walls.map((w) => w.toFixed(3)).join(", ")} s, median ${median.toFixed(3)} s`);
console.log(`  steps ${summary.steps} (+${summary.rejected_steps} rejected), right-hand sides ${summary.rhs_evaluations}, simulated ${summary.simulated_time_s.toFixed(3)} s, ${(summary.simulated_time_s / median).toFixed(2)} simulated s per wall s`);
console.log(summary.derailed ? `  run ended early: ${summary.derailment.message}` : `  completed, distance ${summary.distance_m.toFixed(1)} m`);
