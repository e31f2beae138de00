"""Robustness margins on Dask: how far one factor (a model error, a noise, latency, friction) can
be pushed before a set of scenarios fails, by bisection.

A :class:`Factor` maps an amount ``a >= 0`` (0: the nominal robot) to scenario fields by dotted
path; a point survives when every scenario of the set survives with those fields. Each factor's
bisection requests its next point when the previous one's records arrive, on the same Dask
machinery as :mod:`dcm_drake.sweep` (one task per simulation, records kept in ``records.jsonl``,
so an interrupted run resumes), so a cluster works on all factors at once.

    factors = [Factor("mass_up", {"model_error.mass_scale": lambda a: 1.0 + a}, high=1.0)]
    margins = run_margins([load_scenario("walk_forward")], factors, workers=2)
"""

from __future__ import annotations

import dataclasses
import math
import sys
import time
from typing import Callable, Dict, List, Optional

from dcm_drake.fieldpath import with_fields
from dcm_drake.scenarios import Scenario
from dcm_drake.sweep import RecordStore, _Progress, _Runner, connect


@dataclasses.dataclass
class Factor:
    """One factor: ``fields[path](amount)`` is the value of each field at an amount ``a`` in
    ``[0, high]`` (0: nominal, assumed to survive). ``integer``: amounts are whole numbers (e.g.
    ticks of latency). ``iterations``: bisection steps (resolution ``high / 2^iterations``)."""

    name: str
    fields: Dict[str, Callable[[float], object]]
    high: float
    iterations: int = 5
    integer: bool = False

    def scenario(self, base: Scenario, amount: float) -> Scenario:
        return with_fields(base, self.values(amount))

    def values(self, amount: Optional[float]) -> dict:
        """The fields' values at ``amount`` (None: None)."""
        return {path: (None if amount is None else value_at(amount)) for path, value_at in self.fields.items()}


@dataclasses.dataclass
class Margin:
    """A factor's result: the largest amount every scenario survived (``survived``), the smallest
    one that failed (``failed``, None: ``high`` survived), and which scenarios failed there."""

    factor: str
    survived: float
    failed: Optional[float]
    failed_scenarios: List[str]
    error: Optional[str] = None


class _FactorBisection:
    def __init__(self, runner: _Runner, factor: Factor, scenarios: List[Scenario], rows: list):
        self.runner, self.factor, self.scenarios, self.rows = runner, factor, scenarios, rows
        self.lo, self.hi, self.step, self.error, self.failed_scenarios = 0.0, None, 0, None, []

    def _next_amount(self) -> Optional[float]:
        """The middle of the bracket (first: ``high`` itself), or None when done."""
        top = self.factor.high if self.hi is None else self.hi
        if self.step == 0:
            return top
        if self.step > self.factor.iterations:
            return None
        amount = 0.5 * (self.lo + top)
        if self.factor.integer:
            amount = float(math.floor(amount))
            if amount <= self.lo:
                return None
        return amount

    def start(self) -> None:
        amount = self._next_amount()
        if amount is None:
            return
        records = {}

        def arrived(name):
            def callback(record):
                records[name] = record
                self.rows.append({"factor": self.factor.name, "amount": amount, "scenario": name,
                                  **self.factor.values(amount), **record})
                if len(records) == len(self.scenarios):
                    self._decide(amount, records)
            return callback

        for scenario in self.scenarios:
            self.runner.request(self.factor.scenario(scenario, amount), None, arrived(scenario.name))

    def _decide(self, amount, records) -> None:
        errors = [r["error"] for r in records.values() if r["error"] is not None]
        if errors:
            self.error = errors[0]
            return
        failed = sorted(name for name, r in records.items() if not r["survived"])
        if failed:
            self.hi, self.failed_scenarios = amount, failed
        else:
            self.lo = amount
        self.step += 1
        if self.step == 1 and not failed:
            return  # the whole range survives
        self.start()

    def result(self) -> Margin:
        return Margin(self.factor.name, self.lo, self.hi, self.failed_scenarios, self.error)


def run_margins(scenarios: List[Scenario], factors: List[Factor], out_dir=None, client=None,
                scheduler: str | None = None, workers: int | None = None, progress: bool = True,
                retries: int = 2) -> tuple[List[Margin], List[dict], float]:
    """Bisects every factor against all ``scenarios`` at once. Returns the margins (in the order of
    ``factors``), one row per simulation (factor, amount, scenario, the fields, the record) and
    the wall time [s]."""
    names = [s.name for s in scenarios]
    if len(set(names)) != len(names):
        raise ValueError(f"scenario names must differ (they label the rows), got {names}")
    if not factors:
        raise ValueError("no factors to bisect")
    store, rows, start = RecordStore(out_dir), [], time.perf_counter()
    planned = sum(len(scenarios) * (f.iterations + 1) for f in factors)
    with connect(client, scheduler, workers, dashboard_address=None) as dask_client:
        bar = _Progress(planned, progress)
        runner = _Runner(dask_client, store, bar, retries)
        bisections = [_FactorBisection(runner, factor, scenarios, rows) for factor in factors]
        for bisection in bisections:
            bisection.start()
        try:
            runner.run()
        finally:
            bar.close()
    if progress:
        print(f"{runner.simulated} simulated, {runner.resumed} from earlier records", file=sys.stderr)
    return [b.result() for b in bisections], rows, time.perf_counter() - start


def standard_factors(iterations: int = 5) -> List[Factor]:
    """The factors of ``benchmarks/robustness.py``, each alone, with the range bisected:
    mass error both ways, torso CoM offset forward and back, each noise, latency, low friction."""
    def noise(field, high):  # named by the measured quantity: joint_position_noise, ...
        return Factor(field[: field.index("_noise") + 6], {f"sensing.{field}": lambda a: a}, high, iterations)

    return [
        Factor("mass_up", {"model_error.mass_scale": lambda a: 1.0 + a}, 1.0, iterations),
        Factor("mass_down", {"model_error.mass_scale": lambda a: 1.0 - a}, 0.8, iterations),
        Factor("torso_com_forward", {"model_error.torso_com_offset_m": lambda a: [a, 0.0, 0.0]}, 0.32, iterations),
        Factor("torso_com_back", {"model_error.torso_com_offset_m": lambda a: [-a, 0.0, 0.0]}, 0.32, iterations),
        noise("joint_position_noise_rad", 0.064),
        noise("joint_velocity_noise_rad_s", 3.2),
        noise("base_orientation_noise_rad", 0.064),
        noise("base_angular_velocity_noise_rad_s", 3.2),
        noise("base_position_noise_m", 0.032),
        noise("base_velocity_noise_m_s", 0.32),
        Factor("latency", {"sensing.latency_ticks": lambda a: int(a)}, 64, 6, integer=True),
        Factor("low_friction", {"friction": lambda a: round(1.0 - a, 6)}, 0.96, iterations),
    ]
