#!/usr/bin/env python3
"""GLODS peer benchmark: data profiles (More & Wild 2009) of railopt's optimiser against published
derivative-free solvers, on two problem sets:

  glods61  the 61 bound-constrained problems of `railopt bench-glods --list` (upper bounds shifted
           to u - 0.35 (u - l), Custodio & Madeira 2015, section 5), evaluated through the
           black-box line protocol (`railopt bench-glods --serve NAME`);
  bbob     the BBOB noiseless suite of COCO (Hansen et al. 2009), functions 1..24, instance 1,
           dimensions 2, 5, 10 (72 problems, box [-5, 5]^n), through `cocoex`.

railopt is run exactly as a user would: `railopt optimize --bounds ... --objective-cmd ...
--budget 1000 --seed S --out evals.jsonl --json` (default settings, one worker); the peers are run
once per seed at budget 1000 (or their cap) and the best value among the first b evaluations gives
budgets 50, 100, 300 and 1000. A run that stops early carries its best value to larger budgets.

A problem is solved by a run at budget b when that best value is <= f_L + tau (f_0 - f_L), with f_L
the best value found by any run on the problem (all solvers, seeds and budgets) and f_0 the value
at the centre of the box. Random solvers count the mean over their seeds.

Every (solver, version, seed, problem) result is appended to a JSON-lines cache, so a rerun skips
what is done and a new railopt binary (keyed by its sha256) reruns only railopt.

Usage: python3 scripts/bench_glods.py [--railopt PATH] [--solvers a,b] [--sets glods61,bbob]
           [--seeds 0,1,2] [--jobs N] [--cache FILE] [--caps solver=budget,...] [--report-only]
A benchmark, not a test: the full campaign takes about an hour on one core.
"""
import argparse
import datetime
import hashlib
import json
import math
import os
import shlex
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BUDGETS = [50, 100, 300, 1000]
TAUS = [1e-3, 1e-5]
SETS = ["glods61", "bbob"]
BBOB_DIMENSIONS = [2, 5, 10]
BBOB_INSTANCE = 1
# Deterministic solvers run once (seed 0) whatever --seeds says.
DETERMINISTIC = {"scipy-direct", "nlopt-direct-l"}
SOLVERS = ["railopt", "scipy-direct", "scipy-de", "nomad", "nlopt-direct-l", "nlopt-crs2", "nlopt-mlsl-bobyqa",
           "cma-ipop", "optuna-tpe", "skopt-gp"]
# Budget caps of the model-based peers, whose cost per evaluation grows with the number of evaluations
# (measured on this two-core machine, see docs/glods-benchmark.md); --caps overrides them.
# TPE: 1.4 s per run at 300 evaluations (8 min for 399 runs), about 10 s at 1000. scikit-optimize's
# gp_minimize: 264 s for 100 evaluations on a 2-variable problem while the machine was shared, about
# 0.4 s per evaluation already at 30, so 50 evaluations and one seed.
DEFAULT_CAPS = {"optuna-tpe": 300, "skopt-gp": 50}
# Seeds of the expensive peers (the first k of --seeds), so that the campaign fits in about an hour:
# NOMAD takes 7 s per run at 1000 evaluations (15 min per seed over the 133 problems).
DEFAULT_SEED_LIMITS = {"nomad": 1, "skopt-gp": 1}
PACKAGES = {"scipy": "scipy", "nlopt": "nlopt", "PyNomad": "PyNomadBBO", "cma": "cma", "optuna": "optuna",
            "skopt": "scikit-optimize", "cocoex": "coco-experiment", "matplotlib": "matplotlib"}
SOLVER_MODULES = {"scipy-direct": "scipy", "scipy-de": "scipy", "nomad": "PyNomad", "nlopt-direct-l": "nlopt",
                  "nlopt-crs2": "nlopt", "nlopt-mlsl-bobyqa": "nlopt", "cma-ipop": "cma", "optuna-tpe": "optuna",
                  "skopt-gp": "skopt"}
DISTRIBUTIONS = {"scipy": "scipy", "nlopt": "nlopt", "PyNomad": "PyNomadBBO", "cma": "cma", "optuna": "optuna",
                 "skopt": "scikit-optimize", "cocoex": "coco-experiment"}


