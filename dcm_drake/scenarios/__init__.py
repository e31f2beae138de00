"""Scenarios: what to simulate (walking plan, gains, duration, pushes), as YAML-loadable dataclasses.

Built-in scenarios are the YAML files beside this module (``stand.yaml``, ``stand_push.yaml``, ...);
copy one to make your own. Every field has a default, so a YAML file lists only what differs.
Loaded with Drake's typed loader, :func:`pydrake.common.yaml.yaml_load_typed`.
"""


import dataclasses
import math
from pathlib import Path
from typing import List

from pydrake.common.yaml import yaml_load_typed

from dcm_drake.method.step_adjustment import StepTiming
from dcm_drake.method.walking_plan import GRAVITY
from dcm_drake.systems.whole_body_controller import WholeBodyControllerParams

SCENARIO_DIR = Path(__file__).resolve().parent


@dataclasses.dataclass
class Push:
    """An external force on a body, applied at the body frame's origin.

    Args:
        body: name of the body pushed (e.g. ``pelvis``).
        start_s: when the push starts [s, simulation time].
        duration_s: how long it lasts, ramps included [s].
        force_N: the force at full strength, world frame [N].
        ramp_s: linear ramp up at the start and down at the end [s] (0: a step).
    """

    body: str = "pelvis"
    start_s: float = 1.0
    duration_s: float = 0.1
    force_N: List[float] = dataclasses.field(default_factory=lambda: [0.0, 0.0, 0.0])
    ramp_s: float = 0.0

    def validate(self) -> None:
        values = (self.start_s, self.duration_s, self.ramp_s, *self.force_N)
        if len(self.force_N) != 3 or not all(math.isfinite(v) for v in values):
            raise ValueError(f"push on {self.body!r}: force_N must be 3 finite numbers and times finite, got {self}")
        if self.duration_s <= 0.0 or self.ramp_s < 0.0 or 2.0 * self.ramp_s > self.duration_s:
            raise ValueError(
                f"push on {self.body!r}: need duration_s > 0 and 0 <= 2 ramp_s <= duration_s, "
                f"got duration_s={self.duration_s}, ramp_s={self.ramp_s}"
            )

    def scale(self, t: float) -> float:
        """The push's strength in [0, 1] at simulation time ``t`` (trapezoid with linear ramps)."""
        local = t - self.start_s
        if local < 0.0 or local > self.duration_s:
            return 0.0
        if self.ramp_s <= 0.0:
            return 1.0
        return min(1.0, local / self.ramp_s, (self.duration_s - local) / self.ramp_s)


@dataclasses.dataclass
class TerrainBox:
    """A fixed box in the world (a stair, a platform): ``center`` and ``size`` (x, y, z) [m]."""

    center: List[float] = dataclasses.field(default_factory=lambda: [0.0, 0.0, 0.0])
    size: List[float] = dataclasses.field(default_factory=lambda: [1.0, 1.0, 0.1])


@dataclasses.dataclass
class WalkingConfig:
    """The walking plan (see :func:`dcm_drake.plan_walk`); ``n_steps = 0`` stands still.

    Lengths in m, angles in rad, times in s. ``first_swing`` is 'left', 'right' or '' (automatic).
    ``swing_apex_m``, ``swing_lift_s`` and ``swing_land_s`` shape the swing foot (:class:`SwingParams`).
    ``start_s`` is the simulation time at which the plan starts.
    """

    n_steps: int = 0
    step_length: float = 0.2
    step_width: float = 0.2
    step_height: float = 0.0
    turn_per_step: float = 0.0
    lateral_step: float = 0.0
    first_swing: str = ""
    single_support_s: float = 0.8
    double_support_s: float = 0.2
    initial_transfer_s: float = 1.0
    final_transfer_s: float = 1.0
    order: int = 5
    ss_vrp_travel: float = 0.0
    swing_apex_m: float = 0.06
    swing_lift_s: float = 0.0
    swing_land_s: float = 0.0
    start_s: float = 0.5


