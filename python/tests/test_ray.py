"""Studies on a Ray cluster (a 2-CPU head node on this machine, `ray start --head`): the
evaluations (ids, points, values) of `railopt.ray.run_study` equal `railopt optimize`'s for the
same study and budget; a driver killed with SIGKILL mid-run resumes with the same command and
ends with the uninterrupted run's evaluations, none made twice; a worker process killed during
a task is retried by Ray without losing the evaluation; the preliminary studies and the
stability sweep as task batches equal the local runs; the results JSON opens in the page's
reader (web/results-data.ts parseStudyRecord)."""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

ray = pytest.importorskip("ray")

import railopt  # noqa: E402
import railopt.ray as rray  # noqa: E402
from conftest import REPO, read_lines, run_cli, sequence  # noqa: E402

BUDGET = 10


@pytest.fixture()
def connected(ray_cluster):
    """This process as a driver of the test cluster."""
    ray.init(address=ray_cluster, log_to_driver=False)
    try:
        yield ray_cluster
    finally:
        ray.shutdown()


@pytest.fixture(scope="module")
def cli_run(cli, tmp_path_factory):
    """`railopt optimize` of the short study, budget 10, 2 workers: the reference sequence."""
    from conftest import short_study

    directory = tmp_path_factory.mktemp("cli")
    study = directory / "short.json"
    study.write_text(json.dumps(short_study()))
    out = directory / "evals.jsonl"
    done = run_cli(cli, "optimize", study, "--budget", str(BUDGET), "--workers", "2", "--out", out)
    assert done.returncode == 0, done.stderr
    return read_lines(out)


def test_a_ray_study_gives_the_evaluations_of_railopt_optimize(connected, study_file, tmp_path, cli_run):
    out = tmp_path / "ray.jsonl"
    run = rray.run_study(study_file, BUDGET, out=out)
    assert run.workers == 2 and run.finished and run.evaluated_here == BUDGET
    assert sequence(read_lines(out)) == sequence(cli_run) == sequence(run.evaluations)
    # the log lines are the CLI's, field for field (but the wall time of each run)
    strip = lambda line: {k: v for k, v in line.items() if k != "cost"}  # noqa: E731
    assert [strip(l) for l in run.evaluations] == [strip(l) for l in sorted(cli_run, key=lambda l: l["id"])]
    # the checkpoint holds the final state
    checkpoint = json.loads((tmp_path / "ray.jsonl.state.json").read_text())
    assert railopt.Glods.restore(checkpoint["state"]).fingerprint() == run.fingerprint


def test_one_task_in_flight_gives_the_same_evaluations(connected, study_file, cli_run):
    # 2 CPUs per task on the 2-CPU cluster: one evaluation at a time, the same sequence.
    run = rray.run_study(study_file, BUDGET, cpus_per_task=2)
    assert run.workers == 1
    assert sequence(run.evaluations) == sequence(cli_run)


def test_the_same_command_after_a_kill_9_of_the_driver_completes_the_run(ray_cluster, study_file, tmp_path, cli_run):
    out = tmp_path / "evals.jsonl"
    command = [sys.executable, "-m", "railopt.ray", str(study_file), "--budget", str(BUDGET),
               "--address", ray_cluster, "--out", str(out), "--no-progress", "--json"]
    driver = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and driver.poll() is None:
        if out.exists() and len(out.read_text().splitlines()) >= 3:
            break
        time.sleep(0.05)
    assert driver.poll() is None, "the driver ended before it could be killed: " + driver.stderr.read().decode()
    driver.send_signal(signal.SIGKILL)
    driver.wait()
    told_before = len(read_lines(out))
    assert 3 <= told_before < BUDGET

    resumed = subprocess.run(command, capture_output=True, text=True, timeout=300)
    assert resumed.returncode == 0, resumed.stderr
    outcome = json.loads(resumed.stdout)
    assert outcome["evaluations"] == BUDGET
    assert outcome["evaluated_here"] <= BUDGET - told_before  # nothing told is made again
    lines = read_lines(out)
    ids = [l["id"] for l in lines]
    assert len(ids) == len(set(ids)) == BUDGET
    assert sequence(lines) == sequence(cli_run)


