"""Sweeps on Dask: one simulation per point of a grid of scenario fields and push axes.

A sweep is a base :class:`~dcm_drake.scenarios.Scenario`, a grid of scenario fields by dotted path
(``controller.k_xi``, ``step_adjuster.timing.enabled``, ``friction``, ...; see
:mod:`dcm_drake.fieldpath`) and optional push-envelope axes (:class:`PushAxes`: push direction,
phase of a single support, and fixed impulses or a bisection for the largest survived one). Each
point is one Dask task (:func:`run_point`) that returns a small record (:data:`METRICS`), never the
logs. A bisection per (setting, direction, phase) submits its next step when the previous one
returns, so a cluster works on all bisections at once.

By default the work runs on a ``LocalCluster`` with one single-threaded worker process per core;
pass ``scheduler=ADDRESS`` or a ``dask.distributed.Client`` to use an existing cluster. With an
output directory, every finished record is appended to ``records.jsonl`` keyed by a hash of its
scenario, and a restarted sweep skips those points. Records depend only on the scenarios
(simulations are deterministic), so tables are identical whatever the number of workers.

    spec = make_spec(load_scenario("walk_push_lateral"), {"controller.k_xi": [[2, 2, 2], [3, 3, 3]]},
                     push=PushAxes(directions_deg=[0, 90], phases=[0.5], impulses_N_s=[20.0]))
    result = run_sweep(spec, out_dir="out", workers=2)
"""

from __future__ import annotations

import collections
import contextlib
import copy
import dataclasses
import hashlib
import itertools
import json
import math
import os
import sys
import time
from pathlib import Path
from typing import Dict, List, Optional

from dcm_drake.fieldpath import coerce, field_type, set_path
from dcm_drake.scenarios import Push, Scenario, load_scenario, resolve_for_robot

#: Thread counts for the workers' numerical libraries: one simulation per single-threaded process.
THREAD_ENV = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
RECORDS_FILE = "records.jsonl"
#: How long a sweep sent to a scheduler waits for its first worker [s].
WAIT_FOR_WORKERS_S = 120.0
#: The record of one simulation. ``dcm_rms_m`` is against the reference the controller tracks
#: (adapted to the step adjustments when it adjusts); ``landing_error_max_m`` is None without a
#: touchdown; ``error`` is the exception's text when the point raised (then the others are None).
METRICS = (
    "survived",
    "fall_time_s",
    "distance_m",
    "dcm_rms_m",
    "landing_error_max_m",
    "max_slip_m",
    "qp_failures",
    "simulated_s",
    "wall_time_s",
    "error",
)
PUSH_COLUMNS = ("direction_deg", "phase", "impulse_N_s")


@dataclasses.dataclass
class Bisection:
    """Bisection for the largest survived impulse in [0, ``max_N_s``] (``max_N_s`` assumed fatal).

    Args:
        max_N_s: upper end [N s].
        iterations: steps; the resolution is ``max_N_s / 2**iterations``.
        check: after the bisection, also try these fractions of its result (survival need not be
            monotonic in the impulse); the smallest that fell is reported.
    """

    max_N_s: float = 60.0
    iterations: int = 5
    check: List[float] = dataclasses.field(default_factory=lambda: [0.5, 0.75, 0.9])

    @property
    def resolution_N_s(self) -> float:
        return self.max_N_s / 2**self.iterations


