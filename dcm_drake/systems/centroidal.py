"""``CentroidalStateEstimator``: CoM, CoM velocity, DCM and linear momentum from the plant state;
``MeasuredKinematics``: the model evaluated once per measured state, for every system that queries it."""

from __future__ import annotations

import math

import numpy as np
from pydrake.systems.framework import LeafSystem

from dcm_drake.control.rigid_body import TreeState
from dcm_drake.systems.model_tree import rigid_body_tree


class MeasuredKinematics:
    """The controller's model evaluated once per measured state, shared by the systems that query
    it (the estimator and the whole-body controller): poses, velocities, Jacobian columns, mass
    matrix, bias and CoM, all from one call of the compiled rigid-body tree
    (:mod:`dcm_drake.control.rigid_body`, read off ``plant``).

    :meth:`tree_state` evaluates only when the state differs from the last (compared by its
    bytes). A pure cache: what it returns is a function of the state alone, whichever system asked.
    At construction the tree is checked against Drake's own queries at a random state.

    Raises ValueError if the plant has a joint the tree does not model, or if the tree disagrees
    with Drake (a model feature it does not know).
    """

    #: The construction check's tolerance on ``M``, ``h``, the CoM and its velocity (relative to
    #: each quantity's largest entry; the tree and Drake agree to about 1e-14).
    CHECK_TOLERANCE = 1e-9

    def __init__(self, plant):
        self.plant = plant
        self._context = plant.CreateDefaultContext()
        self.tree = rigid_body_tree(plant, self._context)
        self._state = TreeState(self.tree)
        self._rows = {index: row for row, index in enumerate(self.tree.body_index)}
        self._key = None
        self._check_against_drake()

    @property
    def default_context(self):
        """A context of the plant at its defaults, for queries that do not depend on the state
        (masses, damping, frame offsets)."""
        return self._context

    def body_row(self, body) -> int:
        """The tree's row of a plant body (its index in :class:`TreeState`'s arrays)."""
        return self._rows[int(body.index())]

    def tree_state(self, plant_state) -> TreeState:
        """The tree evaluated at ``plant_state`` (nq + nv): read-only for callers."""
        key = plant_state.tobytes()
        if key != self._key:
            self._state.evaluate(self.tree, plant_state)
            self._key = key
        return self._state

    def com(self, plant_state) -> np.ndarray:
        """CoM position in world [m] at ``plant_state``."""
        return self.tree_state(plant_state).com

    def com_velocity(self, plant_state) -> np.ndarray:
        """CoM velocity in world [m/s] at ``plant_state``."""
        return self.tree_state(plant_state).com_velocity

    def _check_against_drake(self):
        plant = self.plant
        context = plant.CreateDefaultContext()
        rng = np.random.default_rng(0)
        x = np.concatenate([plant.GetPositions(context) + 0.3 * rng.standard_normal(plant.num_positions()),
                            rng.standard_normal(plant.num_velocities())])
        plant.SetPositionsAndVelocities(context, x)  # (Drake normalises the quaternion too)
        state = TreeState(self.tree)
        state.evaluate(self.tree, x)
        expected = {
            "mass matrix": (state.M, plant.CalcMassMatrix(context)),
            "bias term": (state.h, plant.CalcBiasTerm(context) - plant.CalcGravityGeneralizedForces(context)),
            "CoM": (state.com, plant.CalcCenterOfMassPositionInWorld(context)),
            "CoM velocity": (state.com_velocity, plant.CalcCenterOfMassTranslationalVelocityInWorld(context)),
        }
        for name, (ours, drakes) in expected.items():
            error = np.max(np.abs(ours - drakes))
            if not error <= self.CHECK_TOLERANCE * max(1.0, np.max(np.abs(drakes))):
                raise ValueError(f"the controller's rigid-body model disagrees with the plant's {name} "
                                 f"by {error:.3g}: the plant has a feature the model lacks")


class CentroidalStateEstimator(LeafSystem):
    """Centroidal quantities of the robot, computed from the full plant state (direct feedthrough).

    Args:
        plant: the finalised MultibodyPlant (the model the CoM is computed with).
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
        state = self._kinematics.tree_state(plant_state)
        return state.com, state.com_velocity
