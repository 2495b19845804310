"""railopt studies on a Ray cluster: GLODS in the driver, every design point a Ray task.

:func:`run_study` drives GLODS (:class:`railopt.Glods`, configured as ``railopt optimize``) in
this process and evaluates each point of a batch as a Ray task, one per CPU of the cluster,
telling the values in the order they arrive. GLODS merges a batch only once it is complete,
in generation order, so the evaluations (ids, points, values) are the same for 1, 2 or 64
workers and equal to ``railopt optimize``'s for the same study, budget and poll batch.

Durability, the scheme of the CLI's ``--out`` / ``--state`` (crate/src/bin/railopt/durable_run.rs):
after every ask the GLODS state is stored; after every value, first its line is appended to the
evaluation log (one write, flushed and fsynced), then the state with the value told is stored
atomically (temporary file, fsync, rename). Killed at any moment, the same command resumes:
a log line the state does not know yet is told from the log, a partial last line is cut off,
points asked and not told are evaluated — nothing told is evaluated twice, nothing is lost.
A task whose worker process dies is retried by Ray (``max_retries``); one that still fails is a
failed evaluation (NaN for GLODS, logged with its error), as in the CLI.

:func:`run_plan` and :func:`stability_sweep` run the preliminary studies
(:mod:`railopt.studies`) and the stability speed sweep as Ray task batches.
"""

from __future__ import annotations

import json
import os
import signal
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import ray  # the Ray package (absolute import: this module is railopt.ray)

import railopt
from railopt import Glods, Objective, StudySource, study_source
from railopt import studies as _studies
from railopt.errors import StudyError
from railopt.results import fnv1a64, study_record

__all__ = ["StudyRun", "connect", "run_plan", "run_study", "stability_sweep"]

CHECKPOINT_FORMAT = "railopt-ray-checkpoint/1"

#: Test hook: the first task that finds this file absent creates it and kills its own worker
#: process (SIGKILL), to check that Ray's retry loses no evaluation.
KILL_ONCE_ENV = "RAILOPT_RAY_KILL_WORKER_ONCE"


def connect(address: Optional[str] = None, num_cpus: Optional[int] = None) -> None:
    """Joins the cluster at ``address`` ("auto": the one this node belongs to), or starts a
    local one with ``num_cpus`` CPUs (default: all), unless Ray is already initialised."""
    if ray.is_initialized():
        return
    if address is None:
        ray.init(num_cpus=num_cpus, include_dashboard=False, log_to_driver=False)
    else:
        ray.init(address=address, log_to_driver=False)


def _cluster_cpus() -> int:
    return max(1, int(ray.cluster_resources().get("CPU", 1)))


# --- tasks ------------------------------------------------------------------------------------

_OBJECTIVES: Dict[Tuple[str, str, str], Objective] = {}


def _objective(source: StudySource, weights: str) -> Objective:
    key = (source.text, source.base_dir, weights)
    objective = _OBJECTIVES.get(key)
    if objective is None:
        _OBJECTIVES.clear()
        objective = _OBJECTIVES[key] = Objective(source, weights)
    return objective


def _maybe_kill_self() -> None:
    marker = os.environ.get(KILL_ONCE_ENV)
    if not marker:
        return
    try:
        os.close(os.open(marker, os.O_CREAT | os.O_EXCL | os.O_WRONLY))
    except FileExistsError:
        return
    os.kill(os.getpid(), signal.SIGKILL)


@ray.remote(max_retries=3)
def _evaluate_task(source: StudySource, weights: str, evaluation_id: int, x: List[float]) -> Tuple[int, float, str]:
    _maybe_kill_self()
    f, line = _objective(source, weights).evaluate_line(evaluation_id, x)
    return evaluation_id, f, line


@ray.remote(max_retries=3)
def _reference_task(source: StudySource) -> Tuple[str, float]:
    objective = Objective(source)
    return objective.weights, objective.reference_wall_time_s


@ray.remote(max_retries=3)
def _original_design_task(source: StudySource, weights: str, x: List[float]) -> Dict[str, Any]:
    """The original design's evaluation (the page's reference record), outside the budget."""
    return _objective(source, weights).evaluate(x).raw