@dataclasses.dataclass
class PushAxes:
    """The push-envelope axes; they set the base scenario's first push (a 0.1 s pelvis push if it
    has none): its horizontal direction, its start, its impulse (force x duration).

    Args:
        directions_deg: push directions [deg] (0: +x, forward; 90: +y, left).
        phases: start the push at these fractions of the ``single_support``-th (0-based) single
            support of the walk, and simulate ``after_s`` past it; None: keep the push's start and
            the sweep's duration.
        impulses_N_s: fixed impulses [N s] to run (a grid axis), or
        bisect: find the largest survived impulse instead (:class:`Bisection`).
    """

    directions_deg: List[float] = dataclasses.field(default_factory=lambda: [0.0])
    phases: Optional[List[float]] = None
    impulses_N_s: Optional[List[float]] = None
    bisect: Optional[Bisection] = None
    single_support: int = 3
    after_s: float = 3.0

    def validate(self, scenario: Scenario) -> None:
        if not self.directions_deg:
            raise ValueError("push.directions_deg: empty")
        if (self.impulses_N_s is None) == (self.bisect is None):
            raise ValueError("push: give exactly one of impulses_N_s (fixed impulses) and bisect")
        if self.impulses_N_s is not None and not (self.impulses_N_s and all(0 <= j < math.inf for j in self.impulses_N_s)):
            raise ValueError(f"push.impulses_N_s: need finite impulses >= 0, got {self.impulses_N_s}")
        if self.bisect is not None:
            b = self.bisect
            if not (b.iterations >= 1 and 0 < b.max_N_s < math.inf and all(0 < f < 1 for f in b.check)):
                raise ValueError(f"push.bisect: need iterations >= 1, 0 < max_N_s < inf, check fractions in (0, 1), got {b}")
        if self.phases is not None:
            if not self.phases or not all(0 <= p <= 1 for p in self.phases):
                raise ValueError(f"push.phases: need fractions in [0, 1], got {self.phases}")
            if not 0 <= self.single_support < scenario.walking.n_steps:
                raise ValueError(
                    f"push.single_support: {self.single_support} is not a single support of the walk "
                    f"({scenario.walking.n_steps} steps)"
                )
            if not self.after_s > 0:
                raise ValueError(f"push.after_s: must be positive, got {self.after_s}")


@dataclasses.dataclass
class SweepSpec:
    """A validated sweep: base scenario, grid (field path -> coerced values), push axes, duration."""

    scenario: Scenario
    grid: Dict[str, list]
    push: Optional[PushAxes] = None
    duration_s: Optional[float] = None

    def settings(self) -> List[dict]:
        """Every combination of the grid's values (the first field varies slowest)."""
        return [dict(zip(self.grid, values)) for values in itertools.product(*self.grid.values())]


def make_spec(scenario: Scenario, grid: dict, push: PushAxes | None = None, duration_s: float | None = None) -> SweepSpec:
    """Checks and converts a sweep before anything runs: every path names a scenario field, every
    value has its type, no axis is empty, and every setting gives a valid scenario. ValueError
    naming the problem otherwise."""
    if not grid and push is None:
        raise ValueError("empty grid: give at least one field to sweep (or push axes)")
    checked = {}
    for path, values in grid.items():
        tp = field_type(Scenario, path)
        if not isinstance(values, (list, tuple)) or not values:
            raise ValueError(f"grid field {path!r}: needs a non-empty list of values, got {values!r}")
        checked[path] = [coerce(tp, v, path) for v in values]
    if duration_s is not None and not (0 < duration_s < math.inf):
        raise ValueError(f"duration_s: must be positive, got {duration_s}")
    spec = SweepSpec(scenario, checked, push, duration_s)
    for setting in spec.settings():
        configured = setting_scenario(spec, setting)
        if push is not None:
            push.validate(configured)
    return spec


def setting_scenario(spec: SweepSpec, setting: dict) -> Scenario:
    """The base scenario with one grid setting applied (and validated)."""
    scenario = copy.deepcopy(spec.scenario)
    if "robot" in setting:  # not a plain field: the scenario is resolved for that robot (sizes, gains)
        scenario = resolve_for_robot(scenario, setting["robot"])
    for path, value in setting.items():
        if path != "robot":
            set_path(scenario, path, copy.deepcopy(value))
    try:
        scenario.validate()
    except ValueError as error:
        raise ValueError(f"setting {setting}: {error}") from None
    return scenario


