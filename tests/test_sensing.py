"""The sensor model alone: white noise on a floating-base state (pure numpy) and the StateSensor
system's latency and determinism, in a diagram with a stand-in plant that counts ticks."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import BasicVector, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import LogVectorOutput

from dcm_drake.method.sensing import (
    NOISE_FIELDS,
    Sensing,
    StateLayout,
    noisy_state,
    quaternion_multiply,
    rotation_quaternion,
)
from dcm_drake.robot import build_controller_plant
from dcm_drake.systems.sensor import StateSensor, state_layout

# A base at q[0:7], 4 joints: nq = 11, nv = 10.
LAYOUT = StateLayout.floating(11, 10, 0, 0)


def standing_state(rng=None):
    x = np.zeros(LAYOUT.size)
    x[0:4] = [1.0, 0.0, 0.0, 0.0]
    if rng is not None:
        axis = rng.standard_normal(3)
        x[0:4] = rotation_quaternion(axis)
        x[4:] = rng.standard_normal(LAYOUT.size - 4)
    return x


def test_layout_splits_the_state_into_its_parts():
    assert LAYOUT.size == 21
    assert (LAYOUT.quaternion, LAYOUT.base_position) == (slice(0, 4), slice(4, 7))
    assert (LAYOUT.base_angular_velocity, LAYOUT.base_velocity) == (slice(11, 14), slice(14, 17))
    np.testing.assert_array_equal(LAYOUT.joint_positions, [7, 8, 9, 10])
    np.testing.assert_array_equal(LAYOUT.joint_velocities, [17, 18, 19, 20])
    with pytest.raises(ValueError, match="nq = nv \\+ 1"):
        StateLayout.floating(10, 10, 0, 0)


def test_no_noise_is_the_state_itself_as_a_copy():
    x = standing_state(np.random.default_rng(1))
    measured = noisy_state(x, LAYOUT, Sensing(), tick=5)
    np.testing.assert_array_equal(measured, x)
    measured[0] = 7.0
    assert x[0] != 7.0


@pytest.mark.parametrize("field, entries", [
    ("joint_position_noise_rad", LAYOUT.joint_positions),
    ("joint_velocity_noise_rad_s", LAYOUT.joint_velocities),
    ("base_orientation_noise_rad", np.arange(0, 4)),
    ("base_position_noise_m", np.arange(4, 7)),
    ("base_angular_velocity_noise_rad_s", np.arange(11, 14)),
    ("base_velocity_noise_m_s", np.arange(14, 17)),
])
def test_each_noise_perturbs_its_own_part_with_its_standard_deviation(field, entries):
    sigma, x = 0.01, standing_state()
    sensing = Sensing(**{field: sigma}, seed=3)
    samples = np.array([noisy_state(x, LAYOUT, sensing, tick) for tick in range(4000)])
    changed = np.flatnonzero(np.any(samples != x, axis=0))
    np.testing.assert_array_equal(changed, entries)
    if field == "base_orientation_noise_rad":
        # The rotation vector of the perturbation (x at identity: the quaternion's vector part * 2).
        deviations = 2.0 * samples[:, 1:4]
        np.testing.assert_allclose(np.linalg.norm(samples[:, 0:4], axis=1), 1.0, atol=1e-12)
    else:
        deviations = samples[:, entries] - x[entries]
    # 4000 samples: the standard deviation's estimate is within 1.1 % (1 sigma) of sigma.
    np.testing.assert_allclose(deviations.std(axis=0), sigma, rtol=0.06)
    np.testing.assert_allclose(deviations.mean(axis=0), 0.0, atol=4 * sigma / np.sqrt(4000))


def test_the_noise_is_a_function_of_seed_and_tick():
    sensing, x = Sensing(joint_velocity_noise_rad_s=0.05, base_orientation_noise_rad=0.002, seed=11), standing_state()
    np.testing.assert_array_equal(noisy_state(x, LAYOUT, sensing, 42), noisy_state(x, LAYOUT, sensing, 42))
    assert not np.array_equal(noisy_state(x, LAYOUT, sensing, 42), noisy_state(x, LAYOUT, sensing, 43))
    other_seed = Sensing(joint_velocity_noise_rad_s=0.05, base_orientation_noise_rad=0.002, seed=12)
    assert not np.array_equal(noisy_state(x, LAYOUT, sensing, 42), noisy_state(x, LAYOUT, other_seed, 42))


@given(st.lists(st.floats(-3.0, 3.0), min_size=3, max_size=3), st.lists(st.floats(-3.0, 3.0), min_size=3, max_size=3))
def test_quaternion_product_composes_rotations(a, b):
    """exp(a) exp(b) rotates a vector as rotating by b, then by a (checked with Rodrigues' formula)."""
    def rotate(theta, v):
        angle = np.linalg.norm(theta)
        if angle < 1e-12:
            return v
        k = theta / angle
        return v * np.cos(angle) + np.cross(k, v) * np.sin(angle) + k * (k @ v) * (1 - np.cos(angle))

    def rotate_by_quaternion(q, v):
        return quaternion_multiply(quaternion_multiply(q, np.r_[0.0, v]), q * [1, -1, -1, -1])[1:]

    a, b, v = np.array(a), np.array(b), np.array([0.3, -0.5, 0.8])
    q = quaternion_multiply(rotation_quaternion(a), rotation_quaternion(b))
    assert abs(np.linalg.norm(q) - 1.0) < 1e-12
    np.testing.assert_allclose(rotate_by_quaternion(q, v), rotate(a, rotate(b, v)), atol=1e-12)


@pytest.mark.parametrize("field, value", [
    ("joint_position_noise_rad", -0.1), ("base_velocity_noise_m_s", float("nan")),
    ("latency_ticks", -1), ("latency_ticks", 1.5), ("seed", -3),
])
def test_bad_sensing_is_refused_naming_the_field(field, value):
    with pytest.raises(ValueError, match=f"Sensing.{field}"):
        Sensing(**{field: value}).validate()


def test_exact_and_noisy():
    assert Sensing().is_exact and not Sensing().noisy
    assert not Sensing(latency_ticks=1).is_exact and not Sensing(latency_ticks=1).noisy
    for name in NOISE_FIELDS:
        assert Sensing(**{name: 1e-3}).noisy


# --- the Drake system ------------------------------------------------------------------------
@pytest.fixture(scope="module")
def model():
    return build_controller_plant("humanoid")


class TickCounter(LeafSystem):
    """A stand-in discrete plant: its state is the standing state with every joint angle equal to
    the number of 1 ms ticks taken (so a sample says when it was taken)."""

    def __init__(self, x0, layout):
        super().__init__()
        self._x0, self._joints = x0, layout.joint_positions
        self._count = self.DeclareDiscreteState(BasicVector([0.0]))
        self.DeclarePeriodicDiscreteUpdateEvent(1e-3, 0.0, self._tick)
        self.DeclareVectorOutputPort("state", x0.size, self._output)

    def _tick(self, context, state):
        state.get_mutable_vector(self._count).SetFromVector(context.get_discrete_state(self._count).value() + 1)

    def _output(self, context, output):
        x = self._x0.copy()
        x[self._joints] = context.get_discrete_state(self._count).value()[0]
        output.SetFromVector(x)


def run_sensor(model, sensing, ticks=20):
    """(true joint angles, measured joint angles, measured states) logged at each tick."""
    builder = DiagramBuilder()
    x0 = model.plant.GetPositionsAndVelocities(model.plant.CreateDefaultContext())
    source = builder.AddSystem(TickCounter(x0, state_layout(model.plant)))
    sensor = builder.AddNamedSystem("sensor", StateSensor(model.plant, sensing, 1e-3))
    builder.Connect(source.get_output_port(), sensor.GetInputPort("plant_state"))
    true_log = LogVectorOutput(source.get_output_port(), builder, 1e-3)
    measured_log = LogVectorOutput(sensor.GetOutputPort("measured_state"), builder, 1e-3)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.AdvanceTo(ticks * 1e-3)
    context = simulator.get_context()
    joints = state_layout(model.plant).joint_positions
    true, measured = true_log.FindLog(context).data().T, measured_log.FindLog(context).data().T
    return true[:, joints[0]], measured[:, joints[0]], measured


@pytest.mark.parametrize("latency", [0, 1, 2, 5])
def test_the_sensor_passes_the_state_on_latency_ticks_late(model, latency):
    true, measured, _ = run_sensor(model, Sensing(latency_ticks=latency))
    # Once the buffer is full, each logged measurement is the true state of `latency` ticks before;
    # until then it is the initial state (0 ticks).
    np.testing.assert_array_equal(measured[latency:], true[: len(true) - latency])
    np.testing.assert_array_equal(measured[:latency], 0.0)


def test_the_sensor_is_deterministic_for_a_seed(model):
    sensing = Sensing(joint_position_noise_rad=1e-3, base_orientation_noise_rad=2e-3, latency_ticks=2, seed=5)
    _, _, first = run_sensor(model, sensing)
    _, _, again = run_sensor(model, sensing)
    np.testing.assert_array_equal(first, again)
    _, _, other = run_sensor(model, Sensing(joint_position_noise_rad=1e-3, base_orientation_noise_rad=2e-3,
                                            latency_ticks=2, seed=6))
    assert not np.array_equal(first, other)
    true, measured, _ = run_sensor(model, Sensing(joint_position_noise_rad=1e-3, latency_ticks=2, seed=5))
    assert 0.0 < np.abs(measured[2:] - true[:-2]).max() < 6e-3  # the noise, and nothing else


def test_the_sensor_refuses_a_plant_without_one_floating_base():
    from pydrake.multibody.plant import MultibodyPlant

    plant = MultibodyPlant(0.0)
    plant.Finalize()
    with pytest.raises(ValueError, match="exactly one floating base"):
        StateSensor(plant, Sensing())
