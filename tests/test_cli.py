"""The command line: outputs of a short run, and every bad input as a one-line message with exit
status 2 and no traceback (``--debug`` shows it)."""

import subprocess
import sys

import numpy as np
import pytest

from dcm_drake import cli
from dcm_drake.cli import main
from dcm_drake.robots import builtin_robots
from dcm_drake.scenarios import builtin_scenarios

FALLING = "name: shoved\nduration_s: 3.0\npushes:\n  - {body: pelvis, start_s: 0.2, duration_s: 0.1, force_N: [0.0, 1500.0, 0.0]}\n"


def test_run_writes_log_plot_and_recording(tmp_path, capsys):
    log, plot, record = tmp_path / "run.npz", tmp_path / "run.png", tmp_path / "run.html"
    status = main(["run", "stand_push", "--duration", "1.5", "--log", str(log), "--plot", str(plot), "--record", str(record)])
    out = capsys.readouterr().out
    assert status == 0
    assert "did not fall" in out and "DCM tracking error" in out and "real-time factor" in out
    data = np.load(log)
    assert data["times"][-1] >= 1.49 and data["dcm"].shape == (data["times"].size, 3)
    assert plot.stat().st_size > 10_000
    html = record.read_text()
    assert html.startswith("<!DOCTYPE html>") or "<html" in html[:200]
    assert len(html) > 1_000_000  # scene, viewer and the animation, self-contained
    assert 'id="dcm-drake-legend"' in html and "DCM, measured" in html


def test_list_prints_each_scenario_with_its_description(capsys):
    assert main(["list"]) == 0
    out = capsys.readouterr().out.splitlines()
    robots_at = next(i for i, line in enumerate(out) if line.startswith("robots"))
    lines = {line.split()[0]: line.split(None, 1)[1] for line in out[1:robots_at]}
    assert set(lines) == set(builtin_scenarios())
    assert "pushed sideways" in lines["walk_push_lateral"]
    # ... and the robots, each with its model file
    robots = {line.split()[0]: line for line in out[robots_at + 1:]}
    assert set(robots) == set(builtin_robots())
    assert "talos_reduced.urdf" in robots["talos"] and "humanoid.urdf" in robots["humanoid"]


def test_help_is_plain_text(capsys):
    for argv in (["--help"], ["run", "--help"]):
        with pytest.raises(SystemExit) as exit_:
            main(argv)
        assert exit_.value.code == 0
        text = capsys.readouterr().out
        assert "``" not in text and ":func:" not in text and ":class:" not in text
        assert "usage:" in text


def _yaml(tmp_path, text, name="bad.yaml"):
    path = tmp_path / name
    path.write_text(text)
    return str(path)


BAD_FILES = {  # YAML -> what the message must name
    "typo": ("name: x\nduraton_s: 3\n", ["bad.yaml", "duraton_s", "duration_s"]),
    "nested typo": ("walking:\n  n_stepz: 3\n", ["bad.yaml", "'walking'", "n_stepz", "n_steps"]),
    "non-numeric": ("walking:\n  step_length: long\n", ["bad.yaml", "walking.step_length", "a number", "long"]),
    "negative": ("walking:\n  single_support_s: -0.8\n", ["bad.yaml", "walking.single_support_s", "positive", "-0.8"]),
    "negative duration": ("duration_s: -2\n", ["bad.yaml", "duration_s", "positive"]),
    "NaN force": ("pushes:\n  - {force_N: [.nan, 0.0, 0.0]}\n", ["bad.yaml", "pushes[0].force_N", "finite", "nan"]),
    "misspelt body": ("pushes:\n  - {body: pelvs, force_N: [10.0, 0.0, 0.0]}\n", ["bad.yaml", "pushes[0].body", "pelvs", "pelvis"]),
    "indentation": ("walking:\n n_steps: 3\n  step_length: 0.2\n", ["bad.yaml", "not valid YAML", "line 3"]),
    "wrong section type": ("walking: 3\n", ["bad.yaml", "walking", "mapping"]),
    "timing": ("step_adjuster:\n  timing:\n    reach_margin: 2.0\n", ["bad.yaml", "step_adjuster.timing.reach_margin", "(0, 1]"]),
}


def _bad_input(capsys, argv):
    """Runs ``argv``; returns stderr after checking exit status 2, one or two lines, no traceback."""
    status = main(argv)
    captured = capsys.readouterr()
    assert status == 2, captured
    assert "Traceback" not in captured.err + captured.out
    assert "running" not in captured.out  # nothing was simulated
    lines = captured.err.strip().splitlines()
    assert 1 <= len(lines) <= 2, captured.err
    return captured.err


