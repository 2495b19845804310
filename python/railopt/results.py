"""The page's results format (web/records.ts ``StudyRecord``, exported by the results card's
"Export results JSON" and read back by "Open results JSON…", web/results-data.ts
``parseStudyRecord``), written from an optimisation's evaluation log, so a study run on a cluster
opens in the page like one run there.

Non-finite numbers are written as the page writes them: "inf", "-inf", "nan". The record's
``key`` is the FNV-1a 64 hash (web/store.ts ``fnv1a64``) of the study's compact JSON text as
Python writes it; the page uses the key only to store the record, so a differing number format
(Python's ``1000000.0`` against JavaScript's ``1000000``) only gives the study another slot.
"""

from __future__ import annotations

import json
import math
import time
from typing import Any, Dict, List, Optional, Sequence

__all__ = ["fnv1a64", "evaluation_record", "study_record"]


def fnv1a64(text: str) -> str:
    """FNV-1a 64-bit of the UTF-8 bytes of ``text``, 16 hex digits (web/store.ts)."""
    value = 0xCBF29CE484222325
    for byte in text.encode("utf-8"):
        value ^= byte
        value = (value * 0x100000001B3) & 0xFFFFFFFFFFFFFFFF
    return f"{value:016x}"


def _page_number(value: Any) -> Any:
    """A number as the page's JSON holds it: finite numbers as they are, else "inf"/"-inf"/"nan"."""
    if isinstance(value, str) and value in ("inf", "-inf", "nan"):
        return value
    if value is None:
        return "nan"
    number = float(value)
    if math.isnan(number):
        return "nan"
    if math.isinf(number):
        return "inf" if number > 0 else "-inf"
    return value


def evaluation_record(line: Dict[str, Any], role: str = "glods") -> Dict[str, Any]:
    """The page's ``EvaluationRecord`` (web/records.ts ``recordOf`` / ``failedRecord``) of one
    line of the evaluation log (``railopt optimize --out``)."""
    cost = line.get("cost") or {}
    failed = line.get("error")
    record: Dict[str, Any] = {
        "id": line.get("id") if role == "glods" else None,
        "role": role,
        "x": [_page_number(v) for v in line.get("x", [])],
        "f": _page_number(line.get("f")),
        "dp": _page_number(line.get("dp")),
        "nca": _page_number(line.get("nca")),
        "speed": _page_number(line.get("speed")),
        "penalty": _page_number(line.get("penalty")),
        "derailed": bool(line.get("derailed", False)),
        "derailment_reason": line.get("derailment_reason"),
        "failed": None if failed is None else str(failed),
        "cv_table": line.get("cv_table"),
        "wall_ms": _page_number((cost.get("wall_time_s") or 0.0) * 1000.0),
        "steps": cost.get("steps", 0),
    }
    for key in ("linear_stability", "comfort", "comfort_term"):
        if line.get(key) is not None:
            record[key] = line[key]
    if line.get("scenarios"):
        record["scenarios"] = [
            {
                "name": s["name"],
                "weight": s["weight"],
                "f": _page_number(s["evaluation"].get("f")),
                "dp": _page_number(s["evaluation"].get("dp")),
                "penalty": _page_number(s["evaluation"].get("penalty")),
            }
            for s in line["scenarios"]
        ]
    return record


def study_record(
    *,
    study_text: str,
    design: Dict[str, Any],
    weights: Optional[Dict[str, Any]],
    glods_state: Optional[str],
    glods_config: str,
    lines: Sequence[Dict[str, Any]],
    reference: Optional[Dict[str, Any]] = None,
    finished: bool = True,
    finish_message: Optional[str] = None,
    workers: int = 1,
    budget: int = 0,
    poll_batch: int = 0,
    elapsed_ms: float = 0.0,
    created_ms: Optional[float] = None,
) -> Dict[str, Any]:
    """The page's ``StudyRecord`` of a run: its study, design, weights, GLODS state, the original
    design's evaluation (``reference``, role "reference", as the page's run keeps it first) and
    the evaluations in id order."""
    study = json.loads(study_text)
    now = time.time() * 1000.0
    evaluations: List[Dict[str, Any]] = [] if reference is None else [evaluation_record(reference, "reference")]
    evaluations += [evaluation_record(line) for line in sorted(lines, key=lambda l: l["id"])]
    return {
        "key": fnv1a64(json.dumps(study, separators=(",", ":"), ensure_ascii=False)),
        "name": str(study.get("name", "study")),
        "study": study_text,
        "design": design,
        "weights": None if weights is None else json.dumps(weights),
        "glods_state": glods_state,
        "evaluations": evaluations,
        "status": "finished" if finished else "paused",
        "finish_message": finish_message,
        "workers": workers,
        "created": created_ms if created_ms is not None else now,
        "updated": now,
        "budget": budget,
        "poll_batch": poll_batch,
        "elapsed_ms": elapsed_ms,
        "glods_config": glods_config,
    }
