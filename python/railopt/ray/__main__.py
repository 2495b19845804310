"""``python -m railopt.ray STUDY --budget N [--address ADDR] [--out evals.jsonl] …``: the study's
GLODS optimisation on a Ray cluster (:func:`railopt.ray.run_study`) with a progress bar.

Exit code 2 on an invalid study, argument or checkpoint (the message names the field), 1 when
the run fails, 0 otherwise. The same command after a kill resumes from ``--out``'s checkpoint.
"""

from __future__ import annotations

import argparse
import json
import sys

from railopt.errors import RailoptError, StudyError


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m railopt.ray", description=__doc__.split("\n\n")[0])
    parser.add_argument("study", help="path of the study JSON")
    parser.add_argument("--budget", type=int, help="GLODS evaluations (default: the study's optimiser.budget)")
    parser.add_argument("--address", help="Ray cluster address (auto, HOST:6379); default: a local cluster")
    parser.add_argument("--num-cpus", type=int, help="CPUs of the local cluster (default: all)")
    parser.add_argument("--out", help="evaluation log, one JSON line per evaluation (railopt optimize --out)")
    parser.add_argument("--checkpoint", help="GLODS state file (default: OUT.state.json)")
    parser.add_argument("--cpus-per-task", type=float, default=1, help="CPUs reserved per evaluation (default 1)")
    parser.add_argument("--poll-batch", type=int, default=0, help="as railopt optimize --min-poll-batch")
    parser.add_argument("--results", help="write the page's results JSON here at the end")
    parser.add_argument("--fresh", action="store_true", help="ignore an existing checkpoint and start over")
    parser.add_argument("--json", action="store_true", help="print the outcome as JSON")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    args = parser.parse_args(argv)
    if args.budget is not None and args.budget < 1:
        print("error: --budget: must be >= 1", file=sys.stderr)
        return 2
    if args.num_cpus is not None and args.num_cpus < 1:
        print("error: --num-cpus: must be >= 1", file=sys.stderr)
        return 2
    from railopt.ray import run_study

    try:
        run = run_study(
            args.study,
            args.budget,
            args.address,
            out=args.out,
            checkpoint=args.checkpoint,
            poll_batch=args.poll_batch,
            num_cpus=args.num_cpus,
            results=args.results,
            progress=not args.no_progress and not args.json,
            fresh=args.fresh,
            cpus_per_task=args.cpus_per_task,
        )
    except StudyError as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    except RailoptError as error:
        print(f"error: {error}", file=sys.stderr)
        return 1
    best = run.best
    if args.json:
        print(json.dumps({
            "best": None if best is None else {"id": best[0], "x": best[1], "f": best[2]},
            "evaluations": len(run.evaluations),
            "evaluated_here": run.evaluated_here,
            "finished": run.finished,
            "message": run.finish_message,
            "workers": run.workers,
            "elapsed_s": run.elapsed_s,
            "evaluating_s": run.evaluating_s,
            "fingerprint": run.fingerprint,
        }, indent=2))
    else:
        if best is None:
            print(f"no finite value in {len(run.evaluations)} evaluations")
        else:
            print(f"best f = {best[2]} at x = {best[1]} (evaluation {best[0]}) after {len(run.evaluations)} evaluations")
        print(f"{run.finish_message or 'paused'}; {run.evaluated_here} evaluated here on {run.workers} CPUs in {run.elapsed_s:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