@ray.remote(max_retries=3)
def _case_task(name: str, case_study: str, base_dir: str) -> Dict[str, Any]:
    _maybe_kill_self()
    return _studies.run_case(name, case_study, base_dir)


@ray.remote(max_retries=3)
def _speed_task(sweep: _studies.SpeedSweep, speed: float) -> Dict[str, Any]:
    _maybe_kill_self()
    return sweep.analyse(speed)


# --- the durable evaluation log and checkpoint ------------------------------------------------


class _Log:
    """The evaluation log: one JSON line per evaluation, appended and fsynced."""

    def __init__(self, path: Path, fresh: bool):
        self.path = path
        if fresh:
            self.file = open(path, "wb")
        else:
            self.file = open(path, "r+b" if path.exists() else "wb")
            self.file.seek(0, os.SEEK_END)

    def append(self, line: str) -> None:
        self.file.write((line.rstrip("\n") + "\n").encode("utf-8"))
        self.file.flush()
        os.fsync(self.file.fileno())

    def close(self) -> None:
        self.file.close()


def _read_log(path: Path) -> List[Dict[str, Any]]:
    """The complete lines of a log; a partial last line (a kill during its write) is cut off."""
    if not path.exists():
        return []
    data = path.read_bytes()
    end = data.rfind(b"\n") + 1
    if end < len(data):
        with open(path, "r+b") as file:
            file.truncate(end)
            os.fsync(file.fileno())
    lines = []
    for number, raw in enumerate(data[:end].splitlines(), start=1):
        if not raw.strip():
            continue
        try:
            lines.append(json.loads(raw))
        except json.JSONDecodeError as error:
            raise StudyError([(f"{path}:{number}", f"not a JSON line of an evaluation log: {error}")]) from None
    return lines


def _write_atomic(path: Path, text: str) -> None:
    temporary = path.with_name(path.name + ".tmp")
    with open(temporary, "w", encoding="utf-8") as file:
        file.write(text)
        file.flush()
        os.fsync(file.fileno())
    os.replace(temporary, path)


def _line_value(line: Dict[str, Any]) -> Optional[float]:
    f = line.get("f")
    if isinstance(f, (int, float)):
        return float(f)
    return {"inf": float("inf"), "-inf": float("-inf")}.get(f, float("nan"))


@dataclass
class StudyRun:
    """The outcome of :func:`run_study`."""

    #: Every evaluation's log line (the CLI's ``--out`` format), in id order.
    evaluations: List[Dict[str, Any]]
    #: ``(id, x, f)`` of the best finite evaluation, or None.
    best: Optional[Tuple[int, List[float], float]]
    finished: bool
    finish_message: Optional[str]
    #: GLODS' state at the end (the CLI's ``--state``).
    state: str
    #: The local minima found (GLODS' active points), best first.
    active_points: List[Dict[str, Any]]
    workers: int
    elapsed_s: float
    #: Evaluations made by this call (the others came from the log of an earlier run).
    evaluated_here: int
    #: Wall time of the evaluations (from the first task to the last value told), s: elapsed_s
    #: without joining or starting the cluster and without the reference run.
    evaluating_s: float = 0.0
    #: The original design's evaluation (with ``results``; outside the budget), or None.
    original_design: Optional[Dict[str, Any]] = None
    #: The GLODS fingerprint of the log (ids, points, values), as the CLI's and the page's.
    fingerprint: str = ""
    results: Optional[Dict[str, Any]] = field(default=None, repr=False)