def pushed(scenario: Scenario, axes: PushAxes, direction_deg: float, phase: float | None, impulse: float, duration_s):
    """(scenario, duration) with its first push set to ``impulse`` along ``direction_deg`` at
    ``phase`` of the chosen single support (see :class:`PushAxes`)."""
    scenario = copy.deepcopy(scenario)
    if not scenario.pushes:
        scenario.pushes.append(Push())
    push, walking = scenario.pushes[0], scenario.walking
    if phase is not None:
        swing_start = walking.start_s + walking.initial_transfer_s + axes.single_support * (
            walking.single_support_s + walking.double_support_s
        )
        push.start_s = swing_start + phase * walking.single_support_s
        duration_s = push.start_s + axes.after_s
    angle = math.radians(direction_deg)
    push.force_N = [impulse / push.duration_s * math.cos(angle), impulse / push.duration_s * math.sin(angle), 0.0]
    return scenario, duration_s


def load_spec(path) -> SweepSpec:
    """A sweep spec from YAML::

        scenario: walk_push_lateral        # built-in name, or a YAML file (relative to this one)
        duration_s: 6.0                    # optional; default the scenario's
        grid:                              # field path: values
          controller.k_xi: [[2.0, 2.0, 2.0], [3.0, 3.0, 3.0]]
        push:                              # optional (PushAxes)
          directions: 8                    # or directions_deg: [0, 90]
          phases: [0.5]
          bisect: {iterations: 5}          # or impulses_N_s: [20.0]
    """
    from pydrake.common.yaml import yaml_load

    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"sweep spec not found: {path}")
    data = yaml_load(filename=str(path))
    if not isinstance(data, dict):
        raise ValueError(f"{path}: a sweep spec is a mapping (scenario, grid, push, duration_s)")
    unknown = set(data) - {"scenario", "grid", "push", "duration_s"}
    if unknown:
        raise ValueError(f"{path}: unknown key(s) {sorted(unknown)} (known: scenario, grid, push, duration_s)")
    if "scenario" not in data:
        raise ValueError(f"{path}: no 'scenario' (a built-in name or a scenario YAML file)")
    name = str(data["scenario"])
    scenario = load_scenario(path.parent / name if Path(name).suffix else name)
    grid = data.get("grid") or {}
    if not isinstance(grid, dict):
        raise ValueError(f"{path}: 'grid' is a mapping of field paths to lists of values")
    push = None
    if data.get("push") is not None:
        axes = dict(data["push"])
        if "directions" in axes:
            n = axes.pop("directions")
            if isinstance(n, bool) or not isinstance(n, int) or n < 1:
                raise ValueError(f"push.directions: a positive number of evenly spaced directions, got {n!r}")
            axes["directions_deg"] = evenly_spaced(n)
        push = coerce(PushAxes, axes, "push")
    duration = data.get("duration_s")
    return make_spec(scenario, grid, push, None if duration is None else coerce(float, duration, "duration_s"))


def evenly_spaced(n: int) -> List[float]:
    return [360.0 * k / n for k in range(n)]


def envelope_spec(
    robot: str | None = None,
    directions: int = 8,
    phases=(0.2, 0.5, 0.8),
    step_adjustment: str = "both",
    bisect: Bisection | None = None,
    angles_deg=None,
) -> SweepSpec:
    """The push-recovery envelope of ``walk_push_lateral``: the largest survived 0.1 s pelvis push
    per direction and phase of its 4th single support (a left swing), with step adjustment
    ``on``, ``off`` or ``both``; ``robot``: resolved for that robot (``resolve_for_robot``)."""
    choices = {"both": [True, False], "on": [True], "off": [False]}
    if step_adjustment not in choices:
        raise ValueError(f"step_adjustment: one of {', '.join(choices)}, got {step_adjustment!r}")
    grid = {} if robot is None else {"robot": [robot]}
    grid["step_adjustment"] = choices[step_adjustment]
    axes = PushAxes(
        directions_deg=list(angles_deg) if angles_deg else evenly_spaced(directions),
        phases=list(phases),
        bisect=bisect or Bisection(),
    )
    return make_spec(load_scenario("walk_push_lateral"), grid, axes)


def scenario_key(scenario: Scenario, duration_s: float | None) -> str:
    """A hash of everything a simulation depends on: the scenario's fields and the duration."""
    text = json.dumps([dataclasses.asdict(scenario), duration_s], sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:20]


