"""A live Meshcat session: the scenario runs at real time, with controls on the Meshcat page.

Controls (Meshcat's buttons and sliders, top right of the page):

- **Push**: a 0.1 s push at the pelvis, now, towards ``push direction [deg]`` (world frame, from
  +x towards +y: 90 pushes to the left) with ``push impulse [N s]``;
- ``sustained force [N]`` and ``sustained direction [deg]``: a force held at the pelvis while the
  slider stays up; the disturbance observer's estimate (when it is on) is drawn beside it;
- **Pause / Resume**, **Restart** (the scenario from its start);
- ``step adjustment (at restart)``, ``disturbance observer (at restart)``: 0 off, 1 on, taking
  effect at the next Restart (they change the diagram, which is then built again).

:class:`LiveSession` reads the controls between short simulation steps (``poll`` / ``step``), so it
runs without a browser too: tests click its buttons by injecting the messages a browser sends.
"""

from __future__ import annotations

import dataclasses
import sys
import threading
import time

import numpy as np
from pydrake.systems.framework import LeafSystem

from dcm_drake.scenarios import Scenario
from dcm_drake.simulation import build_simulation

PUSH_DURATION_S = 0.1
STEP_S = 0.05  # simulated time between two reads of the controls
#: The camera first looks at the robot from ahead and to its left, a little above (pushes along y are seen side on).
CAMERA_POSITION, CAMERA_TARGET = [3.4, 1.2, 1.5], [0.6, 0.0, 0.6]

PAUSE, RESTART, PUSH = "Pause / Resume", "Restart", "Push"
PUSH_DIRECTION, PUSH_IMPULSE = "push direction [deg]", "push impulse [N s]"
SUSTAINED_FORCE, SUSTAINED_DIRECTION = "sustained force [N]", "sustained direction [deg]"
STEP_ADJUSTMENT, OBSERVER = "step adjustment (at restart)", "disturbance observer (at restart)"
#: Slider name -> (min, max, step); the initial value comes from LiveSession.
SLIDERS = {
    PUSH_DIRECTION: (0.0, 360.0, 15.0),
    PUSH_IMPULSE: (0.0, 60.0, 1.0),
    SUSTAINED_FORCE: (0.0, 250.0, 5.0),
    SUSTAINED_DIRECTION: (0.0, 360.0, 15.0),
    STEP_ADJUSTMENT: (0.0, 1.0, 1.0),
    OBSERVER: (0.0, 1.0, 1.0),
}
#: What the (at restart) toggles switch in the scenario.
TOGGLES = {STEP_ADJUSTMENT: "step_adjustment", OBSERVER: "disturbance_observer"}


def horizontal(magnitude: float, direction_deg: float) -> np.ndarray:
    """A horizontal world vector of this size, ``direction_deg`` from +x towards +y."""
    angle = np.radians(direction_deg)
    return magnitude * np.array([np.cos(angle), np.sin(angle), 0.0])


class LiveForce(LeafSystem):
    """The live session's force on the pelvis, for the walking diagram's ``applied_force`` input:
    a sustained force plus the last push (constant over ``[start, start + duration)``).

    Discrete state (so a restart's fresh context has none): ``[sustained (3), push force (3),
    push start]``. Output port ``applied_force`` (3, world [N]).
    """

    def __init__(self, push_duration_s: float = PUSH_DURATION_S):
        super().__init__()
        self._duration = float(push_duration_s)
        self._state = self.DeclareDiscreteState(np.r_[np.zeros(6), -np.inf])
        self.DeclareVectorOutputPort("applied_force", 3, self._calc, {self.xd_ticket(), self.time_ticket()})

    def _calc(self, context, output):
        value = context.get_discrete_state(self._state).value()
        pushing = value[6] <= context.get_time() < value[6] + self._duration
        output.SetFromVector(value[:3] + (value[3:6] if pushing else 0.0))

    def set_sustained(self, context, force) -> None:
        self._mutable(context)[:3] = force

    def push(self, context, force) -> None:
        """Starts a push of ``force`` [N] now (it lasts ``push_duration_s``)."""
        value = self._mutable(context)
        value[3:6], value[6] = force, context.get_time()

    def _mutable(self, context):
        return context.get_mutable_discrete_state(self._state).get_mutable_value()


