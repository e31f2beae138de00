"""Scenarios: what to simulate (walking plan, gains, duration, pushes), as YAML-loadable dataclasses.

Built-in scenarios are the YAML files beside this module (``stand.yaml``, ``stand_push.yaml``, ...);
copy one to make your own. Every field has a default, so a YAML file lists only what differs.
Loaded with Drake's typed loader, :func:`pydrake.common.yaml.yaml_load_typed`.
"""


import dataclasses
import difflib
import math
import typing
from pathlib import Path
from typing import Dict, List, Optional

import yaml
from pydrake.common.yaml import yaml_load_typed

from dcm_drake.method.sensing import Sensing
from dcm_drake.method.step_adjustment import StepTiming
from dcm_drake.method.walking_plan import GRAVITY
from dcm_drake.robots import ModelError
from dcm_drake.systems.whole_body_controller import WholeBodyControllerParams

SCENARIO_DIR = Path(__file__).resolve().parent


class ScenarioError(ValueError):
    """A scenario that cannot be loaded or run: the message names the file, the field and what is
    allowed (the command line prints it as it is, without a traceback)."""


@dataclasses.dataclass
class Push:
    """An external force on a body, applied at the body frame's origin.

    Args:
        body: name of the body pushed ('': the robot's floating base, e.g. the pelvis).
        start_s: when the push starts [s, simulation time].
        duration_s: how long it lasts, ramps included [s].
        force_N: the force at full strength, world frame [N].
        ramp_s: linear ramp up at the start and down at the end [s] (0: a step).
        force_per_kg: instead of ``force_N``: the force per kg of the robot's mass [N/kg]
            (``force_N`` is then set from it when the scenario is resolved for a robot).
    """

    body: str = ""
    start_s: float = 1.0
    duration_s: float = 0.1
    force_N: List[float] = dataclasses.field(default_factory=lambda: [0.0, 0.0, 0.0])
    ramp_s: float = 0.0
    force_per_kg: List[float] = dataclasses.field(default_factory=list)

    def validate(self, path: str = "push") -> None:
        """Raises :class:`ScenarioError` naming ``path.field`` for a bad field."""
        _check_fields(self, path)
        if 2.0 * self.ramp_s > self.duration_s:
            raise ScenarioError(
                f"{path} on {self.body!r}: need 2 ramp_s <= duration_s, "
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
    ``start_s`` is the simulation time at which the plan starts. ``step_length``, ``step_width``
    and ``swing_apex_m`` left unset (null) are the robot's (its description's nominal gait; the
    step width is the standing pose's unless the description sets one).
    """

    n_steps: int = 0
    step_length: Optional[float] = None
    step_width: Optional[float] = None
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
    swing_apex_m: Optional[float] = None
    swing_lift_s: float = 0.0
    swing_land_s: float = 0.0
    start_s: float = 0.5


@dataclasses.dataclass
class ControllerConfig:
    """Gains of the DCM controller and the whole-body QP.

    Args:
        k_xi: DCM error decay rate of the tracking law (24) [1/s], per axis (x, y, z).
        dz_vrp: VRP height above the soles [m]; b = sqrt(dz_vrp/g). Unset (null): the robot's
            standing CoM height, computed from its standing pose.
        whole_body: the QP's gains and weights (its ``b`` is overwritten to match ``dz_vrp``).
        observer_gain: the disturbance observer's rate ``k_F`` [1/s] (44): its estimate follows a
            constant force as ``1 - e^(-k_F t)``; higher reacts faster and passes more noise.
        observer_vertical_gain: the observer's rate for the vertical axis [1/s]; it runs even
            without ``disturbance_observer`` (which adds the horizontal axes at ``observer_gain``
            and the lean against them): a mass the model lacks is a constant vertical force the
            contact forces then carry (without it, 10 % more mass sinks the CoM ~10 cm and the
            knees give way). 0: no vertical estimate.
        observer_vertical_shift: let the estimate's vertical part shift the references too, as
            (47)-(49) do in 3D. Off by default: a vertical estimate (a mass the model lacks, a
            carried load) would move the CoM height by ``b^2 F_z / m`` (9 cm for a tenth of the
            weight, stretching the knees); the contact forces compensate it in every axis anyway.
    """

    k_xi: List[float] = dataclasses.field(default_factory=lambda: [3.0, 3.0, 3.0])
    dz_vrp: Optional[float] = None
    whole_body: WholeBodyControllerParams = dataclasses.field(default_factory=WholeBodyControllerParams)
    observer_gain: float = 10.0
    observer_vertical_gain: float = 10.0
    observer_vertical_shift: bool = False

    def observer_gains(self, horizontal: bool) -> List[float]:
        """The observer's rate per axis (x, y, z) [1/s]; x and y 0 unless ``horizontal``."""
        rate = self.observer_gain if horizontal else 0.0
        return [rate, rate, self.observer_vertical_gain]

    @property
    def b(self) -> float:
        """sqrt(dz_vrp / g) [s] (resolve the scenario for its robot first if dz_vrp is unset)."""
        if self.dz_vrp is None:
            raise ValueError("controller.dz_vrp is unset: resolve the scenario for its robot (resolve_for_robot)")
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
        robot: the robot: a built-in name (``dcm_drake.robots.builtin_robots()``) or a path to a
            robot description YAML. Lengths and forces the scenario sets are for this robot.
        description: one line saying what it shows (``python -m dcm_drake list`` prints it).
        duration_s: simulated time [s].
        walking: the walking plan (``n_steps = 0``: stand).
        controller: gains.
        pushes: external pushes (:class:`Push`).
        terrain: fixed boxes on the ground (:class:`TerrainBox`), e.g. a staircase.
        friction: ground friction coefficient (static = dynamic).
        step_adjustment: move footsteps to recover from pushes (paper III-A).
        step_adjuster: how step adjustment moves footsteps and timing (:class:`StepAdjusterConfig`).
        disturbance_observer: estimate and lean against sustained forces (paper III-C).
        model_error: how the simulated robot differs from the model the controller uses
            (:class:`~dcm_drake.robots.ModelError`; default: not at all).
        sensing: what the controller measures instead of the true state: noise and latency
            (:class:`~dcm_drake.method.sensing.Sensing`; default: the true state).
    """

    name: str = "stand"
    robot: str = "humanoid"
    description: str = ""
    duration_s: float = 10.0
    walking: WalkingConfig = dataclasses.field(default_factory=WalkingConfig)
    controller: ControllerConfig = dataclasses.field(default_factory=ControllerConfig)
    pushes: List[Push] = dataclasses.field(default_factory=list)
    terrain: List[TerrainBox] = dataclasses.field(default_factory=list)
    friction: float = 1.0
    step_adjustment: bool = False
    step_adjuster: StepAdjusterConfig = dataclasses.field(default_factory=StepAdjusterConfig)
    disturbance_observer: bool = False
    model_error: ModelError = dataclasses.field(default_factory=ModelError)
    sensing: Sensing = dataclasses.field(default_factory=Sensing)

    def validate(self) -> None:
        """Raises :class:`ScenarioError` naming the first bad field (``walking.single_support_s``,
        ``pushes[1].force_N``, ...) and what it may be."""
        _check_fields(self, "")
        for i, push in enumerate(self.pushes):
            push.validate(f"pushes[{i}]")
        # The nested configs check themselves (the typed loader sets fields without __post_init__).
        for where, check in (("controller.whole_body.", self.controller.whole_body.validate),
                             ("step_adjuster.timing.", lambda: dataclasses.replace(self.step_adjuster.timing)),
                             ("sensing.", self.sensing.validate), ("", self.model_error.validate)):
            try:
                check()
            except ValueError as error:
                raise ScenarioError(str(error).replace("WholeBodyControllerParams.", where)
                                    .replace("StepTiming.", where).replace("Sensing.", where)) from None


def _positive(value) -> bool:
    return value > 0.0


def _nonnegative(value) -> bool:
    return value >= 0.0


#: Per dataclass, the fields with a range, (test, what is allowed). Every number must be finite.
_FIELD_RULES = {
    Scenario: {"duration_s": (_positive, "positive"), "friction": (_positive, "positive")},
    Push: {
        "duration_s": (_positive, "positive"),
        "ramp_s": (_nonnegative, ">= 0"),
        "force_N": (lambda v: len(v) == 3, "3 numbers [x, y, z]"),
        "force_per_kg": (lambda v: len(v) in (0, 3), "3 numbers [x, y, z] (N/kg) or empty"),
    },
    TerrainBox: {
        "center": (lambda v: len(v) == 3, "3 numbers [x, y, z]"),
        "size": (lambda v: len(v) == 3 and min(v) > 0.0, "3 positive numbers [x, y, z]"),
    },
    WalkingConfig: {
        "n_steps": (_nonnegative, ">= 0"),
        "step_width": (_positive, "positive"),
        **{name: (_positive, "positive") for name in
           ("single_support_s", "double_support_s", "initial_transfer_s", "final_transfer_s")},
        **{name: (_nonnegative, ">= 0") for name in
           ("swing_apex_m", "swing_lift_s", "swing_land_s", "start_s", "ss_vrp_travel")},
        "first_swing": (lambda v: v in ("", "left", "right"), "'left', 'right' or '' (automatic)"),
        "order": (lambda v: v in (0, 1, 3, 5), "0, 1, 3 or 5"),
    },
    ControllerConfig: {
        "k_xi": (lambda v: len(v) == 3 and min(v) > 0.0, "3 positive numbers [x, y, z]"),
        "dz_vrp": (_positive, "positive"),
        "observer_gain": (_positive, "positive"),
        "observer_vertical_gain": (_nonnegative, ">= 0 (0: off)"),
    },
    StepAdjusterConfig: {"blend_s": (_nonnegative, ">= 0")},
}


def _check_fields(config, path: str) -> None:
    """Checks that every number in ``config`` (a dataclass, recursively) is finite and each field
    in ``_FIELD_RULES`` in its range; raises ScenarioError naming ``path.field``."""
    for field in dataclasses.fields(config):
        value, where = getattr(config, field.name), f"{path}.{field.name}" if path else field.name
        if dataclasses.is_dataclass(value):
            if type(value) in _FIELD_RULES:  # (other nested configs check themselves)
                _check_fields(value, where)
            continue
        items = value if isinstance(value, list) else [value]
        for i, item in enumerate(items):
            if dataclasses.is_dataclass(item):  # pushes, terrain
                _check_fields(item, f"{where}[{i}]")
        if any(isinstance(v, float) and not math.isfinite(v) for v in items):
            raise ScenarioError(f"{where} must be finite, got {value}")
        rule = _FIELD_RULES.get(type(config), {}).get(field.name)
        if rule is not None and value is not None and not rule[0](value):
            raise ScenarioError(f"{where} must be {rule[1]}, got {value!r}")


def _check_schema(data, schema, path: str = "") -> None:
    """Checks parsed YAML against the dataclass ``schema`` before Drake's typed loader sees it, so
    an unknown key or a value of the wrong type is reported with its full path (Drake's own
    messages name neither the section nor the field)."""
    hints = typing.get_type_hints(schema)
    section = f"section {path!r}" if path else "the top level"
    if not isinstance(data, dict):
        raise ScenarioError(f"{path or 'the file'} must be a mapping of fields ({', '.join(hints)}), got {data!r}")
    for key, value in data.items():
        if key not in hints:
            guess = difflib.get_close_matches(str(key), hints, n=1)
            hint = f"did you mean {guess[0]!r}?" if guess else f"allowed: {', '.join(hints)}"
            raise ScenarioError(f"unknown field {key!r} in {section}; {hint}")
        _check_value(value, hints[key], f"{path}.{key}" if path else str(key))


def _check_value(value, hint, path: str) -> None:
    if typing.get_origin(hint) is typing.Union and type(None) in typing.get_args(hint):
        if value is None:  # unset: the robot's (see resolve_for_robot)
            return
        (hint,) = [arg for arg in typing.get_args(hint) if arg is not type(None)]
    if dataclasses.is_dataclass(hint):
        _check_schema(value, hint, path)
    elif typing.get_origin(hint) is dict:
        if not isinstance(value, dict):
            raise ScenarioError(f"{path} must be a mapping, got {value!r}")
        key_type, item = typing.get_args(hint)
        for key, element in value.items():
            _check_value(key, key_type, f"{path} key")
            _check_value(element, item, f"{path}[{key!r}]")
    elif typing.get_origin(hint) is list:
        if not isinstance(value, list):
            raise ScenarioError(f"{path} must be a list, got {value!r}")
        (item,) = typing.get_args(hint)
        for i, element in enumerate(value):
            _check_value(element, item, f"{path}[{i}]")
    elif not _is_a(value, hint):
        raise ScenarioError(f"{path} must be {_TYPE_NAMES.get(hint, hint.__name__)}, got {value!r}")


_TYPE_NAMES = {float: "a number", int: "a whole number", bool: "true or false", str: "a string"}


def _is_a(value, hint) -> bool:
    if hint is float:
        if isinstance(value, str):  # PyYAML reads 1e-3 as a string; Drake's loader as a number
            try:
                float(value)
            except ValueError:
                return False
            return value.strip().lower() not in ("nan", "inf", "-inf", "infinity")
        return isinstance(value, (int, float)) and not isinstance(value, bool)
    if hint is int:
        return isinstance(value, int) and not isinstance(value, bool)
    return isinstance(value, hint)


def builtin_scenarios() -> List[str]:
    """Names of the built-in scenarios."""
    return sorted(path.stem for path in SCENARIO_DIR.glob("*.yaml"))


def scenario_path(name_or_path) -> Path:
    """The YAML file of a built-in name or a path. Anything with a directory part or a suffix is a
    path (``./stand`` is never the built-in ``stand``); a bare word is a built-in name."""
    text = str(name_or_path)
    path = Path(text)
    if path.suffix or path.parent != Path(".") or text.startswith("."):
        if not path.is_file():
            raise FileNotFoundError(f"scenario file not found: {text}" + (" (it is a directory)" if path.is_dir() else ""))
        return path
    builtin = SCENARIO_DIR / f"{text}.yaml"
    if not builtin.is_file():
        raise ScenarioError(f"unknown scenario {text!r}; built-in: {', '.join(builtin_scenarios())} "
                            "(a file needs its path, e.g. ./my_scenario.yaml)")
    return builtin


def robot_defaults(robot: str) -> Scenario:
    """A default Scenario with the robot description's gains (what a scenario file overrides)."""
    from dcm_drake.robots import load_robot_description

    controller = ControllerConfig()
    _apply_robot_gains(load_robot_description(robot), controller)
    return Scenario(robot=robot, controller=controller)


def _apply_robot_gains(description, controller: ControllerConfig) -> None:
    """Sets the description's ``k_xi`` and ``whole_body`` gains (those it states) on ``controller``."""
    params = dataclasses.replace(controller.whole_body)
    for name, value in description.whole_body.items():
        if not hasattr(params, name):
            raise ValueError(f"robot {description.name}: whole_body.{name} is not a WholeBodyControllerParams field")
        setattr(params, name, type(getattr(params, name))(value))
    controller.whole_body = params
    if description.k_xi:
        controller.k_xi = list(description.k_xi)


def load_scenario(name_or_path, robot: Optional[str] = None) -> Scenario:
    """A built-in scenario by name (see :func:`builtin_scenarios`) or a YAML file by path,
    resolved for ``robot`` (a built-in robot name or description path; default: the scenario's).

    Resolving takes the robot's gains and nominal gait sizes where the scenario sets none, and
    converts what a scenario written for another robot sets (see :func:`resolve_for_robot`).
    Raises FileNotFoundError for a missing file and :class:`ScenarioError` (a ValueError) naming
    the file and the field for anything wrong inside it."""
    path = scenario_path(name_or_path)
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as error:
        mark = getattr(error, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        raise ScenarioError(f"{path}: not valid YAML{where}: {getattr(error, 'problem', None) or error}") from None
    try:
        _check_schema({} if data is None else data, Scenario)
        written_for = _robot_relative_to(path, _load(path, Scenario()).robot)
        scenario = _load(path, robot_defaults(robot or written_for))
        scenario.robot = written_for
        scenario.validate()
    except (ValueError, RuntimeError) as error:
        raise ScenarioError(f"{path}: {error}") from None
    return resolve_for_robot(scenario, robot)


def _robot_relative_to(scenario_file: Path, robot: str) -> str:
    """A robot description path in a scenario file is relative to that file (a name stays a name)."""
    candidate = Path(robot)
    if (candidate.suffix or "/" in robot) and not candidate.is_absolute():
        return str(scenario_file.parent / candidate)
    return robot


def _load(path: Path, defaults: Scenario) -> Scenario:
    return yaml_load_typed(schema=Scenario, filename=str(path), defaults=defaults)


def resolve_for_robot(scenario: Scenario, robot: Optional[str] = None) -> Scenario:
    """The scenario, written for ``scenario.robot``, as run on ``robot`` (default: the same).

    Pushes given per kg get their force from the robot's mass. For another robot than the one the
    scenario is written for, the lengths it sets (step length, width, height and lateral step,
    swing apex, ``dz_vrp``, ``ss_vrp_travel``, terrain boxes) scale with the standing CoM height,
    push forces with the mass, a push on the written-for robot's base pushes the new one's base,
    and the gains the new robot's description states (``k_xi``, ``whole_body``) replace the
    scenario's; times stay. Returns a new Scenario with ``robot`` set to the robot it runs on."""
    from dcm_drake.robot import robot_info

    target = robot or scenario.robot
    info = robot_info(target)
    resolved = dataclasses.replace(scenario, robot=target, walking=dataclasses.replace(scenario.walking),
                                   controller=dataclasses.replace(scenario.controller),
                                   pushes=[dataclasses.replace(p) for p in scenario.pushes],
                                   terrain=[dataclasses.replace(b) for b in scenario.terrain])
    if target != scenario.robot:
        source = robot_info(scenario.robot)
        _scale(resolved, info.com_height / source.com_height, info.mass / source.mass)
        # Gains the scenario tuned for its robot give way to those the new robot's description states.
        _apply_robot_gains(info.description, resolved.controller)
        for push in resolved.pushes:
            if push.body == source.base_body:
                push.body = ""
    for push in resolved.pushes:
        if push.force_per_kg:
            push.force_N = [info.mass * f for f in push.force_per_kg]
    _fill_from_robot(resolved, info)
    return resolved


def _fill_from_robot(scenario: Scenario, info) -> None:
    """What the scenario leaves unset (None), from the robot: nominal gait sizes, ``dz_vrp``."""
    walking, description = scenario.walking, info.description
    if walking.step_length is None:
        walking.step_length = description.step_length_m
    if walking.step_width is None:
        walking.step_width = info.step_width
    if walking.swing_apex_m is None:
        walking.swing_apex_m = description.swing_apex_m
    if scenario.controller.dz_vrp is None:
        scenario.controller.dz_vrp = info.com_height


def _scale(scenario: Scenario, length: float, mass: float) -> None:
    walking = scenario.walking
    for name in ("step_length", "step_width", "step_height", "lateral_step", "swing_apex_m", "ss_vrp_travel"):
        if getattr(walking, name) is not None:
            setattr(walking, name, length * getattr(walking, name))
    if scenario.controller.dz_vrp is not None:
        scenario.controller.dz_vrp *= length
    for box in scenario.terrain:
        box.center, box.size = [length * c for c in box.center], [length * c for c in box.size]
    for push in scenario.pushes:
        if not push.force_per_kg:
            push.force_N = [mass * f for f in push.force_N]