def ensure_modules(modules):
    """Install with pip whatever of these modules is missing (like ensure_scipy did)."""
    import importlib
    missing = []
    for module in modules:
        try:
            importlib.import_module(module)
        except ImportError:
            missing.append(PACKAGES[module])
    if missing:
        subprocess.check_call([sys.executable, "-m", "pip", "install", "--quiet"] + missing)


def ensure_scipy():
    ensure_modules(["scipy"])


def package_version(module):
    from importlib import metadata
    return metadata.version(DISTRIBUTIONS[module])


def railopt_binary(path):
    if path:
        return os.path.abspath(path)
    target = os.environ.get("CARGO_TARGET_DIR", os.path.join(ROOT, "target"))
    binary = os.path.join(target, "release", "railopt")
    if not os.path.exists(binary):
        subprocess.check_call(["cargo", "build", "--release", "--bin", "railopt"], cwd=ROOT)
    return binary


def sha256(path):
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def solver_version(solver, binary):
    if solver == "railopt":
        return "sha256:" + sha256(binary)[:16]
    return package_version(SOLVER_MODULES[solver])


# ---------------------------------------------------------------- problems

def glods61_problems(binary):
    problems = [json.loads(line) for line in subprocess.check_output([binary, "bench-glods", "--list"],
                                                                      text=True).splitlines()]
    for problem in problems:
        problem["set"] = "glods61"
    return problems


def bbob_problems():
    import cocoex
    problems = []
    suite = cocoex.Suite("bbob", f"instances: {BBOB_INSTANCE}",
                         "dimensions: " + ",".join(map(str, BBOB_DIMENSIONS)))
    for p in suite:
        lower, upper = [float(v) for v in p.lower_bounds], [float(v) for v in p.upper_bounds]
        centre = [(l + u) / 2 for l, u in zip(lower, upper)]
        problems.append({"name": f"bbob_f{p.id_function:02d}_d{p.dimension:02d}", "n": p.dimension, "lower": lower,
                         "upper": upper, "f0": float(p(centre)), "set": "bbob", "function": p.id_function,
                         "dimension": p.dimension, "instance": BBOB_INSTANCE})
    problems.sort(key=lambda q: (q["dimension"], q["function"]))
    return problems


def serve_command(binary, problem):
    """The black-box command that railopt starts to evaluate this problem."""
    if problem["set"] == "glods61":
        return f"{shlex.quote(binary)} bench-glods --serve {shlex.quote(problem['name'])}"
    script = os.path.join(ROOT, "scripts", "bbob_serve.py")
    return (f"{shlex.quote(sys.executable)} {shlex.quote(script)} "
            f"{problem['function']} {problem['dimension']} {problem['instance']}")


class BudgetSpent(Exception):
    pass


class Served:
    """One problem evaluated by its line-protocol command or in process (BBOB), counting calls."""

    def __init__(self, binary, problem, budget):
        self.budget = budget
        self.values = []
        self.process = None
        self.function = None
        if problem["set"] == "glods61":
            self.process = subprocess.Popen([binary, "bench-glods", "--serve", problem["name"]], stdin=subprocess.PIPE,
                                            stdout=subprocess.PIPE, text=True, bufsize=1)
        else:
            import cocoex
            suite = cocoex.Suite("bbob", f"instances: {problem['instance']}",
                                 f"function_indices: {problem['function']} dimensions: {problem['dimension']}")
            self.suite = suite
            self.function = suite.get_problem_by_function_dimension_instance(
                problem["function"], problem["dimension"], problem["instance"])

    def __call__(self, x):
        if len(self.values) >= self.budget:
            raise BudgetSpent()
        x = [float(v) for v in x]
        if self.process is not None:
            self.process.stdin.write(" ".join(repr(v) for v in x) + "\n")
            self.process.stdin.flush()
            value = float(self.process.stdout.readline())
        else:
            value = float(self.function(x))
        self.values.append(value)
        return value

    def close(self):
        if self.process is not None:
            self.process.stdin.close()
            self.process.wait()