def run_study(
    study: Union[railopt.StudyLike, StudySource],
    budget: Optional[int] = None,
    address: Optional[str] = None,
    *,
    out: Optional[Union[str, os.PathLike]] = None,
    checkpoint: Optional[Union[str, os.PathLike]] = None,
    poll_batch: int = 0,
    num_cpus: Optional[int] = None,
    results: Optional[Union[str, os.PathLike]] = None,
    progress: bool = False,
    fresh: bool = False,
    cpus_per_task: float = 1,
) -> StudyRun:
    """Optimises ``study`` with GLODS, each design point a Ray task.

    ``budget`` and ``poll_batch`` as ``railopt optimize --budget --min-poll-batch``; ``address``
    the cluster (None: a local one with ``num_cpus`` CPUs). ``out``: the evaluation log
    (default none: nothing survives the driver); ``checkpoint``: the GLODS state file (default
    ``OUT.state.json``). When the checkpoint exists the run resumes from it (``fresh``: start
    over). ``results``: write the page's results JSON there at the end. ``progress``: a tqdm bar.
    ``cpus_per_task``: the CPUs Ray reserves for each evaluation (more than 1 leaves fewer tasks
    in flight; the evaluations do not change).
    """
    source = study_source(study)
    errors = railopt.validate(source)
    if errors:
        raise StudyError(errors)
    if poll_batch < 0:
        raise StudyError([("poll_batch", f"{poll_batch}: must be >= 0")])
    if not cpus_per_task > 0:
        raise StudyError([("cpus_per_task", f"{cpus_per_task}: must be > 0")])
    started = time.monotonic()
    config = railopt._railopt.Glods.study_config(source.text, budget, poll_batch, None, None, 1e-3)
    out_path = None if out is None else Path(out)
    checkpoint_path = Path(checkpoint) if checkpoint is not None else (
        None if out_path is None else out_path.with_name(out_path.name + ".state.json")
    )
    study_key = fnv1a64(source.text)
    connect(address, num_cpus)
    workers = max(1, int(_cluster_cpus() // cpus_per_task))
    evaluate_task = _evaluate_task.options(num_cpus=cpus_per_task)

    saved = None
    if checkpoint_path is not None and checkpoint_path.exists() and not fresh:
        saved = _load_checkpoint(checkpoint_path, study_key)
    if saved is not None:
        glods = Glods.restore(saved["state"])
        if budget is not None and budget != glods.budget:
            glods.set_budget(budget)
        weights = saved["weights"]
        created_ms = saved.get("created_ms")
        original = saved.get("original_design")
    else:
        glods = Glods(config=config)
        weights, _ = ray.get(_reference_task.remote(source))
        created_ms = time.time() * 1000.0
        original = None
    # The original design's evaluation for the results record, beside the first batch.
    # The study's design (variables, original design) for the results record, read once.
    study_design = railopt.design(source) if results is not None else None
    original_task = None
    if study_design is not None and original is None:
        original_task = _original_design_task.remote(source, weights, study_design["original_x"])
    lines = _read_log(out_path) if (out_path is not None and saved is not None) else []
    log = None if out_path is None else _Log(out_path, fresh=saved is None)

    def store() -> None:
        if checkpoint_path is not None:
            _write_atomic(
                checkpoint_path,
                json.dumps({"format": CHECKPOINT_FORMAT, "study_key": study_key, "weights": weights,
                            "created_ms": created_ms, "original_design": original, "state": glods.state()}),
            )

    # A resumed run: logged values the state does not have yet are told from the log.
    pending = {i for i, _ in glods.ask()}
    for line in lines:
        if line.get("id") in pending:
            glods.tell(int(line["id"]), _line_value(line))
            pending.discard(line["id"])
    store()
    by_id: Dict[int, Dict[str, Any]] = {int(l["id"]): l for l in lines}

    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=glods.budget, initial=len(by_id), unit="eval", desc="railopt")
    evaluated_here = 0
    loop_started = time.monotonic()
    try:
        while True:
            batch = glods.ask()
            if not batch:
                break
            store()
            points = dict(batch)
            tasks = {evaluate_task.remote(source, weights, i, x): i for i, x in batch}
            while tasks:
                done, _ = ray.wait(list(tasks), num_returns=1)
                for ref in done:
                    evaluation_id = tasks.pop(ref)
                    try:
                        _, f, text = ray.get(ref)
                    except Exception as error:  # retries exhausted: a failed evaluation, logged
                        f = float("nan")
                        text = json.dumps({"error": f"Ray task failed: {type(error).__name__}: {error}",
                                           "f": "nan", "id": evaluation_id, "x": points[evaluation_id]})
                    if log is not None:
                        log.append(text)
                    glods.tell(evaluation_id, f)
                    store()
                    by_id[evaluation_id] = json.loads(text)
                    evaluated_here += 1
                    if bar is not None:
                        best = glods.best()
                        bar.set_postfix_str("best f " + ("—" if best is None else f"{best[2]:.6g}"), refresh=False)
                        bar.update(1)
    finally:
        if bar is not None:
            bar.close()
        if log is not None:
            log.close()

    evaluating = time.monotonic() - loop_started
    if original_task is not None:
        try:
            original = ray.get(original_task)
            store()
        except Exception as error:  # the record is then without it; the run is complete
            original = {"error": f"the original design could not be evaluated: {error}", "x": study_design["original_x"], "f": "nan"}
    elapsed = time.monotonic() - started
    evaluations = [by_id[i] for i in sorted(by_id)]
    run = StudyRun(
        evaluations=evaluations,
        best=glods.best(),
        finished=glods.finished,
        finish_message=glods.finish_message,
        state=glods.state(),
        active_points=glods.active_points(),
        workers=workers,
        elapsed_s=elapsed,
        evaluated_here=evaluated_here,
        evaluating_s=evaluating,
        original_design=original,
        fingerprint=glods.fingerprint(),
    )
    if results is not None:
        objective_weights = json.loads(weights)
        run.results = study_record(
            study_text=source.text,
            design=study_design,
            weights=objective_weights.get("weights"),
            glods_state=run.state,
            glods_config=config,
            lines=evaluations,
            reference=original,
            finished=run.finished,
            finish_message=run.finish_message,
            workers=workers,
            budget=glods.budget,
            poll_batch=poll_batch,
            elapsed_ms=elapsed * 1000.0,
            created_ms=created_ms,
        )
        Path(results).write_text(json.dumps(run.results, allow_nan=False) + "\n", encoding="utf-8")
    return run


def _load_checkpoint(path: Path, study_key: str) -> Dict[str, Any]:
    try:
        saved = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError) as error:
        raise StudyError([(str(path), f"cannot be read as a checkpoint: {error}")]) from None
    if not isinstance(saved, dict) or saved.get("format") != CHECKPOINT_FORMAT:
        raise StudyError([(str(path), f"not a railopt checkpoint (format {CHECKPOINT_FORMAT})")])
    if saved.get("study_key") != study_key:
        raise StudyError([(str(path), "belongs to another study; remove it or pass fresh=True (--fresh) to start over")])
    for key in ("state", "weights"):
        if not isinstance(saved.get(key), str):
            raise StudyError([(f"{path}: {key}", "missing")])
    return saved


