"""``DisturbanceObserver``: the momentum-based perturbation estimate (45)-(46) as a Drake system."""

from __future__ import annotations

import math

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from dcm_drake.method.observer import (
    check_observer_parameters,
    initial_momentum,
    observer_tick,
)


class DisturbanceObserver(LeafSystem):
    """Estimates the external force on the CoM from the CoM velocity and the known force.

    Args:
        mass: total mass m [kg].
        gain: observer gain k_F [1/s] (first-order convergence rate of the estimate), or one per
            axis (x, y, z): the recursion (45)-(46) is independent per axis, and a 0 there keeps
            that axis's estimate at zero.
        period: tick period [s]; ``gain * period <= 1`` (see :mod:`dcm_drake.method.observer`).

    Input ports: ``com_velocity`` (3, [m/s]); ``known_force`` (3, [N]: the known total force on the
    CoM without the perturbation, i.e. the commanded contact-force sum plus gravity ``m g_vec``).
    Output port: ``perturbation_force`` (3, [N]), read from the discrete state (no feedthrough).

    Tick timing. Discrete state ``F_hat`` (3, the output) and ``[p_hat (3), initialised, t_last]`` (5).

    * Initialization event (and the first periodic tick if it was not run): ``p_hat = m xdot``
      from the first measured velocity, ``F_hat = 0``.
    * Periodic tick at ``t_k = k * period``: reads ``xdot(t_k)`` and ``known_force``, which is taken
      as the force that acted over the elapsed interval ``[t_k-1, t_k)`` -- what the zero-order-hold
      state output of another periodic system (the whole-body controller's ``contact_force_cmd``)
      presents at ``t_k``. Then ``p_hat_k = p_hat_k-1 + (F_known,k-1 + F_hat_k-1)(t_k - t_k-1)``
      (46) and ``F_hat_k = k_F (m xdot(t_k) - p_hat_k)`` (45). A tick at the same instant as the
      initialization (``t = 0``) re-initialises instead of integrating.
    * So the output at time ``t`` is ``F_hat_k`` for the last tick ``t_k <= t`` (sample and hold),
      computed from the velocity sampled at ``t_k``; another periodic system updating at the same
      instants sees it one tick later, ``F_hat_k-1`` at ``t_k``. This is exactly the recursion of
      :class:`~dcm_drake.method.observer.MomentumObserver` with ``F_known,k`` the force over
      ``[t_k, t_k+1)``.
    """

    def __init__(self, mass: float, gain: float, period: float = 1e-3):
        super().__init__()
        if np.ndim(gain) == 0:
            self._mass, self._gain, self._period = check_observer_parameters(mass, gain, period)
        else:
            if np.shape(gain) != (3,):
                raise ValueError(f"gain must be a number or 3 numbers (x, y, z), got {gain}")
            if not (all(math.isfinite(g) and g >= 0.0 for g in gain) and any(g > 0.0 for g in gain)):
                raise ValueError(f"per-axis gains must be >= 0 (0: no estimate on that axis), one positive, got {gain}")
            checked = [check_observer_parameters(mass, g, period) for g in gain if g > 0.0]
            self._mass, self._period = checked[0][0], checked[0][2]
            self._gain = np.array([float(g) for g in gain])
        self._velocity = self.DeclareVectorInputPort("com_velocity", 3)
        self._known = self.DeclareVectorInputPort("known_force", 3)
        self._f_index = self.DeclareDiscreteState(BasicVector(np.zeros(3)))
        # p_hat and the tick bookkeeping in one group: one read and one write a tick.
        self._p_index = self.DeclareDiscreteState(BasicVector(np.zeros(5)))
        self._held, self._f_hat = np.zeros(5), np.zeros(3)  # (scratch: set_value copies them)
        self._gain_per_axis = np.broadcast_to(np.asarray(self._gain, dtype=float), (3,)).copy()
        self.DeclareStateOutputPort("perturbation_force", self._f_index)
        self.DeclareInitializationDiscreteUpdateEvent(self._initialise)
        self.DeclarePeriodicDiscreteUpdateEvent(self._period, 0.0, self._tick)

    @property
    def mass(self) -> float:
        return self._mass

    @property
    def gain(self) -> float:
        return self._gain

    @property
    def period(self) -> float:
        return self._period

    def momentum_estimate(self, context) -> np.ndarray:
        """``p_hat_k`` [kg m/s] held in ``context`` (consistent with the output ``F_hat_k``)."""
        return context.get_discrete_state(self._p_index).value()[:3].copy()

    def _initialise(self, context, discrete_state):
        p_hat = initial_momentum(self._mass, self._velocity.Eval(context))
        held = self._held
        held[:3], held[3], held[4] = p_hat, 1.0, context.get_time()
        discrete_state.set_value(self._f_index, np.zeros(3))
        discrete_state.set_value(self._p_index, held)

    def _tick(self, context, discrete_state):
        held = context.get_discrete_state(self._p_index).value()
        t = context.get_time()
        if held[3] < 0.5 or not t > held[4]:
            self._initialise(context, discrete_state)
            return
        # (46) then (45): propagate_momentum and estimate_perturbation, in one compiled call.
        observer_tick(held, self._known.Eval(context), context.get_discrete_state(self._f_index).value(),
                      self._velocity.Eval(context), t, self._mass, self._gain_per_axis, self._f_hat, self._held)
        discrete_state.set_value(self._f_index, self._f_hat)
        discrete_state.set_value(self._p_index, self._held)
