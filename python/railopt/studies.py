"""The paper's preliminary studies and the stability speed sweep, as batches of independent cases.

Each study is a :class:`Plan`: its cases (each a study document to run as it stands), made by
the engine exactly as ``railopt screening | track-length | sensitivity`` makes them, and the
aggregation of their runs (:meth:`Plan.result`), which takes the runs in any order. Here the
cases run on local threads (the engine releases the GIL); :mod:`railopt.ray` runs the same
plans as Ray task batches. Either way the result equals the CLI's ``--json`` output.

- :func:`screening` — §4.1, Figures 11–12: CVs of scenarios T1–T6 as % of the limits
- :func:`track_length` — §4.2, Figures 14–17: how many sections until every CV settles
- :func:`sensitivity` — §4.4, Table 6, eq. 12, Figures 18–19: ΔDP of every design variable
- :func:`stability_sweep` — the linear critical speed from one analysis per speed, bisected
  between the last stable and the first unstable speed as ``railopt stability`` does
"""

from __future__ import annotations

import json
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from typing import Any, Callable, Dict, List, Optional, Sequence

from . import StudyLike, StudySource, _design_point, _railopt, study_source

__all__ = [
    "Plan",
    "SpeedSweep",
    "run_case",
    "screening",
    "screening_plan",
    "sensitivity",
    "sensitivity_plan",
    "stability_sweep",
    "track_length",
    "track_length_plan",
]


def run_case(name: str, case_study: str, base_dir: str = "") -> Dict[str, Any]:
    """One case run and post-processed: ``{name, case_cv, cost}``."""
    return json.loads(_railopt.run_case(name, case_study, base_dir))


@dataclass(frozen=True)
class Plan:
    """The cases of a study and how to aggregate their runs."""

    kind: str
    source: StudySource
    #: ``[{name, study, length_m, speed_mps, simulated_s}]``, in plan order.
    cases: List[Dict[str, Any]]
    arguments: Dict[str, Any]

    def result(self, runs: Sequence[Dict[str, Any]], workers: int = 1) -> Dict[str, Any]:
        """The study's result from the cases' runs (``run_case`` outputs, any order)."""
        text = json.dumps(list(runs))
        a = self.arguments
        if self.kind == "screening":
            out = _railopt.screening_result(self.source.text, a["scenarios"], text, workers)
        elif self.kind == "track_length":
            out = _railopt.track_length_result(self.source.text, a["sections"], a["band"], text)
        else:
            out = _railopt.sensitivity_result(self.source.text, a["chi"], a["values"], a["variables"], text, workers)
        return json.loads(out)

    def run(self, workers: Optional[int] = None, map_cases: Optional[Callable[..., List[Dict[str, Any]]]] = None) -> Dict[str, Any]:
        """Runs every case (on ``workers`` local threads, default one per core) and aggregates."""
        if map_cases is None:
            runs = _run_local(self.cases, self.source.base_dir, workers)
        else:
            runs = map_cases(self.cases, self.source.base_dir)
        return self.result(runs, workers or 1)


def _run_local(cases: Sequence[Dict[str, Any]], base_dir: str, workers: Optional[int]) -> List[Dict[str, Any]]:
    with ThreadPoolExecutor(max_workers=workers) as pool:
        return list(pool.map(lambda case: run_case(case["name"], case["study"], base_dir), cases))


def screening_plan(study: StudyLike, scenarios: Optional[Sequence[str]] = None) -> Plan:
    source = study_source(study)
    names = None if scenarios is None else [str(s) for s in scenarios]
    cases = json.loads(_railopt.screening_plan(source.text, names))
    return Plan("screening", source, cases, {"scenarios": names})


def track_length_plan(study: StudyLike, sections: int = 30, band: float = 0.05) -> Plan:
    source = study_source(study)
    cases = json.loads(_railopt.track_length_plan(source.text, int(sections), float(band)))
    return Plan("track_length", source, cases, {"sections": int(sections), "band": float(band)})


