"""railopt for Python: the engine of the railopt page and command line (the same Rust crate,
built with PyO3), for scripting studies and running them on a cluster (:mod:`railopt.ray`).

A study is the JSON document of the page and the CLI, given as a dict, as JSON text or as the
path of a file (measured-irregularity files are then read beside it). Design points ``x`` are in
the design variables' own units (N/m, N·s/m, m/s²), one value per ``design_variables`` entry.

- :func:`default_study`, :func:`scenario_study`, :func:`validate`, :func:`design`
- :func:`simulate` — one run (``railopt simulate``): summary and channels as numpy arrays
- :func:`evaluate`, :class:`Objective` — f, DP, P, C and the CV table (``railopt evaluate``;
  paper eq. 7–18, EN 14363 post-processing)
- :class:`Glods` — the GLODS optimiser (paper §5.2) as an ask/tell object whose state is the
  one the CLI (``--state``) and the page (IndexedDB, share links) store
- :func:`stability` — the linear critical speed (``railopt stability``)
- :mod:`railopt.studies` — the preliminary studies (screening, track length, sensitivity)

Errors are :class:`StudyError` (with ``path``, the field), :class:`SimulationError` and
:class:`GlodsError`. Simulations release the GIL, so threads run them in parallel.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import _railopt
from .errors import GlodsError, RailoptError, SimulationError, StudyError

__all__ = [
    "Evaluation",
    "Glods",
    "GlodsError",
    "Objective",
    "RailoptError",
    "Simulation",
    "SimulationError",
    "StudyError",
    "default_study",
    "design",
    "evaluate",
    "scenario_study",
    "simulate",
    "stability",
    "study_source",
    "studies",
    "validate",
    "__version__",
]

__version__: str = _railopt.version()

#: A study: a dict, JSON text, or the path of a study file.
StudyLike = Union[Mapping[str, Any], str, "os.PathLike[str]"]


@dataclass(frozen=True)
class StudySource:
    """A study as the engine reads it: its JSON text and the directory of its files."""

    text: str
    base_dir: str = ""

    def as_dict(self) -> Dict[str, Any]:
        return json.loads(self.text)


def study_source(study: Union[StudyLike, StudySource]) -> StudySource:
    """The JSON text (and base directory) of a study given as a dict, JSON text or a path."""
    if isinstance(study, StudySource):
        return study
    if isinstance(study, Mapping):
        try:
            return StudySource(json.dumps(study, allow_nan=False))
        except (TypeError, ValueError) as error:
            raise StudyError([("study", f"cannot be written as JSON: {error}")]) from None
    if isinstance(study, (str, os.PathLike)):
        text = os.fspath(study)
        if isinstance(study, str) and text.lstrip().startswith("{"):
            return StudySource(text)
        path = Path(text)
        try:
            return StudySource(path.read_text(encoding="utf-8"), str(path.resolve().parent))
        except OSError as error:
            raise StudyError([("study", f"{path}: {error.strerror or error}")]) from None
    raise StudyError([("study", f"expected a dict, JSON text or a path, got {type(study).__name__}")])


def _design_point(x: Optional[Iterable[float]]) -> Optional[List[float]]:
    if x is None:
        return None
    try:
        values = [float(v) for v in x]
    except (TypeError, ValueError):
        raise StudyError([("x", "expected a sequence of numbers")]) from None
    return values


def _number(value: Any) -> float:
    """A number of the engine's JSON: numbers, or "inf" / "-inf" / "nan" (and null as NaN)."""
    if isinstance(value, (int, float)):
        return float(value)
    return {"inf": float("inf"), "-inf": float("-inf")}.get(value, float("nan"))


def default_study() -> Dict[str, Any]:
    """The paper's study: its vehicle (Tables 1–2), track T1 (Table 4), Table 3's post-processing,
    the Table 7 design variables and the optimiser settings of §5.2."""
    return json.loads(_railopt.default_study())


def scenario_study(name: str) -> Dict[str, Any]:
    """The default study on scenario T1 … T6 of the paper's Table 4."""
    return json.loads(_railopt.scenario_study(name))


def validate(study: Union[StudyLike, StudySource]) -> List[Tuple[str, str]]:
    """Every error of a study as ``(path, message)``; empty when it is valid."""
    return [(p, m) for p, m in _railopt.validate(study_source(study).text)]


def design(study: Union[StudyLike, StudySource]) -> Dict[str, Any]:
    """The study's design variables (label, unit, bounds, original value), the original design
    ``original_x``, the index of the NCA variable and the GLODS configuration it asks for."""
    return json.loads(_railopt.study_design(study_source(study).text))


