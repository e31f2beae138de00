"""Every script in examples/ runs (with a short duration) and writes its plot."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("matplotlib")

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
#: Arguments that keep each example short.
SHORT = {
    "custom_diagram.py": ["--duration", "2.0"],
    "compare_step_adjustment.py": ["--duration", "5.3"],  # just past the push at 4.85 s
}


def test_every_example_is_tested():
    assert {path.name for path in EXAMPLES.glob("*.py")} == {
        "plan_walk.py", "custom_diagram.py", "step_adjuster_alone.py", "compare_step_adjustment.py", "push_envelope_plot.py"}


@pytest.mark.parametrize("name", sorted(path.name for path in EXAMPLES.glob("*.py")))
def test_example_runs_and_writes_its_plot(tmp_path, name):
    out = tmp_path / f"{Path(name).stem}.png"
    env = dict(os.environ, OMP_NUM_THREADS="1")
    run = subprocess.run([sys.executable, str(EXAMPLES / name), *SHORT.get(name, []), "--out", str(out)],
                         capture_output=True, text=True, timeout=600, env=env)
    assert run.returncode == 0, run.stderr[-2000:]
    assert out.stat().st_size > 10_000 and "wrote" in run.stdout