def run_point(scenario: Scenario, duration_s: float | None) -> dict:
    """One simulation (a Dask task): its record (:data:`METRICS`); an exception becomes ``error``."""
    from dcm_drake.simulation import simulate

    start = time.perf_counter()
    try:
        record = _metrics(simulate(scenario, duration_s=duration_s))
    except Exception as error:  # noqa: BLE001 - a failed point is a result of the sweep
        record = failed_record(f"{type(error).__name__}: {error}")
    record["wall_time_s"] = time.perf_counter() - start
    return record


def failed_record(error: str) -> dict:
    record = dict.fromkeys(METRICS)
    record["error"] = error
    return record


def _metrics(result) -> dict:
    com = result.true_centroidal[0]
    landing = result.landing_errors()
    reference = "dcm_adj" if "dcm_adj" in result.logs else "dcm_ref"
    return {
        "survived": not result.fell,
        "fall_time_s": result.fall_time_s,
        "distance_m": float(math.hypot(*(com[-1, :2] - com[0, :2]))),
        "dcm_rms_m": result.dcm_error(reference)[0],
        "landing_error_max_m": float(landing.max()) if landing.size else None,
        "max_slip_m": result.stance_slip(),
        "qp_failures": int(result.logs["qp_failures"][-1, 0]),
        "simulated_s": result.simulated_s,
        "wall_time_s": None,
        "error": None,
    }


class RecordStore:
    """Finished records by scenario key, appended to ``DIR/records.jsonl`` (None: in memory)."""

    def __init__(self, out_dir=None):
        self.records = {}
        self.path = None if out_dir is None else Path(out_dir) / RECORDS_FILE
        if self.path is not None:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            if self.path.is_file():
                text = self.path.read_text()
                if text and not text.endswith("\n"):  # cut off mid-line: the next record starts a new one
                    with self.path.open("a") as stream:
                        stream.write("\n")
                for line in text.splitlines():
                    try:
                        entry = json.loads(line)
                    except json.JSONDecodeError:  # a line cut off by an interruption
                        continue
                    self.records[entry.pop("key")] = entry

    def add(self, key: str, record: dict) -> None:
        self.records[key] = record
        if self.path is not None:
            with self.path.open("a") as stream:
                stream.write(json.dumps({"key": key, **record}) + "\n")


class _Progress:
    """A tqdm bar: done / left / failed (quiet when disabled)."""

    def __init__(self, total: int, enabled: bool):
        from tqdm import tqdm

        self.failed = 0
        self.bar = tqdm(total=total, unit="sim", file=sys.stderr, disable=not enabled, dynamic_ncols=True)

    def done(self, record: dict) -> None:
        self.failed += record["error"] is not None
        self.bar.set_postfix_str(f"left {self.bar.total - self.bar.n - 1}, failed {self.failed}", refresh=False)
        self.bar.update(1)

    def drop(self, n: int) -> None:
        """``n`` planned simulations will not be needed."""
        self.bar.total -= n
        self.bar.refresh()

    def close(self) -> None:
        self.bar.close()


class _Runner:
    """Submits each scenario at most once and hands its record to every callback waiting for it;
    records already in the store are handed over without running."""

    def __init__(self, client, store: RecordStore, progress: _Progress, retries: int):
        from distributed import as_completed

        self.client, self.store, self.progress, self.retries = client, store, progress, retries
        self.futures = as_completed()
        self.waiting = {}  # scenario key -> callbacks
        self.ready = collections.deque()  # (record, callback) to call
        self.simulated = self.resumed = 0
        self.finished_before = set(store.records)  # records of an earlier, interrupted run

    def request(self, scenario: Scenario, duration_s, callback) -> None:
        key = scenario_key(scenario, duration_s)
        if key in self.store.records:
            self.resumed += key in self.finished_before
            self.ready.append((self.store.records[key], callback))
        elif key in self.waiting:
            self.waiting[key].append(callback)
        else:
            self.waiting[key] = [callback]
            self.futures.add(
                self.client.submit(run_point, scenario, duration_s, key=f"simulate-{key}", retries=self.retries)
            )

    def run(self) -> None:
        """Until nothing is waiting: callbacks may request more (a bisection's next step)."""
        while True:
            while self.ready:
                record, callback = self.ready.popleft()
                self.progress.done(record)
                callback(record)
            if not self.waiting:
                return
            future = next(self.futures)
            key = str(future.key).removeprefix("simulate-")
            try:
                record = future.result()
                self.store.add(key, record)  # simulation errors too: rerunning would raise again
            except Exception as error:  # noqa: BLE001 - e.g. KilledWorker after the retries: not stored, a resume retries it
                record = failed_record(f"{type(error).__name__}: {error}")
            future.release()
            self.simulated += 1
            self.ready.extend((record, callback) for callback in self.waiting.pop(key))


