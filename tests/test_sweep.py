"""dcm_drake.sweep on Dask: same table whatever the workers, external scheduler, a killed worker,
bad specs rejected before running, a raising point recorded, resume. Short scenarios (1.5 s)."""

import csv
import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

pytest.importorskip("distributed")

from distributed import Client, LocalCluster  # noqa: E402

from dcm_drake.scenarios import load_scenario  # noqa: E402
from dcm_drake.sweep import RECORDS_FILE, THREAD_ENV, Bisection, PushAxes, load_spec, make_spec, run_sweep  # noqa: E402
from dcm_drake.sweep_output import write_outputs  # noqa: E402

#: 2 values of k_xi x 2 push directions, standing, pushed 15 N s at 1.0 s, 1.5 s simulated.
SPEC = """\
scenario: stand_push
duration_s: 1.5
grid:
  controller.k_xi: [[2.0, 2.0, 2.0], [3.0, 3.0, 3.0]]
push:
  directions_deg: [0, 90]
  impulses_N_s: [15.0]
"""
pytestmark = pytest.mark.timeout(300)


def table(result):
    """The runs without their wall times (which differ from run to run)."""
    return [{k: v for k, v in row.items() if k != "wall_time_s"} for row in result.runs]


def csv_table(path):
    with open(path) as stream:
        return [{k: v for k, v in row.items() if k != "wall_time_s"} for row in csv.DictReader(stream)]


@pytest.fixture(scope="module")
def spec_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("spec") / "sweep.yaml"
    path.write_text(SPEC)
    return path


@pytest.fixture(scope="module")
def one_worker(spec_file, tmp_path_factory):
    """The reference: the sweep on a LocalCluster of 1 worker, and its CSV."""
    out = tmp_path_factory.mktemp("one_worker")
    result = run_sweep(load_spec(spec_file), out_dir=out, workers=1, progress=False, dashboard_address=None)
    write_outputs(result, out)
    return result, out / "runs.csv"


def test_one_worker_table(one_worker):
    result, _ = one_worker
    rows = table(result)
    assert [(r["controller.k_xi"][0], r["direction_deg"]) for r in rows] == [(2.0, 0.0), (2.0, 90.0), (3.0, 0.0), (3.0, 90.0)]
    assert all(r["error"] is None and r["survived"] and r["simulated_s"] == pytest.approx(1.5) for r in rows)
    # a stiffer DCM law tracks closer: the sweep sees the field it sets
    assert rows[2]["dcm_rms_m"] < rows[0]["dcm_rms_m"] and rows[3]["dcm_rms_m"] < rows[1]["dcm_rms_m"]
    assert all(r["wall_time_s"] > 0 for r in result.runs)


def test_two_workers_same_table_as_one(spec_file, one_worker):
    result = run_sweep(load_spec(spec_file), workers=2, progress=False, dashboard_address=None)
    assert result.simulated == 4
    assert table(result) == table(one_worker[0])


def _start(command, **kwargs):
    env = {**os.environ, **THREAD_ENV}
    return subprocess.Popen(command, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, **kwargs)


def _stop(process):
    process.terminate()
    try:
        process.wait(timeout=20)
    except subprocess.TimeoutExpired:
        process.kill()
        process.wait(timeout=20)


def test_cli_through_external_scheduler(spec_file, one_worker, tmp_path):
    dask = str(Path(sys.executable).parent / "dask")
    address_file = tmp_path / "scheduler.json"
    scheduler = _start([dask, "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                        "--scheduler-file", str(address_file)])
    worker = None
    try:
        deadline = time.monotonic() + 60
        while not address_file.is_file() and time.monotonic() < deadline:
            time.sleep(0.2)
        address = json.loads(address_file.read_text())["address"]
        worker = _start([dask, "worker", address, "--nworkers", "1", "--nthreads", "1", "--no-dashboard",
                         "--death-timeout", "60"])
        out = tmp_path / "out"
        run = subprocess.run(
            [sys.executable, "-m", "dcm_drake", "sweep", str(spec_file), "--out", str(out), "--scheduler", address, "--quiet"],
            env={**os.environ, **THREAD_ENV}, capture_output=True, text=True, timeout=240,
        )
        assert run.returncode == 0, run.stderr
        assert "4 runs: 4 simulated" in run.stdout
        assert csv_table(out / "runs.csv") == csv_table(one_worker[1])
        assert (out / "sweep.png").is_file()
    finally:
        for process in (worker, scheduler):
            if process is not None:
                _stop(process)


def test_killed_worker_is_retried(spec_file, one_worker):
    killed = threading.Event()
    with LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=None, env=THREAD_ENV) as cluster, Client(cluster) as client:

        def kill_a_busy_worker():
            deadline = time.monotonic() + 60
            while time.monotonic() < deadline:
                busy = [address for address, keys in client.processing().items() if keys]
                if busy:
                    time.sleep(1.0)  # mid-simulation
                    pid = client.run(os.getpid, workers=busy[:1])[busy[0]]
                    os.kill(pid, signal.SIGKILL)
                    killed.set()
                    return
                time.sleep(0.1)

        killer = threading.Thread(target=kill_a_busy_worker, daemon=True)
        killer.start()
        result = run_sweep(load_spec(spec_file), client=client, progress=False)
        killer.join(timeout=60)
    assert killed.is_set()
    assert table(result) == table(one_worker[0])


@pytest.mark.parametrize(
    "grid, message",
    [
        ({"controller.k_zz": [1.0]}, "controller has no field 'k_zz'"),
        ({"frictoin": [1.0]}, "Scenario has no field 'frictoin'"),
        ({"friction": ["high"]}, "field 'friction': expected float"),
        ({"step_adjustment": [1]}, "field 'step_adjustment': expected bool"),
        ({"controller.k_xi": [[3.0, "x", 3.0]]}, "field 'controller.k_xi.1': expected float"),
        ({"friction.value": [1.0]}, "friction is a float"),
        ({"pushes.5.body": ["pelvis"]}, "index 5 out of range"),
        ({"friction": []}, "grid field 'friction': needs a non-empty list"),
        ({}, "empty grid"),
        ({"friction": [-1.0]}, "friction must be positive"),
    ],
)
def test_bad_spec_rejected(grid, message):
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(".", r"\.").replace("[", r"\[")):
        make_spec(load_scenario("stand_push"), grid)


