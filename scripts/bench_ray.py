#!/usr/bin/env python3
"""Throughput of a study on a local Ray cluster with 1 and 2 CPUs: the default study (T1 × 8,
2000 m) at budget N, runs interleaved (1, 2, 1, 2, …), each a fresh `python -m railopt.ray`
with its own local cluster; reports the median evaluations per minute over the evaluation loop
(cluster start excluded), the speed-up and the load average seen.

    python scripts/bench_ray.py [--budget 12] [--repeats 3] [--python target/pyvenv/bin/python]

Use a release build of the package (`pip install ./python` or `maturin develop --release`);
`npm test`'s development build is about twice slower per evaluation.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("--budget", type=int, default=12)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--python", default=sys.executable)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as directory:
        study = os.path.join(directory, "default.json")
        subprocess.run([args.python, "-c", f"import json, railopt; json.dump(railopt.default_study(), open({study!r}, 'w'))"], check=True)
        rates = {1: [], 2: []}
        fingerprints = set()
        loads = []
        for _ in range(args.repeats):
            for cpus in (1, 2):
                loads.append(os.getloadavg()[0])
                out = subprocess.run(
                    [args.python, "-m", "railopt.ray", study, "--budget", str(args.budget), "--num-cpus", str(cpus),
                     "--json", "--no-progress"],
                    capture_output=True, text=True, check=True,
                )
                result = json.loads(out.stdout)
                fingerprints.add(result["fingerprint"])
                rates[cpus].append(60.0 * result["evaluations"] / result["evaluating_s"])
                print(f"{cpus} CPU: {rates[cpus][-1]:.1f} evaluations/min ({result['evaluating_s']:.1f} s)", flush=True)
        one, two = statistics.median(rates[1]), statistics.median(rates[2])
        print(f"median: 1 CPU {one:.1f}/min, 2 CPUs {two:.1f}/min, speed-up {two / one:.2f}; "
              f"same evaluations in every run: {len(fingerprints) == 1}; load average {min(loads):.2f}–{max(loads):.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