@pytest.mark.parametrize("case", sorted(BAD_FILES))
def test_bad_scenario_file_is_one_line_naming_file_and_field(tmp_path, capsys, case):
    text, named = BAD_FILES[case]
    err = _bad_input(capsys, ["run", _yaml(tmp_path, text), "--duration", "0.1"])
    for word in named:
        assert word in err, (case, err)


def test_unknown_name_lists_the_builtins(capsys):
    err = _bad_input(capsys, ["run", "stand_pussh"])
    assert "unknown scenario 'stand_pussh'" in err and "stand_push" in err


def test_missing_file_is_a_file_error_never_the_builtin(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert "scenario file not found: ./stand" in _bad_input(capsys, ["run", "./stand"])
    assert "scenario file not found: nothing.yaml" in _bad_input(capsys, ["run", "nothing.yaml"])


@pytest.mark.parametrize("value", ["-1", "0", "nan", "inf", "soon"])
def test_duration_must_be_positive_and_finite(capsys, value):
    with pytest.raises(SystemExit) as exit_:
        main(["run", "stand", "--duration", value])
    err = capsys.readouterr().err
    assert exit_.value.code == 2 and "--duration" in err and value in err and len(err.strip().splitlines()) == 1


@pytest.mark.parametrize("option, name, expected", [
    ("--record", "missing_dir/run.html", "does not exist"),
    ("--log", "missing_dir/run.npz", "does not exist"),
    ("--plot", "missing_dir/run.png", "does not exist"),
    ("--log", "run.txt", "must end in .npz"),
    ("--record", ".", "must end in .html"),
])
def test_output_paths_are_checked_before_simulating(tmp_path, capsys, option, name, expected):
    err = _bad_input(capsys, ["run", "stand", option, str(tmp_path / name)])
    assert option in err and expected in err


def test_one_failing_output_does_not_lose_the_others(tmp_path, capsys, monkeypatch):
    def broken_plot(result, path):
        raise RuntimeError("disk full")

    monkeypatch.setattr(cli, "plot_result", broken_plot)
    log, record = tmp_path / "run.npz", tmp_path / "run.html"
    status = main(["run", "stand", "--duration", "0.2", "--plot", str(tmp_path / "p.png"), "--log", str(log), "--record", str(record)])
    captured = capsys.readouterr()
    assert status == 2 and "could not write the plot" in captured.err and "disk full" in captured.err
    assert log.stat().st_size > 0 and record.stat().st_size > 1_000_000


def test_debug_shows_the_traceback(tmp_path, capsys):
    assert main(["run", _yaml(tmp_path, "duraton_s: 3\n"), "--debug"]) == 2
    err = capsys.readouterr().err
    assert "Traceback" in err and "duraton_s" in err.strip().splitlines()[-1]


def test_usage_errors_are_one_line(capsys):
    for argv in (["walk"], ["run"]):  # argparse's own errors
        with pytest.raises(SystemExit) as exit_:
            main(argv)
        assert exit_.value.code == 2
        err = capsys.readouterr().err
        assert len(err.strip().splitlines()) == 1 and "error" in err
    for argv in (["run", "stand", "--no-wait"], ["run", "stand", "--meshcat", "--log", "x.npz"]):
        _bad_input(capsys, argv)


def test_fall_is_reported_on_its_own_line_with_status_1(tmp_path):
    """As a user sees it: progress (stderr) and summary (stdout) in one terminal."""
    run = subprocess.run([sys.executable, "-m", "dcm_drake", "run", _yaml(tmp_path, FALLING, "shoved.yaml")],
                         stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=300)
    assert run.returncode == 1, run.stdout
    lines = run.stdout.replace("\r", "\n").splitlines()
    fell = [line for line in lines if "FELL" in line]
    assert fell and fell[0].startswith("scenario shoved on humanoid: FELL at t = "), run.stdout
    assert "Traceback" not in run.stdout


def test_a_bad_input_in_a_real_process_has_no_traceback(tmp_path):
    run = subprocess.run([sys.executable, "-m", "dcm_drake", "run", _yaml(tmp_path, "walking:\n  n_stepz: 3\n")],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 2 and "Traceback" not in run.stderr
    assert run.stderr.strip().splitlines()[-1].startswith("error: ") and "n_stepz" in run.stderr


def test_unknown_robot_is_one_line_naming_the_built_in_ones(capsys):
    assert main(["run", "stand", "--robot", "robby", "--duration", "0.1"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "unknown robot 'robby'" in err[0] and "humanoid" in err[0], err
    assert main(["run", "stand", "--robot", "./no/such/robot.yaml", "--duration", "0.1"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "robot description file not found" in err[0], err