def run_plan(plan: _studies.Plan, address: Optional[str] = None, num_cpus: Optional[int] = None) -> Dict[str, Any]:
    """A preliminary study (:func:`railopt.studies.screening_plan`, ``track_length_plan``,
    ``sensitivity_plan``): every case a Ray task, aggregated by the engine as the CLI does."""
    connect(address, num_cpus)

    def map_cases(cases: Sequence[Dict[str, Any]], base_dir: str) -> List[Dict[str, Any]]:
        return ray.get([_case_task.remote(c["name"], c["study"], base_dir) for c in cases])

    return plan.run(workers=_cluster_cpus(), map_cases=map_cases)


def stability_sweep(
    study: Union[railopt.StudyLike, StudySource],
    speeds: Sequence[float] = (5, 10, 15, 20, 25, 30, 35, 40),
    x: Optional[Sequence[float]] = None,
    address: Optional[str] = None,
    num_cpus: Optional[int] = None,
) -> Dict[str, Any]:
    """The linear critical speed with every speed a Ray task, then the bisection in the driver
    (:class:`railopt.studies.SpeedSweep`; the result of :func:`railopt.stability`)."""
    connect(address, num_cpus)
    sweep = _studies.SpeedSweep(study_source(study), [float(v) for v in speeds], None if x is None else [float(v) for v in x])
    analyses = ray.get([_speed_task.remote(sweep, v) for v in sweep.speeds])
    return sweep.result(analyses)