def finite(value):
    return value == value and value not in (float("inf"), float("-inf"))


def best_within(values, count):
    good = [v for v in values[:count] if finite(v)]
    return min(good) if good else float("inf")


# ---------------------------------------------------------------- solvers

def parse_value(f):
    if isinstance(f, (int, float)) and not isinstance(f, bool):
        return float(f)
    return float("inf")  # "inf", "nan", null: a failed evaluation


def run_railopt(binary, problem, seed, budget):
    bounds = ",".join(f"{l!r}:{u!r}" for l, u in zip(problem["lower"], problem["upper"]))
    with tempfile.TemporaryDirectory(prefix="bench-glods-") as directory:
        out = os.path.join(directory, "evals.jsonl")
        subprocess.run([binary, "optimize", "--bounds", bounds, "--objective-cmd", serve_command(binary, problem),
                        "--budget", str(budget), "--seed", str(seed), "--out", out, "--json"],
                       check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, cwd=directory)
        with open(out) as handle:
            rows = [json.loads(line) for line in handle if line.strip()]
    rows.sort(key=lambda r: r["id"])
    return [parse_value(r.get("f")) for r in rows]


def run_peer(solver, served, problem, seed, budget):
    lower, upper = list(map(float, problem["lower"])), list(map(float, problem["upper"]))
    n = len(lower)
    centre = [(l + u) / 2 for l, u in zip(lower, upper)]
    if solver == "scipy-direct":
        from scipy.optimize import Bounds, direct
        direct(served, Bounds(lower, upper), maxfun=budget, maxiter=10 ** 7)
    elif solver == "scipy-de":
        from scipy.optimize import differential_evolution
        # tol = atol = 0: run until the budget instead of stopping on the population's spread.
        differential_evolution(served, list(zip(lower, upper)), maxiter=10 ** 7, polish=False, seed=seed, tol=0.0,
                               atol=0.0, x0=centre)
    elif solver == "nomad":
        import PyNomad

        def blackbox(point):
            try:
                value = served([point.get_coord(i) for i in range(point.size())])
            except BudgetSpent:
                return 0  # failed evaluation: NOMAD stops at MAX_BB_EVAL anyway
            point.setBBO(repr(value if finite(value) else 1e300).encode("UTF-8"))
            return 1

        PyNomad.optimize(blackbox, centre, lower, upper,
                         ["BB_OUTPUT_TYPE OBJ", f"MAX_BB_EVAL {budget}", f"SEED {seed}", "DISPLAY_DEGREE 0"])
    elif solver.startswith("nlopt-"):
        import nlopt
        nlopt.srand(seed)
        algorithm = {"nlopt-direct-l": nlopt.GN_DIRECT_L, "nlopt-crs2": nlopt.GN_CRS2_LM,
                     "nlopt-mlsl-bobyqa": nlopt.G_MLSL_LDS}[solver]
        opt = nlopt.opt(algorithm, n)
        opt.set_lower_bounds(lower)
        opt.set_upper_bounds(upper)
        opt.set_min_objective(lambda x, grad: served(x))
        opt.set_maxeval(budget)
        if solver == "nlopt-mlsl-bobyqa":
            local = nlopt.opt(nlopt.LN_BOBYQA, n)
            # Each local search: relative x tolerance 1e-6 and at most 20 (n + 1) evaluations, so that a
            # budget of 1000 holds several local searches instead of one.
            local.set_xtol_rel(1e-6)
            local.set_maxeval(20 * (n + 1))
            opt.set_local_optimizer(local)
        try:
            opt.optimize(centre)
        except (nlopt.RoundoffLimited, nlopt.ForcedStop, ValueError, RuntimeError):
            pass
    elif solver == "cma-ipop":
        import cma
        import numpy as np
        span = np.array(upper) - np.array(lower)

        def normalised(z):
            return served(np.array(lower) + np.clip(z, 0, 1) * span)

        # Normalised box [0, 1]^n, x0 = centre, sigma0 = 0.3; IPOP restarts (9, population doubling) so
        # that the budget is used; cma's seed 0 means "time", hence seed + 1.
        cma.fmin2(normalised, [0.5] * n, 0.3, restarts=9, incpopsize=2,
                  options={"bounds": [[0.0] * n, [1.0] * n], "maxfevals": budget, "seed": seed + 1,
                           "verbose": -9, "verb_log": 0, "verb_disp": 0})
    elif solver == "optuna-tpe":
        import optuna
        optuna.logging.set_verbosity(optuna.logging.ERROR)
        study = optuna.create_study(sampler=optuna.samplers.TPESampler(seed=seed))
        study.optimize(lambda trial: served([trial.suggest_float(f"x{i}", lower[i], upper[i]) for i in range(n)]),
                       n_trials=budget, catch=())
    elif solver == "skopt-gp":
        import warnings
        from skopt import gp_minimize
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            gp_minimize(served, list(zip(lower, upper)), n_calls=budget, random_state=seed, x0=[centre])
    else:
        raise ValueError(f"unknown solver {solver}")


