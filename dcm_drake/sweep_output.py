"""What a sweep writes: tidy CSV tables, plots, a printed summary (see :mod:`dcm_drake.sweep`).

``runs.csv``: one row per simulation, every swept field a column (lists as JSON), then the push
columns and the record. ``envelope.csv`` (bisections): one row per (setting, direction, phase).
``envelope.png``: a polar plot of the largest survived impulse per setting; ``sweep.png``: the
record against the swept field when one field is swept.
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

from dcm_drake.sweep import METRICS, PUSH_COLUMNS, SweepResult

ENVELOPE_COLUMNS = ("max_survived_N_s", "resolution_N_s", "smaller_fell_N_s", "error")
#: The records plotted against a single swept field: (column, label, scale).
LINE_PLOTS = (
    ("survived", "survived", 1.0),
    ("dcm_rms_m", "DCM RMS [cm]", 100.0),
    ("landing_error_max_m", "largest landing error [cm]", 100.0),
    ("max_slip_m", "largest slip [mm]", 1000.0),
)


def _cell(value) -> str:
    if value is None:
        return ""
    if isinstance(value, (list, tuple)):
        return json.dumps(value)
    return str(value)


def run_columns(result: SweepResult) -> list:
    axes = result.spec.push
    return [*result.spec.grid, *_push_columns(result), *(["role"] if axes and axes.bisect else []), *METRICS]


def _push_columns(result: SweepResult) -> list:
    axes = result.spec.push
    if axes is None:
        return []
    return [c for c in PUSH_COLUMNS if c != "phase" or axes.phases is not None]


def envelope_columns(result: SweepResult) -> list:
    return [*result.spec.grid, *_push_columns(result)[:-1], *ENVELOPE_COLUMNS]


def write_csv(path, columns, rows) -> None:
    with open(path, "w", newline="") as stream:
        writer = csv.writer(stream)
        writer.writerow(columns)
        writer.writerows([_cell(row.get(column)) for column in columns] for row in rows)


def setting_label(result: SweepResult, row: dict) -> str:
    return ", ".join(f"{path}={_cell(row[path])}" for path in result.spec.grid) or "base scenario"


def plot_envelope(result: SweepResult, path) -> None:
    """One polar axes per setting: the largest survived impulse by direction, a line per phase."""
    plt = _pyplot()
    labels = list(dict.fromkeys(setting_label(result, row) for row in result.envelope))
    top = max([row["max_survived_N_s"] or 0.0 for row in result.envelope] + [1.0])  # one scale for all settings
    fig = plt.figure(figsize=(5.5 * len(labels), 5.8))
    for k, label in enumerate(labels):
        ax = fig.add_subplot(1, len(labels), k + 1, projection="polar")
        rows = [row for row in result.envelope if setting_label(result, row) == label]
        for phase in dict.fromkeys(row.get("phase") for row in rows):
            line = [row for row in rows if row.get("phase") == phase]
            angles = [math.radians(row["direction_deg"]) for row in line]
            values = [math.nan if row["max_survived_N_s"] is None else row["max_survived_N_s"] for row in line]
            ax.plot(angles + angles[:1], values + values[:1], "-o", ms=3, label="push" if phase is None else f"phase {phase:g}")
        ax.set_rlim(0.0, 1.05 * top)
        ax.set_title(label, fontsize=9)
        ax.legend(fontsize=7, loc="lower left")
    fig.suptitle("largest survived impulse [N s] by push direction (0 deg: forward, 90 deg: left)")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def plot_line(result: SweepResult, path) -> None:
    """The records against the one swept field (a line per push direction, phase and impulse)."""
    plt = _pyplot()
    (field,) = result.spec.grid
    values = result.spec.grid[field]
    numeric = all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values)
    x_of = {_cell(v): (v if numeric else k) for k, v in enumerate(values)}
    fig, axes = plt.subplots(len(LINE_PLOTS), 1, figsize=(7, 2.2 * len(LINE_PLOTS)), sharex=True)
    groups = {}
    for row in result.runs:
        groups.setdefault(tuple(row.get(c) for c in PUSH_COLUMNS), []).append(row)
    for (direction, phase, impulse), rows in groups.items():
        label = "" if direction is None else f"{direction:g} deg" + (f", phase {phase:g}" if phase is not None else "") + f", {impulse:g} N s"
        x = [x_of[_cell(row[field])] for row in rows]
        for ax, (column, ylabel, scale) in zip(axes, LINE_PLOTS):
            y = [math.nan if row[column] is None else float(row[column]) * scale for row in rows]
            ax.plot(x, y, "-o", ms=3, label=label or None)
            ax.set_ylabel(ylabel, fontsize=8)
    if not numeric:
        axes[-1].set_xticks(range(len(values)), [_cell(v) for v in values], fontsize=7)
    axes[-1].set_xlabel(field)
    if any(label is not None for label in groups):
        axes[0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def write_outputs(result: SweepResult, out_dir) -> list:
    """Writes the tables and (with matplotlib) the plots into ``out_dir``; returns the paths."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written = [out / "runs.csv"]
    write_csv(written[0], run_columns(result), result.runs)
    if result.envelope:
        written.append(out / "envelope.csv")
        write_csv(written[-1], envelope_columns(result), result.envelope)
    plots = []
    if result.envelope:
        plots.append((plot_envelope, out / "envelope.png"))
    if len(result.spec.grid) == 1 and (result.spec.push is None or result.spec.push.bisect is None):
        plots.append((plot_line, out / "sweep.png"))
    try:
        _pyplot()
    except ImportError:
        return written
    for plot, path in plots:
        plot(result, path)
        written.append(path)
    return written


