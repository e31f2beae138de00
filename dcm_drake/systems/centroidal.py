"""``CentroidalStateEstimator``: CoM, CoM velocity, DCM and linear momentum from the plant state."""

from __future__ import annotations

import math

import numpy as np
from pydrake.systems.framework import LeafSystem


class CentroidalStateEstimator(LeafSystem):
    """Centroidal quantities of the robot, computed from the full plant state (direct feedthrough).

    Args:
        plant: the finalised MultibodyPlant (queried through this system's own plant context).
        b: DCM time constant [s], for ``xi = x + b xdot`` (1).

    Input port ``plant_state`` (nq + nv). Output ports (3 each, world frame): ``com`` [m],
    ``com_velocity`` [m/s], ``dcm`` [m], ``linear_momentum`` [kg m/s].
    """

    def __init__(self, plant, b: float):
        super().__init__()
        if not (math.isfinite(b) and b > 0.0):
            raise ValueError(f"the DCM time constant b must be finite and positive, got {b}")
        self._plant, self._b = plant, float(b)
        self._plant_context = plant.CreateDefaultContext()
        self._mass = plant.CalcTotalMass(self._plant_context)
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
        self._plant.SetPositionsAndVelocities(self._plant_context, plant_state)
        com = self._plant.CalcCenterOfMassPositionInWorld(self._plant_context)
        com_velocity = self._plant.CalcCenterOfMassTranslationalVelocityInWorld(self._plant_context)
        return com, com_velocity