def run_one(task):
    """One (solver, seed, problem) run: the cache record."""
    solver, version, seed, problem, binary, budget = task
    started = time.time()
    cpu = time.process_time()
    error = None
    if solver == "railopt":
        try:
            values = run_railopt(binary, problem, seed, budget)
        except subprocess.CalledProcessError as exc:
            values, error = [], f"railopt exited {exc.returncode}"
        children = os.times()
    else:
        served = Served(binary, problem, budget)
        try:
            run_peer(solver, served, problem, seed, budget)
        except BudgetSpent:
            pass
        except Exception as exc:  # noqa: BLE001 - one failed run must not end the campaign
            error = f"{type(exc).__name__}: {exc}"[:300]
        finally:
            served.close()
        values = served.values
    values = values[:budget]
    return {"solver": solver, "version": version, "seed": seed, "problem": problem["name"], "set": problem["set"],
            "n": problem["n"], "budget": budget, "evaluations": len(values),
            "best": {str(b): (best_within(values, b) if b <= budget else None) for b in BUDGETS},
            "best_any": best_within(values, len(values)), "seconds": round(time.time() - started, 3),
            "cpu_seconds": round(time.process_time() - cpu, 3), "error": error,
            "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")}


# ---------------------------------------------------------------- cache

def encode(value):
    if isinstance(value, float) and not finite(value):
        return repr(value)
    if isinstance(value, dict):
        return {k: encode(v) for k, v in value.items()}
    return value


def decode(value):
    if isinstance(value, str) and value in ("inf", "-inf", "nan"):
        return float(value)
    if isinstance(value, dict):
        return {k: decode(v) for k, v in value.items()}
    return value


def load_cache(path):
    records = {}
    if os.path.exists(path):
        with open(path) as handle:
            for line in handle:
                if line.strip():
                    try:
                        r = {k: decode(v) for k, v in json.loads(line).items()}
                    except json.JSONDecodeError:
                        continue  # a line cut by a killed campaign: that run is redone
                    records[(r["solver"], r["version"], r["seed"], r["problem"], r["budget"])] = r
    return records


# ---------------------------------------------------------------- data profiles

def profiles(problems, records, solvers, versions):
    """solved[tau][solver][set][budget] = problems solved (mean over seeds), plus the best peer."""
    by_problem = {}
    for r in records.values():
        by_problem.setdefault(r["problem"], []).append(r)
    current = {p["name"]: {} for p in problems}
    for r in records.values():
        if r["problem"] in current and r["solver"] in solvers and versions.get(r["solver"]) == r["version"]:
            current[r["problem"]].setdefault(r["solver"], []).append(r)
    f_low = {}
    for p in problems:
        # f_L over every stored run on the problem, of any solver version: a lower f_L only makes
        # "solved" harder, and the same f_L then judges the old and the new railopt alike.
        values = [r["best_any"] for r in by_problem.get(p["name"], []) if finite(r["best_any"])]
        f_low[p["name"]] = min(values + [p["f0"]])
    result = {}
    for tau in TAUS:
        table = {}
        for s in solvers + ["best peer"]:
            table[s] = {name: {b: 0.0 for b in BUDGETS} for name in SETS + ["all"]}
            table[s]["problems"] = {name: 0 for name in SETS + ["all"]}
        for p in problems:
            threshold = f_low[p["name"]] + tau * (p["f0"] - f_low[p["name"]])
            peer_best = {b: 0.0 for b in BUDGETS}
            for s in solvers:
                runs = current[p["name"]].get(s, [])
                if not runs:
                    continue
                for key in (p["set"], "all"):
                    table[s]["problems"][key] += 1
                for b in BUDGETS:
                    flags = [r["best"][str(b)] is not None and r["best"][str(b)] <= threshold for r in runs
                             if r["best"][str(b)] is not None]
                    if not flags:
                        continue
                    share = sum(flags) / len(flags)
                    for key in (p["set"], "all"):
                        table[s][key][b] += share
                    if s != "railopt":
                        peer_best[b] = max(peer_best[b], share)
            for key in (p["set"], "all"):
                table["best peer"]["problems"][key] += 1
                for b in BUDGETS:
                    table["best peer"][key][b] += peer_best[b]
        result[tau] = table
    return result, f_low