def sensitivity_plan(
    study: StudyLike,
    chi: float = 0.1,
    values: Optional[Sequence[float]] = None,
    variables: Optional[Sequence[int]] = None,
) -> Plan:
    source = study_source(study)
    values_list = None if values is None else [float(v) for v in values]
    variables_list = None if variables is None else [int(k) for k in variables]
    cases = json.loads(_railopt.sensitivity_plan(source.text, float(chi), values_list, variables_list))
    return Plan("sensitivity", source, cases, {"chi": float(chi), "values": values_list, "variables": variables_list})


def screening(study: StudyLike, scenarios: Optional[Sequence[str]] = None, workers: Optional[int] = None) -> Dict[str, Any]:
    """``railopt screening --json``: every scenario's CVs as % of the limits."""
    return screening_plan(study, scenarios).run(workers)


def track_length(study: StudyLike, sections: int = 30, band: float = 0.05) -> Dict[str, Any]:
    """``railopt track-length --json``: every CV over the first 1..N sections and where it settles."""
    return track_length_plan(study, sections, band).run(1)


def sensitivity(
    study: StudyLike,
    chi: float = 0.1,
    values: Optional[Sequence[float]] = None,
    variables: Optional[Sequence[int]] = None,
    workers: Optional[int] = None,
) -> Dict[str, Any]:
    """``railopt sensitivity --json``: DP of every run, ΔDP and the ranking of the variables."""
    return sensitivity_plan(study, chi, values, variables).run(workers)


def _least_stable(analysis: Dict[str, Any]) -> Optional[Dict[str, Any]]:
    modes = [m for m in analysis.get("modes", []) if not m.get("drive_or_invariance")]
    return max(modes, key=lambda m: m["real"]) if modes else None


@dataclass(frozen=True)
class SpeedSweep:
    """A linear stability sweep: one analysis per speed (independent cases), then the bisection
    between the last stable and the first unstable speed."""

    source: StudySource
    speeds: List[float]
    x: Optional[List[float]]

    def analyse(self, speed: float) -> Dict[str, Any]:
        """The least stable mode at one speed: ``{speed_mps, least_stable}``."""
        analysis = json.loads(_railopt.stability_analysis(self.source.text, float(speed), self.x, None))
        return {"speed_mps": analysis["speed_mps"], "least_stable": _least_stable(analysis)}

    def result(self, analyses: Sequence[Dict[str, Any]]) -> Dict[str, Any]:
        """``{speeds, critical_speed}`` as :func:`railopt.stability` (``railopt stability``)."""
        ordered = sorted(analyses, key=lambda a: a["speed_mps"])
        growth = [float("-inf") if a["least_stable"] is None else a["least_stable"]["real"] for a in ordered]
        first = next((k for k, g in enumerate(growth) if g > 0.0), None)
        if first is None:
            last = ordered[-1]
            critical = {"kind": "stable_throughout", "speed_mps": last["speed_mps"], "mode": last["least_stable"]}
        elif first == 0:
            critical = {"kind": "unstable_at_lowest", "speed_mps": ordered[0]["speed_mps"], "mode": ordered[0]["least_stable"]}
        else:
            critical = json.loads(
                _railopt.stability_critical_speed(
                    self.source.text, ordered[first - 1]["speed_mps"], ordered[first]["speed_mps"], self.x
                )
            )
        return {"speeds": list(ordered), "critical_speed": critical}


def stability_sweep(
    study: StudyLike,
    speeds: Sequence[float] = (5, 10, 15, 20, 25, 30, 35, 40),
    x: Optional[Sequence[float]] = None,
    workers: Optional[int] = None,
) -> Dict[str, Any]:
    """The linear critical speed with the speeds analysed in parallel (local threads)."""
    sweep = SpeedSweep(study_source(study), [float(v) for v in speeds], _design_point(x))
    with ThreadPoolExecutor(max_workers=workers) as pool:
        analyses = list(pool.map(sweep.analyse, sweep.speeds))
    return sweep.result(analyses)
