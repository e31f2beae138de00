"""``ExternalPushes``: scheduled external forces on bodies, for the plant's applied-force input."""

from __future__ import annotations

import struct

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import ExternallyAppliedSpatialForce
from pydrake.multibody.tree import BodyIndex
from pydrake.systems.framework import LeafSystem


class ExternalPushes(LeafSystem):
    """Applies each push (``body``, ``start_s``, ``duration_s``, ``force_N``, ``ramp_s``) at its body's
    origin (``body`` '': the floating base), through ``ExternallyAppliedSpatialForce`` (a function of
    time only), plus the force on the input port ``applied_force`` (3, world [N], at
    ``applied_body``'s origin, '' the floating base; zero when the port is not connected): a force
    from outside the diagram, e.g. a live session's push button.

    Output ports: ``spatial_forces`` (abstract, to ``plant.get_applied_spatial_force_input_port()``)
    and ``total_force`` (3: the sum of the forces now applied, world frame [N], for logs and
    visualisation) and ``force_on_body`` (6 per push, then 6 for ``applied_force``: application
    point (body origin, world) and force), for drawing arrows.
    """

    def __init__(self, plant, pushes, applied_body: str = ""):
        super().__init__()
        self._pushes = list(pushes)
        for i, push in enumerate(self._pushes):
            push.validate(f"pushes[{i}]")
        for where, name in [*((f"pushes[{i}].body", push.body) for i, push in enumerate(self._pushes)),
                            ("applied_body", applied_body)]:
            if name and not plant.HasBodyNamed(name):
                bodies = sorted({plant.get_body(BodyIndex(i)).name() for i in range(plant.num_bodies())} - {"world"})
                raise ValueError(f"{where}: unknown body {name!r}; bodies: {', '.join(bodies)}")
        self._plant = plant
        self._bodies = [plant.GetBodyByName(name) if name else self._floating_base(plant)
                        for name in [push.body for push in self._pushes] + [applied_body]]
        self._plant_context = plant.CreateDefaultContext()
        self._zero3 = np.zeros(3)
        self._applied_forces = []  # one per body, at its origin; the force is set at each evaluation
        for body in self._bodies:
            applied = ExternallyAppliedSpatialForce()
            applied.body_index, applied.p_BoBq_B = body.index(), np.zeros(3)
            self._applied_forces.append(applied)
        # The bytes of the force each of them holds (None: not set yet). Most of the time a push's
        # force is what it was at the last evaluation (zero outside its window, flat inside), and a
        # SpatialForce costs more than all the rest of the evaluation: it is made only for a new force.
        self._forces_set = [None] * len(self._applied_forces)
        self._push_cache = [(None, None)] * len(self._pushes)  # per push: (key, force) of _push_forces
        self._key_formats = [struct.Struct(f"{1 + len(push.force_N)}d") for push in self._pushes]
        self._state = self.DeclareVectorInputPort("plant_state", plant.num_multibody_states())
        self._applied = self.DeclareVectorInputPort("applied_force", 3)
        # The forces are a function of time (when there are pushes) and of ``applied_force`` only:
        # declared so, Drake recomputes them when those change, not at every change of the state.
        forces_depend_on = {self._applied.ticket(), *([self.time_ticket()] if self._pushes else [])}
        self.DeclareAbstractOutputPort(
            "spatial_forces", lambda: AbstractValue.Make([ExternallyAppliedSpatialForce()]), self._calc_spatial,
            prerequisites_of_calc=forces_depend_on,
        )
        self.DeclareVectorOutputPort("total_force", 3, self._calc_total, prerequisites_of_calc=forces_depend_on)
        self.DeclareVectorOutputPort("force_on_body", 6 * len(self._bodies), self._calc_arrows)

    def _forces(self, context) -> list[np.ndarray]:
        """Each push's force and then the applied force [N], now (the system's own arrays: not to
        be written to)."""
        applied = self._applied.Eval(context) if self._applied.HasValue(context) else np.zeros(3)
        return [*self._push_forces(context.get_time()), np.asarray(applied, dtype=float)]

    def _push_forces(self, t: float) -> list[np.ndarray]:
        """:meth:`forces_at` ``(t)``, each push's force made anew only when its scale or ``force_N``
        changed since the last evaluation (most of the time it is zero, or flat through the push)."""
        forces = []
        for i, push in enumerate(self._pushes):
            scale = push.scale(t)
            key = self._key_formats[i].pack(scale, *push.force_N)  # (exact bytes)
            if self._push_cache[i][0] != key:
                self._push_cache[i] = key, scale * np.asarray(push.force_N, dtype=float)  # (as forces_at)
            forces.append(self._push_cache[i][1])
        return forces

    @staticmethod
    def _floating_base(plant):
        """The body a push with no ``body`` name pushes: the plant's one floating base."""
        bases = list(plant.GetFloatingBaseBodies())
        if len(bases) != 1:
            raise ValueError(f"a push with no body name needs exactly one floating base, the plant has {len(bases)}")
        return plant.get_body(bases[0])

    def forces_at(self, t: float) -> list[np.ndarray]:
        """Each push's force vector [N] at time ``t``."""
        return [push.scale(t) * np.asarray(push.force_N, dtype=float) for push in self._pushes]

    def _calc_spatial(self, context, output):
        if self._applied.HasValue(context):
            forces = self._forces(context)
        else:  # (the applied force is not applied)
            forces = self._push_forces(context.get_time())
        for i, force in enumerate(forces):  # (made once: set when their force changes)
            key = force.tobytes()  # (exact, the sign of a zero included)
            if key != self._forces_set[i]:
                self._applied_forces[i].F_Bq_W = SpatialForce(self._zero3, force)
                self._forces_set[i] = key
        output.set_value(self._applied_forces[: len(forces)])  # (copied into the output)

    def _calc_total(self, context, output):
        output.SetFromVector(sum(self._forces(context), np.zeros(3)))

    def _calc_arrows(self, context, output):
        values = np.zeros(output.size())
        self._plant.SetPositionsAndVelocities(self._plant_context, self._state.Eval(context))
        for i, (body, force) in enumerate(zip(self._bodies, self._forces(context))):
            origin = self._plant.EvalBodyPoseInWorld(self._plant_context, body).translation()
            values[6 * i : 6 * i + 6] = np.concatenate([origin, force])
        output.SetFromVector(values)
