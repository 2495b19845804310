#!/usr/bin/env python3
"""GLODS benchmark: problems solved at budgets 100, 500 and 1000 by railopt's GLODS
and by SciPy's differential_evolution and direct, on the suite of `railopt bench-glods --list`
(61 bound-constrained problems, upper bounds shifted to u - 0.35 (u - l), Custodio & Madeira
2015, section 5).

A problem counts as solved by a solver at budget b when the best value among its first b
evaluations satisfies f <= f_L + tau (f_0 - f_L), tau = 1e-5, with f_L the best value found by
any solver on that problem at the largest budget and f_0 the value at the centre of the box
(the initial point of GLODS). SciPy evaluates the very same Rust functions through the
black-box line protocol (`railopt bench-glods --serve NAME`).

Usage: python3 scripts/bench_glods.py [--presets reference,defaults] [--out FILE.json]
A benchmark, not a test: it takes a few minutes on two cores.
"""
import argparse
import json
import os
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BUDGETS = [100, 500, 1000]
TAU = 1e-5


def ensure_scipy():
    try:
        import scipy  # noqa: F401
    except ImportError:
        subprocess.check_call([sys.executable, "-m", "pip", "install", "--quiet", "scipy"])


def railopt_binary():
    subprocess.check_call(["cargo", "build", "--quiet", "--bin", "railopt"], cwd=ROOT)
    target = os.environ.get("CARGO_TARGET_DIR", os.path.join(ROOT, "target"))
    return os.path.join(target, "debug", "railopt")


class BudgetSpent(Exception):
    pass


class Served:
    """One problem evaluated by `railopt bench-glods --serve NAME`, counting calls."""

    def __init__(self, binary, name, budget):
        self.process = subprocess.Popen([binary, "bench-glods", "--serve", name], stdin=subprocess.PIPE,
                                        stdout=subprocess.PIPE, text=True, bufsize=1)
        self.budget = budget
        self.values = []

    def __call__(self, x):
        if len(self.values) >= self.budget:
            raise BudgetSpent()
        self.process.stdin.write(" ".join(repr(float(v)) for v in x) + "\n")
        self.process.stdin.flush()
        value = float(self.process.stdout.readline())
        self.values.append(value)
        return value

    def close(self):
        self.process.stdin.close()
        self.process.wait()


def best_within(values, count):
    finite = [v for v in values[:count] if v == v and v != float("inf")]
    return min(finite) if finite else float("inf")


def run_scipy(binary, problem, solver):
    from scipy.optimize import Bounds, differential_evolution, direct
    budget = max(BUDGETS)
    served = Served(binary, problem["name"], budget)
    bounds = list(zip(problem["lower"], problem["upper"]))
    try:
        if solver == "scipy-de":
            differential_evolution(served, bounds, maxiter=100000, polish=False, seed=0, tol=0.0, atol=0.0)
        elif solver == "scipy-direct":
            direct(served, Bounds(problem["lower"], problem["upper"]), maxfun=budget, maxiter=100000)
    except BudgetSpent:
        pass
    finally:
        served.close()
    return {"problem": problem["name"], "solver": solver, "budgets": BUDGETS,
            "best": [best_within(served.values, b) for b in BUDGETS], "evaluations": len(served.values)}


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--presets", default="reference,defaults")
    parser.add_argument("--peers", default="scipy-de,scipy-direct")
    parser.add_argument("--out", default=None, help="write all results as JSON")
    args = parser.parse_args()

    ensure_scipy()
    import scipy
    binary = railopt_binary()
    problems = [json.loads(line) for line in subprocess.check_output([binary, "bench-glods", "--list"], text=True).splitlines()]
    rows = []
    started = time.time()
    glods = subprocess.check_output([binary, "bench-glods", "--presets", args.presets,
                                     "--budgets", ",".join(map(str, BUDGETS))], text=True)
    rows += [json.loads(line) for line in glods.splitlines()]
    glods_time = time.time() - started
    peers = [p for p in args.peers.split(",") if p]
    for problem in problems:
        for solver in peers:
            rows.append(run_scipy(binary, problem, solver))
    solvers = sorted({r["solver"] for r in rows}, key=lambda s: (not s.startswith("glods"), s))
    by_problem = {}
    for r in rows:
        by_problem.setdefault(r["problem"], {})[r["solver"]] = r
    solved = {s: [0] * len(BUDGETS) for s in solvers}
    details = []
    for problem in problems:
        name = problem["name"]
        results = by_problem[name]
        f_low = min(min(r["best"][-1] for r in results.values()), problem["f0"])
        f0 = problem["f0"]
        threshold = f_low + TAU * (f0 - f_low)
        for s in solvers:
            r = results.get(s)
            if r is None:
                continue
            flags = [b <= threshold for b in r["best"]]
            for k, flag in enumerate(flags):
                solved[s][k] += int(flag)
            details.append({"problem": name, "n": problem["n"], "solver": s, "best": r["best"], "f_L": f_low,
                            "f0": f0, "solved": flags})
    print(f"{len(problems)} problems (n = {min(p['n'] for p in problems)}..{max(p['n'] for p in problems)}), "
          f"tau = {TAU}, SciPy {scipy.__version__}; GLODS presets ran in {glods_time:.0f} s (debug build)")
    print("| solver | " + " | ".join(f"solved at {b}" for b in BUDGETS) + " |")
    print("|---|" + "---|" * len(BUDGETS))
    for s in solvers:
        print(f"| {s} | " + " | ".join(str(v) for v in solved[s]) + " |")
    print("| published GLODS (63 problems) | 17 | 35 | 44 |")
    if args.out:
        with open(args.out, "w") as handle:
            json.dump({"budgets": BUDGETS, "tau": TAU, "solved": solved, "details": details}, handle, indent=1)


if __name__ == "__main__":
    main()