def test_bad_push_axes_rejected():
    base = load_scenario("walk_push_lateral")
    with pytest.raises(ValueError, match="exactly one of impulses_N_s"):
        make_spec(base, {}, PushAxes(directions_deg=[0.0]))
    with pytest.raises(ValueError, match="push.phases"):
        make_spec(base, {}, PushAxes(phases=[1.5], bisect=Bisection()))
    with pytest.raises(ValueError, match="push.single_support: 8 is not a single support"):
        make_spec(base, {}, PushAxes(phases=[0.5], single_support=8, bisect=Bisection()))


def test_cli_rejects_bad_spec_before_running(tmp_path):
    spec = tmp_path / "bad.yaml"
    spec.write_text("scenario: stand_push\ngrid:\n  controller.kxi: [3.0]\n")
    run = subprocess.run([sys.executable, "-m", "dcm_drake", "sweep", str(spec), "--out", str(tmp_path / "out")],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 2
    assert "controller has no field 'kxi'" in run.stderr
    assert not (tmp_path / "out").exists()  # nothing ran
    run = subprocess.run([sys.executable, "-m", "dcm_drake", "envelope", "--directions", "0", "--out", str(tmp_path / "out")],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 2 and "push.directions_deg: empty" in run.stderr
    assert not (tmp_path / "out").exists()


@pytest.fixture(scope="module")
def threads_client():
    """One in-process worker thread: fast to start, for tests that need no separate processes."""
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None) as cluster, Client(cluster) as client:
        yield client


def test_raising_point_is_a_failed_record(threads_client):
    spec = make_spec(load_scenario("stand_push"), {"pushes.0.body": ["no_such_body", "pelvis"]}, duration_s=1.1)
    result = run_sweep(spec, client=threads_client, progress=False)
    bad, good = result.runs
    assert result.failed == 1
    assert "no_such_body" in bad["error"] and bad["survived"] is None
    assert good["error"] is None and good["survived"]


def test_resume_skips_finished_points(threads_client, tmp_path):
    """A small bisection, interrupted after 2 records (simulated by cutting records.jsonl): the
    rerun simulates only the rest and ends with the same tables."""
    axes = PushAxes(directions_deg=[90.0], bisect=Bisection(max_N_s=60.0, iterations=3, check=[0.5]))
    spec = make_spec(load_scenario("stand_push"), {"step_adjustment": [False]}, axes, duration_s=1.5)
    first = run_sweep(spec, out_dir=tmp_path, client=threads_client, progress=False)
    assert (first.simulated, first.resumed, len(first.runs), first.failed) == (4, 0, 4, 0)
    (envelope,) = first.envelope
    survived = [r["impulse_N_s"] for r in first.runs if r["role"] == "bisect" and r["survived"]]
    assert envelope["max_survived_N_s"] == max(survived, default=0.0)
    assert envelope["resolution_N_s"] == 7.5
    records = tmp_path / RECORDS_FILE
    records.write_text("".join(records.read_text().splitlines(keepends=True)[:2]) + '{"key": "cut of')
    second = run_sweep(spec, out_dir=tmp_path, client=threads_client, progress=False)
    assert (second.simulated, second.resumed) == (2, 2)
    assert table(second) == table(first) and second.envelope == first.envelope
    third = run_sweep(spec, out_dir=tmp_path, client=threads_client, progress=False)
    assert (third.simulated, third.resumed) == (0, 4)