class _BisectionRun:
    """The largest survived impulse of one (setting, direction, phase): each step is requested when
    the previous one's record arrives; then the checks at fractions of the result."""

    def __init__(self, runner: _Runner, bisect: Bisection, point, row):
        self.runner, self.bisect, self.point, self.row = runner, bisect, point, row  # point(impulse) -> (scenario, duration)
        self.lo, self.hi, self.step = 0.0, bisect.max_N_s, 0
        self.fell_at, self.error, self.broken = [], None, False  # broken: a bisection step raised

    def start(self) -> None:
        """Requests the next step: the middle of the bracket."""
        self._request(0.5 * (self.lo + self.hi), "bisect", self._bisected)

    def _request(self, impulse, role, then) -> None:
        def callback(record):
            self.row(impulse, role, record)
            then(impulse, record)

        self.runner.request(*self.point(impulse), callback)

    def _bisected(self, impulse, record) -> None:
        self.step += 1
        if record["error"] is not None:
            self.error, self.broken = record["error"], True
            self.runner.progress.drop(self.bisect.iterations - self.step + len(self.bisect.check))
            return
        if record["survived"]:
            self.lo = impulse
        else:
            self.hi = impulse
        if self.step < self.bisect.iterations:
            self.start()
            return
        checks = [f * self.lo for f in self.bisect.check] if self.lo > 0 else []
        self.runner.progress.drop(len(self.bisect.check) - len(checks))
        for impulse in checks:
            self._request(impulse, "check", self._checked)

    def _checked(self, impulse, record) -> None:
        if record["error"] is not None:
            self.error = self.error or record["error"]
        elif not record["survived"]:
            self.fell_at.append(impulse)

    def result(self) -> dict:
        return {
            "max_survived_N_s": None if self.broken else self.lo,
            "resolution_N_s": self.bisect.resolution_N_s,
            "smaller_fell_N_s": min(self.fell_at) if self.fell_at else None,
            "error": self.error,
        }


@dataclasses.dataclass
class SweepResult:
    """Rows of a finished sweep, in a fixed order (grid order, then direction, phase, impulse).

    ``runs``: one dict per simulation (swept fields, push columns, ``role`` for bisections, then
    :data:`METRICS`); ``envelope``: one dict per (setting, direction, phase) of a bisection.
    """

    spec: SweepSpec
    runs: List[dict]
    envelope: List[dict]
    simulated: int
    resumed: int
    wall_time_s: float
    dashboard: Optional[str] = None

    @property
    def failed(self) -> int:
        return sum(row["error"] is not None for row in self.runs)


@contextlib.contextmanager
def connect(client=None, scheduler: str | None = None, workers: int | None = None, dashboard_address=":0"):
    """A Dask client: ``client`` as given, one connected to ``scheduler``, or a new LocalCluster of
    ``workers`` (default: one per core) single-threaded processes, closed on exit."""
    from distributed import Client, LocalCluster

    if client is not None:
        yield client
    elif scheduler is not None:
        with Client(scheduler, timeout="30s") as connected:
            try:  # a scheduler without workers would leave the sweep waiting for ever
                connected.wait_for_workers(1, timeout=WAIT_FOR_WORKERS_S)
            except TimeoutError:
                raise TimeoutError(f"scheduler {scheduler}: no worker joined within {WAIT_FOR_WORKERS_S:g} s") from None
            yield connected
    else:
        n = (os.cpu_count() or 1) if workers is None else workers
        if n < 1:
            raise ValueError(f"workers: need at least 1, got {n}")
        with LocalCluster(
            n_workers=n, threads_per_worker=1, processes=True, dashboard_address=dashboard_address, env=THREAD_ENV
        ) as cluster, Client(cluster) as local:
            yield local