@dataclass(frozen=True)
class Simulation:
    """One run: the summary of ``railopt simulate --json`` and the recorded channels, sampled
    along the track as in the CLI's channels CSV (``s``, ``t``, ``zone`` and every channel)."""

    summary: Dict[str, Any]
    sample_rate_hz: float
    s: np.ndarray
    t: np.ndarray
    zone: List[str]
    channels: Dict[str, np.ndarray]

    @property
    def derailed(self) -> bool:
        return self.summary.get("derailment") is not None

    def channel(self, name: str) -> np.ndarray:
        try:
            return self.channels[name]
        except KeyError:
            raise StudyError([("channel", f"\"{name}\" is not a recorded channel")]) from None


def _array(raw: bytes) -> np.ndarray:
    return np.frombuffer(raw, dtype="<f8").copy()


def simulate(
    study: Union[StudyLike, StudySource],
    x: Optional[Sequence[float]] = None,
    scenario: Optional[str] = None,
) -> Simulation:
    """One run of the study (``railopt simulate``): static equilibrium, then the run at V(NCA)
    over the whole track. ``x``: a design point (default: the study as it stands);
    ``scenario``: T1 … T6 (Table 4) or one of the study's ``scenarios``."""
    source = study_source(study)
    summary, rate, s, t, zones, names, values = _railopt.simulate(
        source.text, _design_point(x), scenario, source.base_dir
    )
    return Simulation(
        summary=json.loads(summary),
        sample_rate_hz=rate,
        s=_array(s),
        t=_array(t),
        zone=list(zones),
        channels={name: _array(raw) for name, raw in zip(names, values)},
    )


@dataclass(frozen=True)
class Evaluation:
    """One design point scored (paper eq. 7–18): f, the Dynamic Performance index DP, the
    penalty P, its weight C, the speed, the CV table; f = DP = +inf when the run derailed."""

    x: List[float]
    f: float
    dp: float
    penalty: float
    penalty_weight: float
    nca: float
    speed: float
    derailed: bool
    derailment_reason: Optional[str]
    cv_table: Optional[Dict[str, Any]]
    comfort: Optional[Dict[str, Any]]
    #: The whole evaluation as the engine wrote it (cost, linear stability, scenarios …).
    raw: Dict[str, Any] = field(repr=False)

    @staticmethod
    def from_json(text: str) -> "Evaluation":
        raw = json.loads(text)
        return Evaluation(
            x=[float(v) for v in raw["x"]],
            f=_number(raw.get("f")),
            dp=_number(raw.get("dp")),
            penalty=_number(raw.get("penalty")),
            penalty_weight=_number(raw.get("penalty_weight")),
            nca=_number(raw.get("nca")),
            speed=_number(raw.get("speed")),
            derailed=bool(raw.get("derailed")),
            derailment_reason=raw.get("derailment_reason"),
            cv_table=raw.get("cv_table"),
            comfort=raw.get("comfort"),
            raw=raw,
        )


class Objective:
    """f(x) of a study. The weights of eq. (11) are fixed when it is made: the study's own
    (``objective.weights`` fixed), the ``weights`` given (:attr:`weights`, from another
    objective), or from a reference run of the study's original design made here (one run,
    per scenario for a multi-scenario study). Picklable: it travels to Ray tasks with its
    weights, so no task repeats the reference run."""

    def __init__(self, study: Union[StudyLike, StudySource], weights: Optional[str] = None):
        self._source = study_source(study)
        self._native = _railopt.Objective(self._source.text, self._source.base_dir, weights)
        self._weights: str = self._native.weights_json()

    @property
    def weights(self) -> str:
        """The weights of every objective of the study (JSON text)."""
        return self._weights

    @property
    def source(self) -> StudySource:
        return self._source

    @property
    def reference_wall_time_s(self) -> float:
        """Wall time of the reference runs made here (0 when the weights were given)."""
        return self._native.reference_wall_time_s()

    def evaluate(self, x: Sequence[float]) -> Evaluation:
        """The evaluation of design point ``x`` (raises :class:`SimulationError` if the run
        cannot be made; a derailment is a result)."""
        return Evaluation.from_json(self._native.evaluate(_design_point(x) or []))

    def evaluate_line(self, evaluation_id: int, x: Sequence[float]) -> Tuple[float, str]:
        """``(f, line)``: the value for GLODS (NaN when the evaluation could not be made) and the
        line ``railopt optimize --out`` writes for evaluation ``evaluation_id`` (JSON text, the
        CLI's bytes)."""
        return self._native.evaluate_line(int(evaluation_id), _design_point(x) or [])

    def __reduce__(self):
        return (Objective, (self._source, self._weights))