class LiveSession:
    """Runs ``scenario`` in ``meshcat`` with the controls above.

    Args:
        scenario: what to run (its ``step_adjustment`` and ``disturbance_observer`` are the
            toggles' initial values).
        meshcat: a ``pydrake.geometry.Meshcat``.
        duration_s: how long a run lasts (default the scenario's).
        realtime_rate: the simulator's target real-time rate (0: as fast as it can).
        out: where status lines go.
    """

    def __init__(self, scenario: Scenario, meshcat, duration_s: float | None = None,
                 realtime_rate: float = 1.0, out=sys.stdout):
        self._scenario, self._meshcat, self._out = scenario, meshcat, out
        self._duration = scenario.duration_s if duration_s is None else float(duration_s)
        if not (np.isfinite(self._duration) and self._duration > 0.0):
            raise ValueError(f"duration_s must be positive and finite, got {duration_s}")
        self._rate = float(realtime_rate)
        self._stop, self._said_serving = threading.Event(), False
        self._add_controls()
        self._build(scenario)

    # -- the controls ------------------------------------------------------------------------
    def _add_controls(self):
        meshcat = self._meshcat
        for name in (PUSH, PAUSE, RESTART):
            meshcat.AddButton(name)
        initial = {PUSH_DIRECTION: 90.0, PUSH_IMPULSE: 20.0, SUSTAINED_FORCE: 0.0, SUSTAINED_DIRECTION: 0.0,
                   **{name: float(getattr(self._scenario, field)) for name, field in TOGGLES.items()}}
        for name, (low, high, step) in SLIDERS.items():
            meshcat.AddSlider(name, low, high, step, initial[name])
        self._clicks = {name: 0 for name in (PUSH, PAUSE, RESTART)}
        self.paused = False

    def _clicked(self, name) -> bool:
        """Whether ``name`` was clicked since the last look (several clicks count as one)."""
        count = self._meshcat.GetButtonClicks(name)
        clicked, self._clicks[name] = count > self._clicks[name], count
        return clicked

    def close(self) -> None:
        """Removes the controls from the page."""
        self._meshcat.DeleteAddedControls()

    # -- the simulation ----------------------------------------------------------------------
    def _build(self, scenario):
        """(Re)builds the diagram for ``scenario``; the overlay and robot are drawn anew."""
        self._meshcat.Delete("dcm_drake")
        self._built = scenario
        forces = {}

        def add_live_force(builder, walking):
            forces["system"] = builder.AddNamedSystem("live_force", LiveForce())
            builder.Connect(forces["system"].get_output_port(), walking.GetInputPort("applied_force"))

        self.setup = build_simulation(scenario, self._meshcat, extend=add_live_force)
        self._force = forces["system"]
        self._default_context = self.setup.diagram.CreateDefaultContext()
        self.setup.simulator.set_target_realtime_rate(self._rate)
        self._meshcat.SetCameraPose(CAMERA_POSITION, CAMERA_TARGET)
        self._start_run()

    def _start_run(self):
        self.setup.fall.clear()
        self.setup.simulator.Initialize()
        self.setup.simulator.ResetStatistics()
        self._mark_speed()
        self._slow_reported, self.ended = False, False
        self._apply_sustained()

    def restart(self) -> None:
        """The scenario from its start, with the toggles as they are now (rebuilt if they changed)."""
        wanted = dataclasses.replace(
            self._scenario, **{field: bool(round(self._meshcat.GetSliderValue(name))) for name, field in TOGGLES.items()}
        )
        if any(getattr(wanted, field) != getattr(self._built, field) for field in TOGGLES.values()):
            self._build(wanted)
        else:
            self.setup.simulator.get_mutable_context().SetTimeStateAndParametersFrom(self._default_context)
            self._start_run()
        self._say(f"restarted ({', '.join(f'{f} {getattr(wanted, f)}' for f in TOGGLES.values())})")

    @property
    def time(self) -> float:
        return self.setup.simulator.get_context().get_time()

    @property
    def force_context(self):
        return self._force.GetMyMutableContextFromRoot(self.setup.simulator.get_mutable_context())

    def _apply_sustained(self):
        force = horizontal(self._meshcat.GetSliderValue(SUSTAINED_FORCE), self._meshcat.GetSliderValue(SUSTAINED_DIRECTION))
        self._force.set_sustained(self.force_context, force)

    def poll(self) -> None:
        """Acts on the controls touched since the last poll."""
        if self._clicked(RESTART):
            self.restart()
        if self._clicked(PAUSE):
            self.paused = not self.paused
            if not self.paused:  # real-time pacing starts again from here
                self.setup.simulator.ResetStatistics()
                self._mark_speed()
            self._say(("paused" if self.paused else "resumed") + f" at t = {self.time:.2f} s")
        if self._clicked(PUSH):
            impulse, direction = self._meshcat.GetSliderValue(PUSH_IMPULSE), self._meshcat.GetSliderValue(PUSH_DIRECTION)
            self._force.push(self.force_context, horizontal(impulse / PUSH_DURATION_S, direction))
            self._say(f"push {impulse:g} N s towards {direction:g} deg at t = {self.time:.2f} s")
        self._apply_sustained()

    def step(self, dt: float = STEP_S) -> None:
        """Polls the controls, then simulates ``dt`` more (unless paused, fallen or ended)."""
        self.poll()
        if self.paused or self.ended:
            return
        self.setup.simulator.AdvanceTo(min(self.time + dt, self._duration))
        if self.setup.fall:
            self.ended = True
            self._say(f"the robot fell at t = {self.setup.fall[0]:.2f} s (Restart runs it again)")
        elif self.time >= self._duration - 1e-9:
            self.ended = True
            self._say(f"the scenario ended at t = {self.time:.2f} s (Restart runs it again)")
        self._report_speed()

    def _mark_speed(self):
        self._speed_mark = (time.perf_counter(), self.time)

    def _report_speed(self):
        """Says once a run if the simulation cannot keep up with the target rate."""
        wall, simulated = time.perf_counter() - self._speed_mark[0], self.time - self._speed_mark[1]
        if self._rate > 0 and not self._slow_reported and simulated > 1.0:
            factor = simulated / wall
            if factor < 0.9 * self._rate:
                self._slow_reported = True
                self._say(f"cannot keep up with real time: running as fast as it can, {factor:.2f}x")

    def run(self, wait: bool = True) -> bool:
        """Runs until the scenario ends or the robot falls; with ``wait``, keeps serving (and
        acting on the controls: Restart runs again) until :meth:`stop` or Ctrl-C. Returns whether
        the (last) run fell."""
        while not self._stop.is_set() and (wait or not self.ended):
            if self.paused or self.ended:
                self.poll()
                time.sleep(0.05)
            else:
                self.step()
            if self.ended and wait and not self._said_serving:
                self._said_serving = True
                self._say(f"serving {self._meshcat.web_url()} until Ctrl-C")
        return bool(self.setup.fall)

    def stop(self) -> None:
        """Ends :meth:`run` (from another thread)."""
        self._stop.set()

    def _say(self, text):
        print(text, file=self._out, flush=True)