def _format(value, scale=1.0, digits=2) -> str:
    if value is None:
        return "-"
    if isinstance(value, bool):
        return "yes" if value else "NO"
    return f"{float(value) * scale:.{digits}f}"


def summary(result: SweepResult, max_rows: int = 60) -> str:
    """Counts, then the envelope table (bisections) or one line per run."""
    lines = [
        f"{len(result.runs)} runs: {result.simulated} simulated, {result.resumed} from earlier records, "
        f"{result.failed} failed; {sum(bool(r['survived']) for r in result.runs)} survived; {result.wall_time_s:.0f} s wall",
    ]
    if result.envelope:
        resolution = result.envelope[0]["resolution_N_s"]
        lines.append(f"largest survived impulse [N s] (resolution {resolution:.2f}); 'smaller fell': the smallest checked fraction that fell")
        for row in result.envelope[:max_rows]:
            phase = "-" if row.get("phase") is None else f"{row['phase']:g}"
            lines.append(
                f"  {setting_label(result, row)}  dir {row['direction_deg']:5.1f}  phase {phase:>4}  "
                f"{_format(row['max_survived_N_s'], digits=1):>6}  smaller fell {_format(row['smaller_fell_N_s'], digits=1):>5}"
                + (f"  ERROR {row['error']}" if row["error"] else "")
            )
    else:
        lines.append("  survived  fall [s]  DCM RMS [cm]  landing max [cm]  slip [mm]  QP fail  | point")
        for row in result.runs[:max_rows]:
            where = ", ".join(f"{c}={_cell(row[c])}" for c in run_columns(result) if c not in METRICS)
            lines.append(
                f"  {_format(row['survived']):>8}  {_format(row['fall_time_s']):>8}  {_format(row['dcm_rms_m'], 100):>12}  "
                f"{_format(row['landing_error_max_m'], 100):>16}  {_format(row['max_slip_m'], 1000):>9}  "
                f"{_format(row['qp_failures'], digits=0):>7}  | {where}" + (f"  ERROR {row['error']}" if row["error"] else "")
            )
    shown = len(result.envelope or result.runs)
    if shown > max_rows:
        lines.append(f"  ... {shown - max_rows} more rows in the CSV")
    return "\n".join(lines)