def covered(records, solver, version, budget):
    return any(r["solver"] == solver and r["version"] == version and r["budget"] >= budget for r in records.values())


def markdown_tables(problems, solved, solvers, caps, records, versions):
    counts = {name: sum(1 for p in problems if p["set"] == name) for name in SETS}
    total = len(problems)
    lines = []
    for tau in TAUS:
        table = solved[tau]
        lines.append(f"**tau = {tau:g}**: problems solved of {total} (glods61 {counts.get('glods61', 0)} | "
                     f"bbob {counts.get('bbob', 0)}); '—' past a solver's budget cap")
        lines.append("")
        lines.append("| solver | " + " | ".join(f"{b}" for b in BUDGETS) + " | " +
                     " | ".join(f"{name} @{b}" for name in SETS for b in (100, 1000)) + " |")
        lines.append("|---|" + "---:|" * (len(BUDGETS) + 2 * len(SETS)))
        for s in solvers + ["best peer"]:
            cap = caps.get(s, max(BUDGETS))

            def cell(key, b):
                if b > cap:
                    return "—"
                value = table[s][key][b]
                return f"{value:.0f}" if abs(value - round(value)) < 1e-9 else f"{value:.1f}"
            label = s if table[s]["problems"]["all"] == total or s == "best peer" else \
                f"{s} ({table[s]['problems']['all']} run)"
            if s == "best peer":
                label = "virtual best peer (per problem)"
            lines.append(f"| {label} | " + " | ".join(cell("all", b) for b in BUDGETS) + " | " +
                         " | ".join(cell(name, b) for name in SETS for b in (100, 1000)) + " |")
        # The best single peer at each budget: the peer that solved most problems there (of
        # those run on every problem up to that budget).
        best_single = []
        for b in BUDGETS:
            candidates = [(table[s]["all"][b], s) for s in solvers
                          if s != "railopt" and table[s]["problems"]["all"] == total and b <= caps.get(s, max(BUDGETS))]
            value, name = max(candidates) if candidates else (0.0, "none")
            best_single.append((value, name))
        lines.append(f"| **best single peer** | " + " | ".join(
            (f"{v:.0f}" if abs(v - round(v)) < 1e-9 else f"{v:.1f}") + f" ({n})" for v, n in best_single) +
            " |" + " |" * (2 * len(SETS)))
        if "railopt" in solvers:
            verdict = []
            for (value, name), b in zip(best_single, BUDGETS):
                mine = table["railopt"]["all"][b]
                verdict.append(f"{b}: railopt {mine:.1f} vs {value:.1f} ({name}) "
                               f"{'>=' if mine >= value - 1e-9 else '<'}")
            lines.append("")
            lines.append("railopt against the best single peer: " + "; ".join(verdict))
        lines.append("")
    return "\n".join(lines)