def evaluate(
    study: Union[StudyLike, StudySource],
    x: Optional[Sequence[float]] = None,
    weights: Optional[str] = None,
) -> Evaluation:
    """One design point end to end, as ``railopt evaluate --json``: the run, the EN 14363
    post-processing with the study's settings, and f with the study's weights (fixed, or from a
    reference run of the original design, one extra run). ``x`` default: the original design."""
    source = study_source(study)
    point = _design_point(x)
    if point is None:
        point = design(source)["original_x"]
    return Objective(source, weights).evaluate(point)


class Glods:
    """GLODS (paper §5.2) as an ask/tell object over a study's design variables.

    ``Glods(study, budget=…, poll_batch=…)`` is configured exactly as ``railopt optimize STUDY
    --budget … --min-poll-batch …`` (the study's bounds, seed, search and stop), so the same
    values told give the same points as the CLI and the page. ``ask()`` returns the batch's
    ``(id, x)`` points; ``tell`` takes their values in any order (NaN or None: a failed
    evaluation). ``state()`` is the JSON state of the CLI's ``--state`` and of the page's record;
    :meth:`restore` continues from it."""

    def __init__(
        self,
        study: Optional[Union[StudyLike, StudySource]] = None,
        *,
        budget: Optional[int] = None,
        poll_batch: int = 0,
        poll_chunk: Optional[int] = None,
        stop: Optional[str] = None,
        tolerance: float = 1e-3,
        config: Optional[Union[str, Mapping[str, Any]]] = None,
    ):
        if (study is None) == (config is None):
            raise StudyError([("study", "give either a study or a GLODS config")])
        if config is None:
            text = study_source(study).text
            config = _railopt.Glods.study_config(text, budget, poll_batch, poll_chunk, stop, tolerance)
        elif not isinstance(config, str):
            config = json.dumps(config)
        self._native = _railopt.Glods(config)

    @classmethod
    def restore(cls, state: str) -> "Glods":
        """The optimiser of a stored state (the CLI's ``--state`` file, the page's record)."""
        optimizer = cls.__new__(cls)
        optimizer._native = _railopt.Glods.restore(state)
        return optimizer

    def ask(self) -> List[Tuple[int, List[float]]]:
        """The points of the current batch not yet told; empty when the run is finished."""
        return list(self._native.ask()[1])

    def tell(self, ids: Union[int, Sequence[int]], values: Union[float, None, Sequence[Optional[float]]] = None) -> None:
        """Values of asked points: ``tell(ids, values)``, ``tell(id, value)`` or
        ``tell([(id, value), …])``."""
        if values is None and not isinstance(ids, int):
            pairs = [(int(i), None if v is None else float(v)) for i, v in ids]  # type: ignore[misc]
        elif isinstance(ids, int):
            pairs = [(ids, None if values is None else float(values))]  # type: ignore[arg-type]
        else:
            values_list = list(values)  # type: ignore[arg-type]
            if len(values_list) != len(ids):
                raise GlodsError(f"tell: {len(ids)} ids but {len(values_list)} values")
            pairs = [(int(i), None if v is None else float(v)) for i, v in zip(ids, values_list)]
        self._native.tell(pairs)

    def state(self) -> str:
        return self._native.state()

    def set_budget(self, budget: int) -> None:
        self._native.set_budget(budget)

    @property
    def budget(self) -> int:
        return self._native.budget()

    @property
    def finished(self) -> bool:
        return self._native.is_finished()

    @property
    def finish_message(self) -> Optional[str]:
        return self._native.finish_message()

    @property
    def evaluations_used(self) -> int:
        return self._native.evaluations_used()

    def best(self) -> Optional[Tuple[int, List[float], float]]:
        """``(id, x, f)`` of the best finite evaluation so far."""
        return self._native.best()

    def evaluations(self) -> List[Tuple[int, List[float], Optional[float]]]:
        """The evaluation log ``(id, x, f)`` in id order (f None while not told)."""
        return self._native.evaluations()

    def active_points(self) -> List[Dict[str, Any]]:
        """The local minima found: GLODS' active points, best first."""
        return json.loads(self._native.active_points())

    def fingerprint(self) -> str:
        """FNV-1a fingerprint of the log (ids, points, values bit for bit), as the CLI's and
        the page's."""
        return self._native.fingerprint()


def stability(
    study: Union[StudyLike, StudySource],
    x: Optional[Sequence[float]] = None,
    speeds: Optional[Sequence[float]] = None,
) -> Dict[str, Any]:
    """The linear stability scan of ``railopt stability``: the least stable mode at every speed
    (m/s, default 5, 10, …, 40) and the linear critical speed bisected between the last stable
    and the first unstable one."""
    grid = [float(v) for v in (speeds if speeds is not None else range(5, 45, 5))]
    return json.loads(_railopt.stability_scan(study_source(study).text, grid, _design_point(x)))


from . import studies  # noqa: E402  (uses the names above)
