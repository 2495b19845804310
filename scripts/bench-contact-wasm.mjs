// Contact benchmark as wasm under Node (prints wall and CPU time; the checksum equals the
// native one for the same EVALUATIONS and RUNS — a determinism check): one full contact evaluation of the paper's vehicle
// (4 wheelsets × 2 wheels × tread and flange candidates, S1002 on 54E1 at 1:40) along the
// hunting trajectory of railopt::contact::workload — the same work `railopt bench-contact`
// times natively. Loads a wasm-bindgen --target nodejs build (see bench-contact-wasm.sh).
//
// usage: node scripts/bench-contact-wasm.mjs [PKG_DIR] [EVALUATIONS] [RUNS]
import { createRequire } from 'node:module';
import { performance } from 'node:perf_hooks';
import path from 'node:path';

const require = createRequire(import.meta.url);
const pkgDir = path.resolve(process.argv[2] ?? 'target/wasm-bench-nodejs');
const evaluations = Number(process.argv[3] ?? 20000);
const runs = Number(process.argv[4] ?? 7);

const wasm = require(path.join(pkgDir, 'railopt.js'));
const bench = new wasm.ContactBenchmark();
bench.run(Math.min(evaluations, 1000)); // warm-up: fills the caches as a running simulation would
const before = bench.global_searches();
const perEvaluationNs = [];
const cpuNs = [];
let checksum = 0;
for (let r = 0; r < runs; r++) {
  const cpuStart = process.cpuUsage();
  const start = performance.now();
  checksum += bench.run(evaluations);
  perEvaluationNs.push(((performance.now() - start) * 1e6) / evaluations);
  const cpu = process.cpuUsage(cpuStart); // µs of user + system time of this process
  cpuNs.push(((cpu.user + cpu.system) * 1e3) / evaluations);
}
const sorted = [...perEvaluationNs].sort((a, b) => a - b);
const median = sorted[Math.floor(sorted.length / 2)];
const searches = bench.global_searches() - before;
const cpuMedian = [...cpuNs].sort((a, b) => a - b)[Math.floor(cpuNs.length / 2)];
console.log(JSON.stringify({
  target: 'wasm32 (Node ' + process.version + ')',
  evaluations_per_run: evaluations,
  runs,
  median_ns_per_full_evaluation: Math.round(median),
  runs_ns_per_full_evaluation: perEvaluationNs.map(Math.round),
  // CPU time tells the work apart from waiting on a loaded machine (Node's own threads included)
  median_cpu_ns_per_full_evaluation: Math.round(cpuMedian),
  global_search_fraction_per_wheel: searches / (evaluations * runs * 8),
  projected_s_for_300000_evaluations: (median * 3e5) / 1e9,
  checksum,
}, null, 2));
