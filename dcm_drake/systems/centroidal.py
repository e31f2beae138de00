"""``CentroidalStateEstimator``: CoM, CoM velocity, DCM and linear momentum from the plant state;
``MeasuredKinematics``: the model evaluated once per measured state, for every system that queries it."""

from __future__ import annotations

import math

import numpy as np
from pydrake.systems.framework import LeafSystem


class MeasuredKinematics:
    """One plant context holding the measured plant state, shared by the systems that query the model
    at it (the estimator and the whole-body controller), so that the kinematics are computed once
    per state, not once per system or per output port.

    :meth:`context` sets the state only when it differs (compared by its bytes, so the result is
    exactly that of a fresh context), and Drake's own cache in the context then keeps the body
    poses and velocities; the CoM and its velocity, which Drake does not cache, are kept here. A
    pure cache: what it returns is a function of the state alone, whichever Drake context asked.
    """

    def __init__(self, plant):
        self.plant = plant
        self._context = plant.CreateDefaultContext()
        self._key = None
        self._com = self._com_velocity = None

    @property
    def default_context(self):
        """The context, for queries that do not depend on the state (masses, damping); call
        :meth:`invalidate` after setting anything in it."""
        return self._context

    def invalidate(self) -> None:
        """Forgets the state set last (after the context was changed from outside)."""
        self._key = None

    def context(self, plant_state):
        """The plant context at ``plant_state`` (nq + nv)."""
        key = plant_state.tobytes()
        if key != self._key:
            self.plant.SetPositionsAndVelocities(self._context, plant_state)
            self._key, self._com, self._com_velocity = key, None, None
        return self._context

    def com(self, plant_state) -> np.ndarray:
        """CoM position in world [m] at ``plant_state``."""
        context = self.context(plant_state)
        if self._com is None:
            self._com = self.plant.CalcCenterOfMassPositionInWorld(context)
            self._com.setflags(write=False)  # shared: callers get it, not a copy
        return self._com

    def com_velocity(self, plant_state) -> np.ndarray:
        """CoM velocity in world [m/s] at ``plant_state``."""
        context = self.context(plant_state)
        if self._com_velocity is None:
            self._com_velocity = self.plant.CalcCenterOfMassTranslationalVelocityInWorld(context)
            self._com_velocity.setflags(write=False)
        return self._com_velocity


class CentroidalStateEstimator(LeafSystem):
    """Centroidal quantities of the robot, computed from the full plant state (direct feedthrough).

    Args:
        plant: the finalised MultibodyPlant (queried through this system's own plant context).
        b: DCM time constant [s], for ``xi = x + b xdot`` (1).
        kinematics: a :class:`MeasuredKinematics` of ``plant`` to share with other systems
            (default: its own); every output port reads the CoM and its velocity from it.

    Input port ``plant_state`` (nq + nv). Output ports (3 each, world frame): ``com`` [m],
    ``com_velocity`` [m/s], ``dcm`` [m], ``linear_momentum`` [kg m/s].
    """

    def __init__(self, plant, b: float, kinematics: MeasuredKinematics | None = None):
        super().__init__()
        if not (math.isfinite(b) and b > 0.0):
            raise ValueError(f"the DCM time constant b must be finite and positive, got {b}")
        if kinematics is not None and kinematics.plant is not plant:
            raise ValueError("kinematics must be a MeasuredKinematics of the same plant")
        self._plant, self._b = plant, float(b)
        self._kinematics = kinematics or MeasuredKinematics(plant)
        self._mass = plant.CalcTotalMass(self._kinematics.default_context)
        self._state = self.DeclareVectorInputPort("plant_state", plant.num_multibody_states())
        outputs = {
            "com": lambda x, v: x,
            "com_velocity": lambda x, v: v,
            "dcm": lambda x, v: x + self._b * v,
            "linear_momentum": lambda x, v: self._mass * v,
        }
        for name, formula in outputs.items():
            self.DeclareVectorOutputPort(name, 3, self._calculator(formula))

    @property
    def mass(self) -> float:
        return self._mass

    def _calculator(self, formula):
        def calc(context, output):
            output.SetFromVector(formula(*self.centroidal_state(self._state.Eval(context))))

        return calc

    def centroidal_state(self, plant_state) -> tuple[np.ndarray, np.ndarray]:
        """``(com, com_velocity)`` in world for a plant state vector."""
        return self._kinematics.com(plant_state), self._kinematics.com_velocity(plant_state)
