"""A push-envelope plot from the benchmark's results (benchmarks/results/push_envelope_2026-12-13.txt): the
largest survived impulse per push direction, with and without step adjustment, one polar panel per
step phase.

    python examples/push_envelope_plot.py [--results benchmarks/results/push_envelope_2026-12-13.txt] [--out push_envelope_plot.png]
"""

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

RESULTS = Path(__file__).resolve().parent.parent / "benchmarks" / "results" / "push_envelope_2026-12-13.txt"


def read_envelope(path) -> list[dict]:
    """The table's rows: direction [deg], phase, adjust (bool), impulse [N s], LIP bound [N s]."""
    rows = []
    for line in Path(path).read_text().splitlines():
        fields = line.split()
        if len(fields) >= 7 and fields[2] in ("True", "False"):
            rows.append({"direction": float(fields[0]), "phase": float(fields[1]), "adjust": fields[2] == "True",
                         "impulse": float(fields[3]), "lip_bound": float(fields[5])})
    if not rows:
        raise ValueError(f"{path}: no envelope rows (expected the table of benchmarks/push_envelope.py)")
    return rows


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--results", default=str(RESULTS))
    parser.add_argument("--out", default="push_envelope_plot.png")
    args = parser.parse_args()

    rows = read_envelope(args.results)
    phases = sorted({row["phase"] for row in rows})
    fig, axes = plt.subplots(1, len(phases), figsize=(4 * len(phases), 4.2), subplot_kw={"projection": "polar"})
    for ax, phase in zip(np.atleast_1d(axes), phases):
        for adjust, colour in ((True, "tab:blue"), (False, "tab:red")):
            picked = sorted((r for r in rows if r["phase"] == phase and r["adjust"] == adjust), key=lambda r: r["direction"])
            angles = np.radians([r["direction"] for r in picked] + [picked[0]["direction"]])
            ax.plot(angles, [r["impulse"] for r in picked] + [picked[0]["impulse"]], "o-", color=colour,
                    label="step adjustment" if adjust else "without")
        ax.set_title(f"{phase:.0%} into the swing")
    np.atleast_1d(axes)[0].legend(loc="lower left", fontsize=8, bbox_to_anchor=(-0.2, -0.15))
    fig.suptitle("largest survived impulse [N s], 0.1 s push at the pelvis (0 deg = forward, 90 = left)")
    fig.tight_layout()
    fig.savefig(args.out, dpi=100)
    print(f"wrote {args.out}: {len(rows)} rows")


if __name__ == "__main__":
    main()
