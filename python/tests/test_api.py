"""The Python API against the `railopt` command line on the same study: the same engine, so the
same bits — an evaluation's f, DP, P, C and CV table (`railopt evaluate --json`), a run's summary
and every channel (`railopt simulate --json --channels`), GLODS' evaluations and state
(`railopt optimize --out --state`), the linear critical speed (`railopt stability --json`) —
and errors that name the field."""

from __future__ import annotations

import json
import math
import threading
import time

import numpy as np
import pytest

import railopt
from conftest import read_lines, run_cli, sequence, short_study


def test_an_evaluation_equals_the_cli_bit_for_bit(cli, study_file):
    out = run_cli(cli, "evaluate", study_file, "--x", "0.3", "--json")
    assert out.returncode == 0, out.stderr
    expected = json.loads(out.stdout)
    got = railopt.evaluate(study_file, [0.3])
    assert got.f.hex() == float(expected["f"]).hex()
    assert got.dp.hex() == float(expected["dp"]).hex()
    assert got.penalty.hex() == float(expected["penalty"]).hex()
    assert got.penalty_weight.hex() == float(expected["penalty_weight"]).hex()
    assert got.speed == expected["speed"] and got.nca == 0.3
    assert got.cv_table == expected["cv_table"]
    # everything else but the wall time of the run
    for record in (got.raw, expected):
        record["cost"].pop("wall_time_s", None)
    assert got.raw == expected


def test_the_default_design_point_is_the_original_design(cli, study_file):
    expected = json.loads(run_cli(cli, "evaluate", study_file, "--json").stdout)
    got = railopt.evaluate(short_study())
    assert got.x == expected["x"] and got.f.hex() == float(expected["f"]).hex()


def test_the_channels_equal_the_cli_csv(cli, study_file, tmp_path):
    csv = tmp_path / "channels.csv"
    out = run_cli(cli, "simulate", study_file, "--x", "0.6", "--json", "--channels", csv)
    assert out.returncode == 0, out.stderr
    summary = json.loads(out.stdout)
    run = railopt.simulate(study_file, x=[0.6])
    lines = [l for l in csv.read_text().splitlines() if not l.startswith("#")]
    header = lines[0].split(",")
    rows = [l.split(",") for l in lines[1:]]
    assert header[:3] == ["s", "t", "zone"] and header[3:] == list(run.channels)
    columns = list(zip(*rows))
    assert np.array_equal(run.s, np.array(columns[0], dtype=float))
    assert np.array_equal(run.t, np.array(columns[1], dtype=float))
    assert run.zone == list(columns[2])
    for k, name in enumerate(header[3:], start=3):
        cli_values = np.array(columns[k], dtype=float)
        assert np.array_equal(run.channels[name].view(np.uint64), cli_values.view(np.uint64)), name
    for record in (run.summary, summary):
        record.pop("wall_time_s", None)
        record.pop("channels", None)
    assert run.summary == summary
    assert run.sample_rate_hz == 200.0 and not run.derailed


def test_an_invalid_study_raises_study_error_naming_the_field():
    study = short_study()
    study["design_variables"][0]["upper"] = -1.0
    assert railopt.validate(study), "an upper bound below the lower one must be reported"
    path, _ = railopt.validate(study)[0]
    assert path.startswith("design_variables[0]")
    with pytest.raises(railopt.StudyError) as error:
        railopt.simulate(study)
    assert error.value.path.startswith("design_variables[0]")
    assert isinstance(error.value, ValueError)


@pytest.mark.parametrize(
    "study, path",
    [
        ('{"name": 1', ""),  # malformed JSON: no field, the line and column in the message
        ({**short_study(), "schema": "2"}, "schema"),
        ({**short_study(), "run": {**short_study()["run"], "nca": "fast"}}, "run.nca"),
    ],
)
def test_malformed_documents_name_where(study, path):
    with pytest.raises(railopt.StudyError) as error:
        railopt.evaluate(study, [0.1])
    assert error.value.path == path, error.value.errors


