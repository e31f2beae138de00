"""``StateSensor``: the plant state as the controller measures it (white noise, latency)."""

from __future__ import annotations

import math

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from dcm_drake.method.sensing import Sensing, StateLayout, noisy_state


def state_layout(plant) -> StateLayout:
    """The :class:`StateLayout` of a finalised plant with one quaternion floating base."""
    bases = list(plant.GetFloatingBaseBodies())
    if len(bases) != 1:
        raise ValueError(f"the plant must have exactly one floating base body, got {len(bases)}")
    base = plant.get_body(bases[0])
    if not base.has_quaternion_dofs():
        raise ValueError(f"the floating base {base.name()} must use a quaternion")
    return StateLayout.floating(plant.num_positions(), plant.num_velocities(),
                                base.floating_positions_start(), base.floating_velocities_start_in_v())


class StateSensor(LeafSystem):
    """Sits between the plant and the controller: passes on the plant state ``latency_ticks`` control
    ticks late, with white noise (:func:`~dcm_drake.method.sensing.noisy_state`).

    Args:
        plant: the finalised plant whose state is measured (for the state's layout).
        sensing: the noise and latency (:class:`~dcm_drake.method.sensing.Sensing`).
        period: the control tick [s].

    Input port ``plant_state`` (nq + nv, the true state); output port ``measured_state`` (nq + nv).

    Timing. With ``latency_ticks = 0`` the output is a direct feedthrough of the input (plus the
    noise of the current tick ``floor(t / period)``): the controller sees what it would see
    without the sensor. With ``L = latency_ticks > 0`` the discrete state holds the last ``L``
    samples, oldest first; each periodic tick at ``t_k`` shifts in ``x(t_k)``, and the output
    at ``t_k`` is the oldest, ``x(t_k-L)``, with that sample's noise. The initialization event
    fills the buffer with the initial state (the controller starts from where the robot is).
    """

    def __init__(self, plant, sensing: Sensing = Sensing(), period: float = 1e-3):
        super().__init__()
        sensing.validate()
        if not (math.isfinite(period) and period > 0.0):
            raise ValueError(f"period must be finite and positive, got {period}")
        self._layout, self._sensing, self._period = state_layout(plant), sensing, float(period)
        n = self._layout.size
        self._state = self.DeclareVectorInputPort("plant_state", n)
        latency = sensing.latency_ticks
        if latency > 0:
            # Until the initialization event fills it with the initial state, the buffer holds the
            # plant's default state (what other systems' initialization events see).
            default = plant.GetPositionsAndVelocities(plant.CreateDefaultContext())
            self._buffer = self.DeclareDiscreteState(BasicVector(np.tile(default, latency)))
            self.DeclareInitializationDiscreteUpdateEvent(self._fill)
            self.DeclarePeriodicDiscreteUpdateEvent(self._period, 0.0, self._shift)
            prerequisites = {self.xd_ticket(), self.time_ticket()}
        else:
            prerequisites = {self._state.ticket(), self.time_ticket()}
        self.DeclareVectorOutputPort("measured_state", n, self._measure, prerequisites_of_calc=prerequisites)

    @property
    def sensing(self) -> Sensing:
        return self._sensing

    @property
    def layout(self) -> StateLayout:
        return self._layout

    def _tick(self, context) -> int:
        return int(math.floor(context.get_time() / self._period + 1e-6))

    def _fill(self, context, discrete_state):
        x = self._state.Eval(context)
        discrete_state.get_mutable_vector(self._buffer).SetFromVector(np.tile(x, self._sensing.latency_ticks))

    def _shift(self, context, discrete_state):
        n, old = self._layout.size, context.get_discrete_state(self._buffer).value()
        discrete_state.get_mutable_vector(self._buffer).SetFromVector(np.r_[old[n:], self._state.Eval(context)])

    def _measure(self, context, output):
        latency = self._sensing.latency_ticks
        if latency > 0:
            sample = context.get_discrete_state(self._buffer).value()[: self._layout.size]
        else:
            sample = self._state.Eval(context)
        output.SetFromVector(noisy_state(sample, self._layout, self._sensing, max(0, self._tick(context) - latency)))