def timing_table(records, solvers, versions, seeds_used):
    lines = ["| solver | version | budget | seeds | runs | s per run (mean) | s per run (max) | total s |",
             "|---|---|---:|---|---:|---:|---:|---:|"]
    for s in solvers:
        runs = [r for r in records.values() if r["solver"] == s and r["version"] == versions[s]]
        if not runs:
            continue
        seconds = [r["seconds"] for r in runs]
        budget = max(r["budget"] for r in runs)
        seeds = ",".join(str(v) for v in sorted({r["seed"] for r in runs}))
        lines.append(f"| {s} | {versions[s]} | {budget} | {seeds} | {len(runs)} | {sum(seconds) / len(seconds):.2f} | "
                     f"{max(seconds):.2f} | {sum(seconds):.0f} |")
    return "\n".join(lines)


def plot(solved, solvers, problems, path, caps):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    total = len(problems)
    figure, axes = plt.subplots(1, len(TAUS), figsize=(12, 5), sharey=True)
    for axis, tau in zip(axes, TAUS):
        for s in solvers + ["best peer"]:
            done = solved[tau][s]["problems"]["all"]
            points = [(b, solved[tau][s]["all"][b] / total) for b in BUDGETS
                      if done and b <= caps.get(s, max(BUDGETS))]
            if not points:
                continue
            style = {"linewidth": 3, "color": "black"} if s == "railopt" else \
                {"linewidth": 2, "color": "grey", "linestyle": "--"} if s == "best peer" else {"linewidth": 1.5}
            label = s if done == total else f"{s} ({done} of {total} run)"
            if s == "best peer":
                label = "virtual best peer (per problem)"
            axis.plot([b for b, _ in points], [v for _, v in points], marker="o", label=label, **style)
        axis.set_xscale("log")
        axis.set_xticks(BUDGETS)
        axis.set_xticklabels([str(b) for b in BUDGETS])
        axis.set_xlabel("evaluations")
        axis.set_title(f"tau = {tau:g} ({total} problems: glods61 + BBOB)")
        axis.grid(True, which="both", alpha=0.3)
    axes[0].set_ylabel("fraction of problems solved")
    axes[-1].legend(loc="upper left", fontsize=8)
    figure.tight_layout()
    figure.savefig(path, dpi=110)
    plt.close(figure)


def write_doc(path, text):
    begin, end = "<!-- results:begin -->", "<!-- results:end -->"
    with open(path) as handle:
        doc = handle.read()
    if begin in doc and end in doc:
        doc = doc[:doc.index(begin) + len(begin)] + "\n" + text + "\n" + doc[doc.index(end):]
    else:
        doc = doc.rstrip("\n") + f"\n\n{begin}\n{text}\n{end}\n"
    with open(path, "w") as handle:
        handle.write(doc)


# ---------------------------------------------------------------- main