def test_a_design_point_of_the_wrong_length_names_x():
    with pytest.raises(railopt.StudyError) as error:
        railopt.simulate(short_study(), x=[0.1, 0.2])
    assert "x" in error.value.path or "design" in error.value.path, error.value.errors


def test_a_missing_study_file_names_the_study(tmp_path):
    with pytest.raises(railopt.StudyError) as error:
        railopt.simulate(tmp_path / "absent.json")
    assert error.value.path == "study"


def test_bad_weights_name_the_weights():
    with pytest.raises(railopt.StudyError) as error:
        railopt.Objective(short_study(), weights="{not json")
    assert error.value.path == "weights"


def test_glods_refuses_unknown_and_repeated_values():
    opt = railopt.Glods(short_study(), budget=4)
    batch = opt.ask()
    with pytest.raises(railopt.GlodsError):
        opt.tell(999, 1.0)
    opt.tell(batch[0][0], 1.0)
    with pytest.raises(railopt.GlodsError):
        opt.tell(batch[0][0], 2.0)
    with pytest.raises(railopt.GlodsError):
        railopt.Glods.restore("{}")
    with pytest.raises(railopt.StudyError) as error:
        railopt.Glods(short_study(), stop="sometimes")
    assert error.value.path == "stop"


def drive(opt: railopt.Glods, objective: railopt.Objective) -> None:
    while True:
        batch = opt.ask()
        if not batch:
            return
        for i, x in reversed(batch):  # any order: GLODS merges a batch in generation order
            opt.tell(i, objective.evaluate(x).f)


def test_glods_ask_tell_gives_the_evaluations_of_railopt_optimize(cli, study_file, tmp_path):
    out = tmp_path / "evals.jsonl"
    done = run_cli(cli, "optimize", study_file, "--budget", "8", "--workers", "2", "--out", out, "--json")
    assert done.returncode == 0, done.stderr
    opt = railopt.Glods(study_file, budget=8)
    drive(opt, railopt.Objective(study_file))
    logged = [{"id": i, "x": x, "f": f} for i, x, f in opt.evaluations()]
    assert sequence(logged) == sequence(read_lines(out))
    assert opt.finished and "budget" in opt.finish_message
    best = opt.best()
    assert best is not None and best[2] == min(l["f"] for l in read_lines(out) if isinstance(l["f"], float))


def test_any_arrival_order_gives_the_same_evaluations(study_file):
    # 64 workers finish a batch in any order; GLODS merges it in generation order.
    import random

    objective = railopt.Objective(study_file)
    values = {}
    reference = railopt.Glods(study_file, budget=10)
    drive(reference, objective)
    for seed in range(3):
        rng = random.Random(seed)
        opt = railopt.Glods(study_file, budget=10)
        while True:
            batch = opt.ask()
            if not batch:
                break
            rng.shuffle(batch)
            for i, x in batch:
                key = tuple(x)
                if key not in values:
                    values[key] = objective.evaluate(x).f
                opt.tell(i, values[key])
        assert opt.fingerprint() == reference.fingerprint()


def test_the_cli_state_resumes_in_python_and_the_python_state_in_the_cli(cli, study_file, tmp_path):
    # The CLI stops at 4 evaluations; Python takes its state to 8. And the other way round.
    state = tmp_path / "state.json"
    assert run_cli(cli, "optimize", study_file, "--budget", "4", "--state", state).returncode == 0
    opt = railopt.Glods.restore(state.read_text())
    opt.set_budget(8)
    drive(opt, railopt.Objective(study_file))
    reference = railopt.Glods(study_file, budget=8)
    drive(reference, railopt.Objective(study_file))
    assert opt.fingerprint() == reference.fingerprint()
    assert opt.state() == reference.state()

    half = railopt.Glods(study_file, budget=4)
    drive(half, railopt.Objective(study_file))
    (tmp_path / "py-state.json").write_text(half.state())
    out = tmp_path / "rest.jsonl"
    done = run_cli(cli, "optimize", study_file, "--budget", "8", "--resume", tmp_path / "py-state.json",
                   "--state", tmp_path / "py-state.json", "--out", out)
    assert done.returncode == 0, done.stderr
    assert railopt.Glods.restore((tmp_path / "py-state.json").read_text()).fingerprint() == reference.fingerprint()