def test_a_killed_worker_process_is_retried_without_losing_the_evaluation(ray_cluster, study_file, tmp_path, cli_run):
    marker = tmp_path / "killed"
    ray.init(address=ray_cluster, log_to_driver=False,
             runtime_env={"env_vars": {rray.KILL_ONCE_ENV: str(marker)}})
    try:
        run = rray.run_study(study_file, BUDGET, out=tmp_path / "evals.jsonl")
    finally:
        ray.shutdown()
    assert marker.exists(), "no worker was killed"
    assert not any("error" in line for line in run.evaluations)
    assert sequence(run.evaluations) == sequence(cli_run)


def test_a_checkpoint_of_another_study_is_refused(connected, study_file, tmp_path):
    out = tmp_path / "evals.jsonl"
    rray.run_study(study_file, 2, out=out)
    other = json.loads(study_file.read_text())
    other["run"]["nca"] = 0.25
    with pytest.raises(railopt.StudyError) as error:
        rray.run_study(other, 2, out=out)
    assert error.value.path.endswith("evals.jsonl.state.json")


def test_the_preliminary_studies_and_the_stability_sweep_as_task_batches(connected, study_file):
    plan = railopt.studies.sensitivity_plan(study_file, variables=[13], values=[0.4, 0.6])
    on_ray = rray.run_plan(plan)
    local = plan.run(workers=2)
    wall = lambda r: json.loads(json.dumps(r), object_hook=lambda d: {k: v for k, v in d.items() if k not in ("wall_time_s", "workers")})  # noqa: E731
    assert wall(on_ray) == wall(local)
    speeds = [5, 10, 15, 20, 25, 30]
    assert rray.stability_sweep(study_file, speeds)["critical_speed"] == railopt.stability(study_file, speeds=speeds)["critical_speed"]


def test_the_results_json_opens_in_the_page(connected, study_file, tmp_path):
    results = tmp_path / "results.json"
    run = rray.run_study(study_file, 4, out=tmp_path / "e.jsonl", results=results)
    record = json.loads(results.read_text())
    assert record["status"] == "finished" and len(record["evaluations"]) == 1 + 4
    reference = railopt.evaluate(study_file)  # the original design, as the page's reference run
    assert record["evaluations"][0]["role"] == "reference"
    assert record["evaluations"][0]["f"] == reference.f and run.original_design["f"] == reference.f
    assert record["glods_state"] == run.state
    vitest = REPO / "node_modules" / ".bin" / "vitest"
    if not vitest.exists():
        pytest.skip("node_modules missing: run npm ci to check the file against the page's reader")
    done = subprocess.run(
        [str(vitest), "run", "--config", "tests/interop/vitest.config.ts"],
        cwd=REPO, capture_output=True, text=True, env=dict(os.environ, RAILOPT_RESULTS_JSON=str(results), NO_COLOR="1"),
        timeout=300,
    )
    assert done.returncode == 0, done.stdout + done.stderr
    assert "1 passed" in done.stdout


def test_the_command_refuses_an_invalid_study_naming_the_field(tmp_path):
    study = json.loads(json.dumps(__import__("conftest").short_study()))
    study["design_variables"][0]["upper"] = -1.0
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(study))
    done = subprocess.run([sys.executable, "-m", "railopt.ray", str(path), "--budget", "4", "--no-progress"],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 2
    assert "design_variables[0]" in done.stderr
    bad_budget = subprocess.run([sys.executable, "-m", "railopt.ray", str(path), "--budget", "0"],
                                capture_output=True, text=True, timeout=120)
    assert bad_budget.returncode == 2 and "--budget" in bad_budget.stderr
