"""Checks of the whole-body QP controller (dcm_drake.control.qp and
dcm_drake.systems.whole_body_controller): one-tick isolation, failure fallback, argument checks,
and closed-loop simulations (standing, standing on one leg, pushes) with a test-local DCM law."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from pydrake.common.value import AbstractValue
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import ExternallyAppliedSpatialForce
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import BasicVector, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import ConstantVectorSource

from dcm_drake.control.qp import rotation_log, rpy_to_rotation
from dcm_drake.robot import HUMANOID, SIDES, build_plant, standing_positions
from dcm_drake.systems.whole_body_controller import (
    WholeBodyController,
    WholeBodyControllerParams,
)

PARAMS = WholeBodyControllerParams()


# ---------------------------------------------------------------------------------------------
# Test-local helpers: a DCM tracking law, foot references, a push source.

def quintic(s):
    """Smooth 0 -> 1 step (zero velocity and acceleration at both ends), with derivatives."""
    s = min(max(s, 0.0), 1.0)
    return (10 * s**3 - 15 * s**4 + 6 * s**5, 30 * s**2 - 60 * s**3 + 30 * s**4,
            60 * s - 180 * s**2 + 120 * s**3)


class DcmLaw(LeafSystem):
    """v = xi_ref + (1 + k_xi b)(xi - xi_ref), xi = x + b xdot, from the plant state.

    ``xi_ref(t)`` = ``start`` moved to ``goal`` (x, y only) by a quintic over
    [t_move, t_move + move_duration]; z = the initial CoM height."""

    def __init__(self, plant, start, goal=None, t_move=0.0, move_duration=1.0, k_xi=3.0,
                 b=PARAMS.b):
        super().__init__()
        self._plant, self._ctx = plant, plant.CreateDefaultContext()
        self._start = np.asarray(start, float)
        self._goal = self._start if goal is None else np.asarray(goal, float)
        self._t_move, self._T, self._k, self._b = t_move, move_duration, k_xi, b
        self._nq = plant.num_positions()
        self.DeclareVectorInputPort("plant_state", plant.num_multibody_states())
        self.DeclareVectorOutputPort("vrp_cmd", 3, self._calc)

    def xi_ref(self, t):
        s, sd, _ = quintic((t - self._t_move) / self._T)
        return self._start + s * (self._goal - self._start)

    def _calc(self, context, output):
        x = self.get_input_port().Eval(context)
        self._plant.SetPositionsAndVelocities(self._ctx, x)
        com = self._plant.CalcCenterOfMassPositionInWorld(self._ctx)
        com_dot = self._plant.CalcCenterOfMassTranslationalVelocityInWorld(self._ctx)
        xi = com + self._b * com_dot
        xi_ref = self.xi_ref(context.get_time())
        output.SetFromVector(xi_ref + (1.0 + self._k * self._b) * (xi - xi_ref))


class FootRefs(LeafSystem):
    """foot_refs (20) and contact_state (2): feet at ``sole_positions``; optionally the right foot
    released at ``t_release`` and raised by ``lift`` m with a quintic over ``rise_duration``."""

    def __init__(self, sole_positions, t_release=None, lift=0.0, rise_duration=1.0):
        super().__init__()
        self._p = np.asarray(sole_positions, float)
        self._t_release, self._lift, self._T = t_release, lift, rise_duration
        self.DeclareVectorOutputPort("foot_refs", 20, self._calc_refs)
        self.DeclareVectorOutputPort("contact_state", 2, self._calc_contact)

    def _released(self, t):
        return self._t_release is not None and t >= self._t_release

    def _calc_refs(self, context, output):
        refs = np.zeros(20)
        for i in range(2):
            refs[10 * i:10 * i + 3] = self._p[i]
        t = context.get_time()
        if self._released(t):
            s, sd, sdd = quintic((t - self._t_release) / self._T)
            refs[10 + 2] += self._lift * s
            refs[10 + 5] = self._lift * sd / self._T
            refs[10 + 8] = self._lift * sdd / self._T**2
        output.SetFromVector(refs)

    def _calc_contact(self, context, output):
        output.SetFromVector([1.0, 0.0 if self._released(context.get_time()) else 1.0])


class Push(LeafSystem):
    """A constant world-frame force at the pelvis origin during [t0, t0 + duration)."""

    def __init__(self, plant, force, t0, duration):
        super().__init__()
        self._body = plant.GetBodyByName("pelvis").index()
        self._force, self._t0, self._t1 = np.asarray(force, float), t0, t0 + duration
        self.DeclareAbstractOutputPort(
            "spatial_forces", lambda: AbstractValue.Make([ExternallyAppliedSpatialForce()]),
            self._calc)

    def _calc(self, context, output):
        push = ExternallyAppliedSpatialForce()
        push.body_index = self._body
        push.p_BoBq_B = np.zeros(3)
        t = context.get_time()
        force = self._force if self._t0 <= t < self._t1 else np.zeros(3)
        push.F_Bq_W = SpatialForce(np.zeros(3), force)
        output.set_value([push])


def standing_reference():
    """(plant, instance, q0, CoM, sole positions) of the nominal stance."""
    builder = DiagramBuilder()
    plant, _, instance = build_plant(builder)
    q0 = standing_positions(plant, instance)
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, q0)
    com = plant.CalcCenterOfMassPositionInWorld(context)
    soles = np.array([plant.GetFrameByName(HUMANOID.sole_frame_names[s])
                      .CalcPoseInWorld(context).translation() for s in SIDES])
    return plant, instance, q0, com, soles


class Rig:
    """Plant + controller + DCM law + feet references (+ optional push), ready to simulate."""

    def __init__(self, params=PARAMS, vrp_goal=None, t_move=0.0, move_duration=1.5,
                 t_release=None, lift=0.0, push=None, k_xi=3.0):
        builder = DiagramBuilder()
        plant, _, instance = build_plant(builder)
        self.plant = plant
        self.q0 = standing_positions(plant, instance)
        ctx = plant.CreateDefaultContext()
        plant.SetPositions(ctx, self.q0)
        self.com0 = plant.CalcCenterOfMassPositionInWorld(ctx)
        self.soles0 = np.array([self.sole_frame(s).CalcPoseInWorld(ctx).translation()
                                for s in SIDES])
        self.controller = builder.AddSystem(WholeBodyController(plant, params))
        goal = None if vrp_goal is None else np.r_[vrp_goal, self.com0[2]]
        self.law = builder.AddSystem(DcmLaw(plant, self.com0, goal, t_move, move_duration,
                                            k_xi, params.b))
        refs = builder.AddSystem(FootRefs(self.soles0, t_release, lift))
        c = self.controller
        builder.Connect(plant.get_state_output_port(), c.GetInputPort("plant_state"))
        builder.Connect(plant.get_state_output_port(), self.law.get_input_port())
        builder.Connect(self.law.get_output_port(), c.GetInputPort("vrp_cmd"))
        builder.Connect(refs.GetOutputPort("foot_refs"), c.GetInputPort("foot_refs"))
        builder.Connect(refs.GetOutputPort("contact_state"), c.GetInputPort("contact_state"))
        builder.Connect(c.GetOutputPort("joint_torques"), plant.get_actuation_input_port(instance))
        if push is not None:
            pusher = builder.AddSystem(Push(plant, *push))
            builder.Connect(pusher.get_output_port(), plant.get_applied_spatial_force_input_port())
        self.diagram = builder.Build()
        self.simulator = Simulator(self.diagram)
        self.context = self.simulator.get_mutable_context()
        self.plant_context = plant.GetMyMutableContextFromRoot(self.context)
        self.controller_context = c.GetMyContextFromRoot(self.context)
        plant.SetPositions(self.plant_context, self.q0)

    def sole_frame(self, side):
        return self.plant.GetFrameByName(HUMANOID.sole_frame_names[side])

    def observe(self):
        ctx = self.plant_context
        return {
            "com": self.plant.CalcCenterOfMassPositionInWorld(ctx),
            "soles": np.array([self.sole_frame(s).CalcPoseInWorld(ctx).translation()
                               for s in SIDES]),
            "tau": self.controller.GetOutputPort("joint_torques").Eval(self.controller_context),
            "failures": self.controller.GetOutputPort("qp_failures")
            .Eval(self.controller_context)[0],
        }

    def run(self, t_end, dt=0.01):
        """Simulates to t_end, sampling observe() every dt; returns times and samples."""
        times, samples = [], []
        t = 0.0
        self.simulator.Initialize()
        while t < t_end - 1e-9:
            t = min(t + dt, t_end)
            self.simulator.AdvanceTo(t)
            times.append(t)
            samples.append(self.observe())
        return np.array(times), samples