def parse_caps(text):
    caps = dict(DEFAULT_CAPS)
    for item in filter(None, (text or "").split(",")):
        name, value = item.split("=")
        caps[name] = int(value)
    return caps


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--railopt", default=None, help="railopt binary (default target/release/railopt, built if missing)")
    parser.add_argument("--solvers", default=",".join(SOLVERS))
    parser.add_argument("--sets", default=",".join(SETS))
    parser.add_argument("--problems", default=None, help="only these problem names (comma-separated)")
    parser.add_argument("--seeds", default="0,1,2")
    parser.add_argument("--seed-limits", default="", help="solver=k: run only the first k seeds of that solver")
    parser.add_argument("--caps", default="", help="solver=budget: evaluate that solver only up to this budget")
    parser.add_argument("--jobs", type=int, default=1, help="runs in parallel (process pool)")
    parser.add_argument("--cache", default=os.path.join(ROOT, "target", "bench-glods", "results.jsonl"))
    parser.add_argument("--report-only", action="store_true", help="make the tables from the cache, run nothing")
    parser.add_argument("--doc", default=os.path.join(ROOT, "docs", "glods-benchmark.md"),
                        help="markdown file whose results markers get the tables ('' for none)")
    parser.add_argument("--plot", default=os.path.join(ROOT, "docs", "glods-data-profiles.png"))
    parser.add_argument("--note", default="", help="machine load note written with the tables")
    args = parser.parse_args()

    solvers = [s for s in args.solvers.split(",") if s]
    for s in solvers:
        if s not in SOLVERS:
            sys.exit(f"unknown solver {s}; known: {', '.join(SOLVERS)}")
    sets = [s for s in args.sets.split(",") if s]
    seeds = [int(s) for s in args.seeds.split(",") if s]
    caps = parse_caps(args.caps)
    seed_limits = dict(DEFAULT_SEED_LIMITS)
    for item in filter(None, args.seed_limits.split(",")):
        name, value = item.split("=")
        seed_limits[name] = int(value)
    ensure_modules(sorted({SOLVER_MODULES[s] for s in solvers if s != "railopt"} | {"cocoex", "matplotlib"}))
    binary = railopt_binary(args.railopt)
    versions = {s: solver_version(s, binary) for s in solvers}

    problems = []
    if "glods61" in sets:
        problems += glods61_problems(binary)
    if "bbob" in sets:
        problems += bbob_problems()
    # Interleave the sets (one glods61 problem, one BBOB problem, ...) so that a campaign cut short
    # still covers both.
    by_set = [[p for p in problems if p["set"] == name] for name in SETS]
    problems = [p for k in range(max(map(len, by_set), default=0)) for group in by_set if k < len(group)
                for p in [group[k]]]
    if args.problems:
        wanted = set(args.problems.split(","))
        problems = [p for p in problems if p["name"] in wanted]

    os.makedirs(os.path.dirname(os.path.abspath(args.cache)), exist_ok=True)
    records = load_cache(args.cache)
    tasks = []
    for s in solvers:
        budget = min(caps.get(s, max(BUDGETS)), max(BUDGETS))
        run_seeds = [0] if s in DETERMINISTIC else seeds[:seed_limits.get(s, len(seeds))]
        for seed in run_seeds:
            for p in problems:
                if (s, versions[s], seed, p["name"], budget) not in records:
                    tasks.append((s, versions[s], seed, p, binary, budget))
    if not args.report_only and tasks:
        print(f"{len(tasks)} runs to do ({len(records)} cached) -> {args.cache}", flush=True)
        started = time.time()
        with open(args.cache, "a") as cache:
            def store(record, k):
                records[(record["solver"], record["version"], record["seed"], record["problem"],
                         record["budget"])] = record
                cache.write(json.dumps(encode(record)) + "\n")
                cache.flush()
                flag = f" ERROR {record['error']}" if record["error"] else ""
                print(f"[{k}/{len(tasks)} {time.time() - started:.0f}s] {record['solver']} seed {record['seed']} "
                      f"{record['problem']}: {record['evaluations']} evals, best {record['best_any']:.6g}, "
                      f"{record['seconds']:.2f}s{flag}", flush=True)
            if args.jobs <= 1:
                for k, task in enumerate(tasks, 1):
                    store(run_one(task), k)
            else:
                from concurrent.futures import ProcessPoolExecutor
                with ProcessPoolExecutor(args.jobs) as pool:
                    for k, record in enumerate(pool.map(run_one, tasks, chunksize=1), 1):
                        store(record, k)

    solved, _ = profiles(problems, records, solvers, versions)
    tables = markdown_tables(problems, solved, solvers, caps, records, versions)
    timing = timing_table(records, solvers, versions, seeds)
    import platform
    peers = ", ".join(f"{s} {versions[s]}" for s in solvers)
    header = (f"Updated {datetime.datetime.now(datetime.timezone.utc).strftime('%Y-%m-%d %H:%M UTC')} by "
              f"`scripts/bench_glods.py`; sets {', '.join(sets)} ({len(problems)} problems); seeds "
              f"{','.join(map(str, seeds))} (deterministic solvers once); caps "
              f"{', '.join(f'{k} {v}' for k, v in sorted(caps.items()) if k in solvers) or 'none'}; "
              f"Python {platform.python_version()}, {os.cpu_count()} cores.\n\nVersions: {peers}.\n")
    if args.note:
        header += f"\nMachine: {args.note}\n"
    text = header + "\n" + tables + "\nTime per run (wall clock, one process):\n\n" + timing + "\n"
    print(text)
    if args.doc:
        write_doc(args.doc, text)
    if args.plot:
        plot(solved, solvers, problems, args.plot, caps)


if __name__ == "__main__":
    main()
