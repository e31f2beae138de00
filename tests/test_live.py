"""The live Meshcat session's controls, clicked as a browser would (Drake's Meshcat takes an
injected websocket message), and the live command line staying up after the scenario."""

import io
import signal
import time
import urllib.request

import numpy as np
import pytest

msgpack = pytest.importorskip("msgpack")

from pydrake.geometry import Meshcat  # noqa: E402

from conftest import cli_process  # noqa: E402

from dcm_drake import live  # noqa: E402
from dcm_drake.scenarios import load_scenario  # noqa: E402


@pytest.fixture(scope="module")
def meshcat():
    return Meshcat()


def click(meshcat, name):
    meshcat._InjectWebsocketMessage(msgpack.packb({"type": "button", "name": name}))


def slide(meshcat, name, value):
    meshcat._InjectWebsocketMessage(msgpack.packb({"type": "slider", "name": name, "value": float(value)}))


def session(meshcat, name="stand", duration_s=1.0, **changes):
    scenario = load_scenario(name)
    for field, value in changes.items():
        setattr(scenario, field, value)
    return live.LiveSession(scenario, meshcat, duration_s=duration_s, realtime_rate=0.0, out=io.StringIO())


def run_to(s, t):
    while s.time < t - 1e-9 and not s.ended:
        s.step()


def pelvis_velocity(s):
    plant = s.setup.plant
    context = plant.GetMyContextFromRoot(s.setup.simulator.get_context())
    return plant.GetBodyByName("pelvis").EvalSpatialVelocityInWorld(context).translational()


def test_push_button_pushes_the_plant(meshcat):
    velocities, impulses = [], []
    for clicked in (False, True):
        s = session(meshcat)
        slide(meshcat, live.PUSH_IMPULSE, 20.0)
        slide(meshcat, live.PUSH_DIRECTION, 90.0)  # towards +y
        run_to(s, 0.5)
        if clicked:
            click(meshcat, live.PUSH)
        run_to(s, 0.7)
        velocities.append(pelvis_velocity(s))
        log = s.setup.loggers["push_force"].FindLog(s.setup.simulator.get_context())
        impulses.append(log.data().sum(axis=1) * 1e-3)  # the force the plant got, integrated [N s]
        s.close()
    np.testing.assert_allclose(impulses[0], 0.0)
    np.testing.assert_allclose(impulses[1], [0.0, 20.0, 0.0], atol=0.25)  # 0.1 s of 200 N (one tick's slack)
    change = velocities[1] - velocities[0]
    assert change[1] > 0.05 and abs(change[0]) < 0.2 * change[1]  # pushed to the left, still moving


def test_sustained_force_slider_and_the_observers_estimate(meshcat):
    s = session(meshcat, disturbance_observer=True, duration_s=1.2)
    slide(meshcat, live.SUSTAINED_DIRECTION, 180.0)  # backwards
    slide(meshcat, live.SUSTAINED_FORCE, 60.0)
    run_to(s, 1.2)
    context = s.setup.simulator.get_context()
    applied = s.setup.loggers["push_force"].FindLog(context).data()[:, -1]
    estimate = s.setup.loggers["perturbation_force"].FindLog(context).data()[:, -1]
    np.testing.assert_allclose(applied, [-60.0, 0.0, 0.0], atol=1e-9)
    np.testing.assert_allclose(estimate[:2], [-60.0, 0.0], atol=6.0)  # k_F = 10 1/s: settled after 1 s
    slide(meshcat, live.SUSTAINED_FORCE, 0.0)
    s.close()


def test_pause_resume_and_restart(meshcat):
    s = session(meshcat)
    run_to(s, 0.3)
    click(meshcat, live.PAUSE)
    for _ in range(3):
        s.step()
    assert s.paused and s.time == pytest.approx(0.3)
    click(meshcat, live.PAUSE)
    s.step()
    assert not s.paused and s.time == pytest.approx(0.35)
    initial = s.setup.diagram.CreateDefaultContext()
    click(meshcat, live.RESTART)
    s.poll()
    assert s.time == 0.0 and not s.ended
    plant = s.setup.plant
    np.testing.assert_array_equal(
        plant.GetPositions(plant.GetMyContextFromRoot(s.setup.simulator.get_context())),
        plant.GetPositions(plant.GetMyContextFromRoot(initial)),
    )
    s.close()


def test_step_adjustment_toggle_takes_effect_at_restart(meshcat):
    s = session(meshcat, "walk_push_lateral", step_adjustment=False)
    assert not s.setup.walking.HasSubsystemNamed("step_adjuster")
    slide(meshcat, live.STEP_ADJUSTMENT, 1.0)
    s.step()
    assert not s.setup.walking.HasSubsystemNamed("step_adjuster")  # not before the restart
    click(meshcat, live.RESTART)
    s.step()
    assert s.setup.walking.HasSubsystemNamed("step_adjuster") and s.time == pytest.approx(0.05)
    slide(meshcat, live.STEP_ADJUSTMENT, 0.0)
    s.close()


def test_session_ends_without_wait_and_reports_the_end(meshcat):
    out = io.StringIO()
    s = live.LiveSession(load_scenario("stand"), meshcat, duration_s=0.2, realtime_rate=0.0, out=out)
    assert s.run(wait=False) is False
    assert s.ended and s.time == pytest.approx(0.2) and "ended at t = 0.20 s" in out.getvalue()
    s.close()


def _live_process(*extra):
    return cli_process("run", "stand", "--meshcat", "--duration", "0.3", *extra)


def _read_until(process, text, timeout_s=120):
    lines, deadline = [], time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        line = process.stdout.readline()
        if not line:
            break
        lines.append(line)
        if text in line:
            return lines
    raise AssertionError(f"no {text!r} in: {''.join(lines)}")


def test_live_command_keeps_serving_after_the_end_until_ctrl_c():
    with _live_process() as process:
        lines = _read_until(process, "until Ctrl-C")
        url = next(line.split(" at ")[-1].strip() for line in lines if line.startswith("live session"))
        time.sleep(1.0)
        assert process.poll() is None  # still up after the scenario's end
        with urllib.request.urlopen(url, timeout=10) as page:
            assert page.status == 200 and b"meshcat" in page.read().lower()
        process.send_signal(signal.SIGINT)
        assert process.wait(timeout=30) == 0


def test_live_command_no_wait_exits_at_the_end():
    with _live_process("--no-wait") as process:
        output, _ = process.communicate(timeout=180)
        assert process.returncode == 0, output
        assert "http://" in output and "ended at t = 0.30 s" in output and "Traceback" not in output