@dataclasses.dataclass
class ControllerConfig:
    """Gains of the DCM controller and the whole-body QP.

    Args:
        k_xi: DCM error decay rate of the tracking law (24) [1/s], per axis (x, y, z).
        dz_vrp: VRP height above the soles [m] (our model's standing CoM height); b = sqrt(dz_vrp/g).
        whole_body: the QP's gains and weights (its ``b`` is overwritten to match ``dz_vrp``).
        observer_gain: the disturbance observer's rate ``k_F`` [1/s] (44): its estimate follows a
            constant force as ``1 - e^(-k_F t)``; higher reacts faster and passes more noise.
    """

    k_xi: List[float] = dataclasses.field(default_factory=lambda: [3.0, 3.0, 3.0])
    dz_vrp: float = 0.922
    whole_body: WholeBodyControllerParams = dataclasses.field(default_factory=WholeBodyControllerParams)
    observer_gain: float = 10.0

    @property
    def b(self) -> float:
        return math.sqrt(self.dz_vrp / GRAVITY)


@dataclasses.dataclass
class StepAdjusterConfig:
    """Options of step adjustment beyond the paper (used when ``Scenario.step_adjustment``).

    Args:
        shift_following: a moved footstep moves the later ones with it, so after a push the walk
            goes on along a shifted path instead of stepping back across the push (see
            :func:`~dcm_drake.method.step_adjustment.modifiable_footsteps`).
        timing: step-timing adaptation (:class:`StepTiming`): hurry the next steps when the next
            footstep could not catch what a clamped one leaves; ``enabled: false`` keeps the
            paper's fixed timing.
        blend_s: when the adapted references jump (at a new timing, and at the touchdown before a
            hurried footstep), the commanded VRP is kept where it was and brought to the new one's
            in this long [s]; 0: it jumps.
    """

    shift_following: bool = True
    blend_s: float = 0.05
    timing: StepTiming = dataclasses.field(default_factory=StepTiming)


@dataclasses.dataclass
class Scenario:
    """One simulation.

    Args:
        name: a label.
        duration_s: simulated time [s].
        walking: the walking plan (``n_steps = 0``: stand).
        controller: gains.
        pushes: external pushes (:class:`Push`).
        terrain: fixed boxes on the ground (:class:`TerrainBox`), e.g. a staircase.
        friction: ground friction coefficient (static = dynamic).
        step_adjustment: move footsteps to recover from pushes (paper III-A).
        step_adjuster: how step adjustment moves footsteps and timing (:class:`StepAdjusterConfig`).
        disturbance_observer: estimate and lean against sustained forces (paper III-C).
    """

    name: str = "stand"
    duration_s: float = 10.0
    walking: WalkingConfig = dataclasses.field(default_factory=WalkingConfig)
    controller: ControllerConfig = dataclasses.field(default_factory=ControllerConfig)
    pushes: List[Push] = dataclasses.field(default_factory=list)
    terrain: List[TerrainBox] = dataclasses.field(default_factory=list)
    friction: float = 1.0
    step_adjustment: bool = False
    step_adjuster: StepAdjusterConfig = dataclasses.field(default_factory=StepAdjusterConfig)
    disturbance_observer: bool = False

    def validate(self) -> None:
        if not (math.isfinite(self.duration_s) and self.duration_s > 0.0):
            raise ValueError(f"scenario {self.name!r}: duration_s must be positive, got {self.duration_s}")
        if not (math.isfinite(self.friction) and self.friction > 0.0):
            raise ValueError(f"scenario {self.name!r}: friction must be positive, got {self.friction}")
        for push in self.pushes:
            push.validate()


def builtin_scenarios() -> List[str]:
    """Names of the built-in scenarios."""
    return sorted(path.stem for path in SCENARIO_DIR.glob("*.yaml"))


def load_scenario(name_or_path) -> Scenario:
    """A built-in scenario by name (see :func:`builtin_scenarios`) or a YAML file by path."""
    path = Path(name_or_path)
    if not path.suffix:
        path = SCENARIO_DIR / f"{name_or_path}.yaml"
        if not path.is_file():
            raise ValueError(f"unknown scenario {name_or_path!r}; built-in: {', '.join(builtin_scenarios())}")
    elif not path.is_file():
        raise FileNotFoundError(f"scenario file not found: {path}")
    scenario = yaml_load_typed(schema=Scenario, filename=str(path))
    scenario.validate()
    return scenario