def dashboard_link(client) -> str | None:
    try:
        return client.dashboard_link if client.scheduler_info().get("services", {}).get("dashboard") else None
    except Exception:  # noqa: BLE001 - no dashboard is no error
        return None


def run_sweep(
    spec: SweepSpec,
    out_dir=None,
    client=None,
    scheduler: str | None = None,
    workers: int | None = None,
    progress: bool = True,
    retries: int = 2,
    dashboard_address=":0",
) -> SweepResult:
    """Runs every point of ``spec`` (skipping those already in ``out_dir``'s records) on Dask.

    ``retries``: how often a task whose worker died is resubmitted before it counts as failed.
    Writes nothing but the records; see :func:`dcm_drake.sweep_output.write_outputs` for tables.
    """
    store = RecordStore(out_dir)
    settings = spec.settings()
    axes = spec.push
    runs, bisections = [], []
    start = time.perf_counter()
    with connect(client, scheduler, workers, dashboard_address) as dask_client:
        own_cluster_without_dashboard = client is None and scheduler is None and dashboard_address is None
        link = None if own_cluster_without_dashboard else dashboard_link(dask_client)
        if progress:
            print(f"Dask dashboard: {link or 'none'}", file=sys.stderr)
        bar = _Progress(_planned(spec, len(settings)), progress)
        runner = _Runner(dask_client, store, bar, retries)
        for s, setting in enumerate(settings):
            scenario = setting_scenario(spec, setting)
            if axes is None:
                runner.request(scenario, spec.duration_s, _collect(runs, (s,), setting))
                continue
            for (d, direction), (p, phase) in itertools.product(enumerate(axes.directions_deg), enumerate(axes.phases or [None])):
                where = {**setting, "direction_deg": direction, **({} if phase is None else {"phase": phase})}

                def point(impulse, scenario=scenario, direction=direction, phase=phase):
                    return pushed(scenario, axes, direction, phase, impulse, spec.duration_s)

                if axes.bisect is None:
                    for impulse in axes.impulses_N_s:
                        runner.request(*point(impulse), _collect(runs, (s, d, p, impulse), {**where, "impulse_N_s": impulse}))
                    continue

                def row(impulse, role, record, where=where, order=(s, d, p)):
                    runs.append(((*order, impulse, role != "bisect"), {**where, "impulse_N_s": impulse, "role": role, **record}))

                bisection = _BisectionRun(runner, axes.bisect, point, row)
                bisections.append((where, bisection))
                bisection.start()
        try:
            runner.run()
        finally:
            bar.close()
    runs = _deduplicated(sorted(runs, key=lambda entry: entry[0]))
    envelope = [{**where, **bisection.result()} for where, bisection in bisections]
    return SweepResult(spec, runs, envelope, runner.simulated, runner.resumed, time.perf_counter() - start, link)


def _planned(spec: SweepSpec, n_settings: int) -> int:
    """How many simulations the sweep will need at most (bisections may stop early)."""
    axes = spec.push
    if axes is None:
        return n_settings
    per_case = len(axes.impulses_N_s) if axes.bisect is None else axes.bisect.iterations + len(axes.bisect.check)
    return n_settings * len(axes.directions_deg) * len(axes.phases or [None]) * per_case


def _collect(runs: list, order: tuple, where: dict):
    return lambda record: runs.append((order, {**where, **record}))


def _deduplicated(entries) -> List[dict]:
    """The rows, without repeats of the same run (a bisection's check may land on an impulse one
    of its steps ran: the step's row is kept)."""
    rows, seen = [], set()
    for order, row in entries:
        if order[:4] not in seen:
            seen.add(order[:4])
            rows.append(row)
    return rows