def test_the_objective_pickles_with_its_weights():
    import pickle

    objective = railopt.Objective(short_study())
    copy = pickle.loads(pickle.dumps(objective))
    assert copy.weights == objective.weights
    assert copy.evaluate([0.2]).f.hex() == objective.evaluate([0.2]).f.hex()


def test_simulations_release_the_gil():
    # Two threads: while one simulation runs, the other thread keeps executing Python. With the
    # GIL held, the counter would stay still for the whole run (≈ 0.3 s).
    ticks = []
    stop = threading.Event()

    def count():
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    counter = threading.Thread(target=count)
    counter.start()
    try:
        start = time.perf_counter()
        railopt.simulate(short_study())
        end = time.perf_counter()
    finally:
        stop.set()
        counter.join()
    during = [t for t in ticks if start < t < end]
    gaps = np.diff(during) if len(during) > 1 else np.array([end - start])
    assert len(during) > 10 and gaps.max() < 0.5 * (end - start)


def test_the_linear_critical_speed_equals_railopt_stability(cli, study_file):
    out = run_cli(cli, "stability", study_file, "--speeds", "5:40:5", "--json")
    assert out.returncode == 0, out.stderr
    expected = json.loads(out.stdout)["critical_speed"]
    scan = railopt.stability(study_file, speeds=[5, 10, 15, 20, 25, 30, 35, 40])
    assert scan["critical_speed"]["kind"] == expected["kind"] == "crossing"
    assert scan["critical_speed"]["speed_mps"] == expected["speed_mps"]
    # The paper's vehicle as printed hunts: critical speed ≈ 10 m/s (an independent model agrees).
    assert 8.0 < expected["speed_mps"] < 13.0
    sweep = railopt.studies.stability_sweep(study_file, speeds=[5, 10, 15, 20, 25, 30, 35, 40], workers=2)
    assert sweep["critical_speed"] == scan["critical_speed"]


def test_the_track_length_study_equals_the_cli(cli, study_file):
    out = run_cli(cli, "track-length", study_file, "--sections", "2", "--json")
    assert out.returncode == 0, out.stderr
    expected = json.loads(out.stdout)
    got = railopt.studies.track_length(study_file, sections=2)
    assert _without_wall_times(got) == _without_wall_times(expected)
    assert got["cost"]["steps"] == expected["cost"]["steps"] > 0


def test_the_sensitivity_study_equals_the_cli(cli, study_file):
    out = run_cli(cli, "sensitivity", study_file, "--variables", "13", "--values", "0.4,0.6", "--json")
    assert out.returncode == 0, out.stderr
    expected = json.loads(out.stdout)
    got = railopt.studies.sensitivity(study_file, variables=[13], values=[0.4, 0.6], workers=2)
    assert _without_wall_times(got) == _without_wall_times(expected)
    assert len(got["runs"]) >= 2 if "runs" in got else got


def _without_wall_times(value):
    if isinstance(value, dict):
        return {k: _without_wall_times(v) for k, v in value.items() if k not in ("wall_time_s", "workers")}
    if isinstance(value, list):
        return [_without_wall_times(v) for v in value]
    return value


def test_a_plan_refuses_runs_that_are_not_its_cases(study_file):
    plan = railopt.studies.track_length_plan(study_file, sections=2)
    with pytest.raises(railopt.StudyError) as error:
        plan.result([{"name": "nope", "case_cv": {"kind": "derailed"}, "cost": {}}])
    assert error.value.path.startswith("cases")
    assert math.isfinite(plan.cases[0]["length_m"])
