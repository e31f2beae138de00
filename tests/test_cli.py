"""The command line on a short scenario: summary, recording, log and plot files."""

import numpy as np

from dcm_drake.cli import main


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


def test_list_names_the_builtin_scenarios(capsys):
    assert main(["list"]) == 0
    assert "stand_one_leg" in capsys.readouterr().out.split()
