"""The momentum-based disturbance observer (42)-(49).

Evidence: a point mass integrated exactly (zero-order-hold known force, perturbation integrated in
closed form), the LIP/DCM dynamics integrated by RK4 under the tracking law (24) on the shifted
references (47)-(49), and the Drake system checked tick by tick against the pure recursion.
"""

import math

import numpy as np
import pytest

from conftest import rk4
from dcm_drake import plan_walk
from dcm_drake.method.observer import (
    MAX_GAIN_PERIOD,
    MomentumObserver,
    check_observer_parameters,
    compensated_contact_force,
    error_factor,
    shift_reference,
    shift_references,
)
from dcm_drake.method.tracking import dcm_tracking_law

M, K_F, DT = 45.0, 20.0, 1e-3
G_VEC = np.array([0.0, 0.0, -9.81])


def known_force(t):
    """An arbitrary known force [N] (think: commanded contact forces plus gravity)."""
    return np.array([50.0 * math.sin(3.0 * t), -20.0 * math.cos(2.0 * t), 40.0 * math.sin(t) - 5.0])


def point_mass_velocities(v0, n, impulse):
    """Exact velocities at ticks 0..n of a point mass under the zero-order-hold known force
    ``known_force(t_k)`` over ``[t_k, t_k+1)`` plus a perturbation with ``impulse(t_k)`` = its
    integral over the tick. Returns ``(velocities (n+1, 3), known forces (n, 3))``."""
    v, known = [np.asarray(v0, dtype=float)], []
    for k in range(n):
        known.append(known_force(k * DT))
        v.append(v[-1] + (known[-1] * DT + impulse(k * DT)) / M)
    return np.array(v), np.array(known)


def run_observer(obs, velocities, known):
    p_hat, estimates = obs.initial_state(velocities[0]), []
    for v, f in zip(velocities[:-1], known):
        f_hat, p_hat = obs.step(p_hat, v, f)
        estimates.append(f_hat)
    return np.array(estimates)


# ------------------------------------------------------------------------------------------------
# 1. The pure observer (45)-(46)


def test_constant_perturbation_is_estimated_as_a_first_order_lag():
    F = np.array([30.0, -12.0, 6.0])
    n = 400
    vs, known = point_mass_velocities([0.4, -0.1, 0.05], n, lambda t: F * DT)
    f_hat = run_observer(MomentumObserver(M, K_F, DT), vs, known)
    k = np.arange(n)
    t = k * DT

    # the discrete law e_k = (1 - k_F dt)^k F, and its continuous limit F (1 - exp(-k_F t))
    np.testing.assert_allclose(f_hat, F * (1.0 - (1.0 - K_F * DT) ** k)[:, None], atol=1e-9)
    np.testing.assert_allclose(f_hat, F * (1.0 - np.exp(-K_F * t))[:, None],
                               atol=0.005 * np.abs(F).max())
    error = F - f_hat
    np.testing.assert_allclose(error[1:200] / error[:199], 1.0 - K_F * DT, rtol=1e-6)
    i = round(3.0 / K_F / DT)  # t = 3 / k_F
    rate = -np.log(np.abs(error[i]) / np.abs(F)) / t[i]
    np.testing.assert_allclose(rate, K_F, rtol=0.02)
    assert np.all(np.abs(error[i]) <= 0.1 * np.abs(F))

    # the estimate has the sign of the perturbation, from the first tick on, and never overshoots
    assert np.all(np.sign(f_hat[1:]) == np.sign(F))
    assert np.all(np.abs(f_hat) <= np.abs(F))


def test_initial_momentum_leaves_no_transient():
    v0 = np.array([0.8, -0.5, 0.3])
    n = 100
    vs, known = point_mass_velocities(v0, n, lambda t: np.zeros(3))
    obs = MomentumObserver(M, K_F, DT)
    f_hat = run_observer(obs, vs, known)
    np.testing.assert_allclose(f_hat, 0.0, atol=1e-9)
    np.testing.assert_allclose(obs.initial_state(v0), M * v0)
    # the check can fail: starting from p_hat = 0 instead would report a spurious k_F m v0
    np.testing.assert_allclose(obs.estimate(np.zeros(3), v0), K_F * M * v0)
    assert np.abs(K_F * M * v0).min() > 100.0


def test_ramped_perturbation_is_tracked_with_the_expected_lag():
    r = np.array([40.0, -20.0, 10.0])  # F = r t [N]
    n = 600  # 12 / k_F
    vs, known = point_mass_velocities([0.0, 0.1, 0.0], n, lambda t: r * (t * DT + DT ** 2 / 2))
    f_hat = run_observer(MomentumObserver(M, K_F, DT), vs, known)
    lag = r * (np.arange(n) * DT)[:, None] - f_hat  # F(t_k) - F_hat_k
    # discrete steady lag r (1/k_F - dt/2), i.e. r / k_F to within r dt
    np.testing.assert_allclose(lag[-1], r * (1.0 / K_F - DT / 2), rtol=1e-4)
    np.testing.assert_allclose(lag[-1], r / K_F, atol=np.abs(r).max() * DT)
    # the lag builds up monotonically from zero
    assert np.all(np.diff(np.abs(lag[:, 0])) > -1e-9)


def test_gain_period_bound():
    F = np.array([10.0, -5.0, 2.0])
    assert error_factor(K_F, DT) == pytest.approx(1.0 - K_F * DT)
    # k_F dt = 1 (the bound) is dead-beat: exact after one tick
    dead_beat = MomentumObserver(M, 1.0 / DT, DT)
    vs, known = point_mass_velocities([0.1, 0.0, 0.0], 5, lambda t: F * DT)
    np.testing.assert_allclose(run_observer(dead_beat, vs, known)[1:], np.tile(F, (4, 1)), atol=1e-9)
    # beyond it the recursion oscillates (the error factor is negative) and is refused
    assert error_factor(1.5 / DT, DT) < 0.0
    with pytest.raises(ValueError, match="gain \\* dt"):
        MomentumObserver(M, MAX_GAIN_PERIOD / DT * 1.01, DT)


@pytest.mark.parametrize("mass, gain, dt, name", [
    (0.0, K_F, DT, "mass"), (-1.0, K_F, DT, "mass"), (float("nan"), K_F, DT, "mass"),
    (M, 0.0, DT, "gain"), (M, -3.0, DT, "gain"), (M, float("inf"), DT, "gain"),
    (M, K_F, 0.0, "dt"), (M, K_F, -1e-3, "dt"), (M, 1500.0, 1e-3, "gain \\* dt"),
])
def test_bad_observer_arguments_raise(mass, gain, dt, name):
    with pytest.raises(ValueError, match=name):
        check_observer_parameters(mass, gain, dt)
    with pytest.raises(ValueError, match=name):
        MomentumObserver(mass, gain, dt)


# ------------------------------------------------------------------------------------------------
# 2. Sign bookkeeping of the reference shift (47)-(49) and the force compensation

MASS, DZ, K_XI = 60.0, 0.9, 3.0
B = math.sqrt(DZ / 9.81)
X0 = np.array([0.05, 0.02, DZ])  # standing: VRP = DCM = CoM reference


def standing(t):
    return X0, X0


def lip_closed_loop(f_true, f_hat, refs, k_xi=K_XI, b=B):
    """``m xdd = F_contact + m g_vec + F_true`` with the compensated contact force and (24) on the
    shifted references; the state is ``(x, xdot)``."""

    def f(t, y):
        x, xd = y[:3], y[3:6]
        vrp_ref, dcm_ref = refs(t)
        vrp_s, dcm_s = shift_references(vrp_ref, dcm_ref, f_hat(t), MASS, b)
        v = dcm_tracking_law(vrp_s, dcm_s, x + b * xd, k_xi, b)
        f_contact = compensated_contact_force(x, v, f_hat(t), MASS, b)
        return np.r_[xd, (f_contact + MASS * G_VEC + f_true(t)) / MASS]

    return f


def dcm_of(ys, b=B):
    return ys[:, :3] + b * ys[:, 3:6]


@pytest.mark.parametrize("F", [[40.0, -25.0, 0.0], [30.0, 10.0, -50.0]])
def test_at_rest_the_robot_leans_against_the_force_and_the_cop_stays_planned(F):
    F = np.array(F)
    const = lambda t: F  # F_hat = F_true
    times, ys = rk4(lip_closed_loop(const, const, standing), np.r_[X0, np.zeros(3)], 0.0, 6.0, 6000)
    # the DCM error w.r.t. the shifted reference decays at K_xi from (b^2/m) F
    dcm_shifted = shift_reference(X0, F, MASS, B)
    np.testing.assert_allclose(dcm_shifted, X0 - B ** 2 / MASS * F)
    expected = B ** 2 / MASS * F * np.exp(-K_XI * times)[:, None]
    np.testing.assert_allclose(dcm_of(ys) - dcm_shifted, expected, atol=1e-9)

    # at rest the CoM sits (b^2/m) F away from the planned VRP, opposite to the force
    x, xd = ys[-1, :3], ys[-1, 3:]
    np.testing.assert_allclose(xd, 0.0, atol=1e-7)
    np.testing.assert_allclose(x - X0, -B ** 2 / MASS * F, atol=1e-8)

    # the contact force cancels gravity and the push; its line through the CoM meets the ground at
    # the planned eCMP (planned VRP - dz e_z): the CoP has not moved
    v = dcm_tracking_law(*shift_references(X0, X0, F, MASS, B), x + B * xd, K_XI, B)
    f_contact = compensated_contact_force(x, v, F, MASS, B)
    np.testing.assert_allclose(f_contact, -MASS * G_VEC - F, atol=1e-5)
    cop = x - x[2] / f_contact[2] * f_contact
    np.testing.assert_allclose(cop, X0 - [0.0, 0.0, DZ], atol=1e-8)
    # leaning against it: the CoM is behind the CoP along each horizontal push component
    assert np.all(np.sign((x - cop)[:2]) == -np.sign(F[:2]))


@pytest.mark.parametrize("fraction", [0.0, 0.4])
def test_without_a_full_estimate_the_dcm_error_persists(fraction):
    F = np.array([40.0, -25.0, 10.0])
    f_hat = fraction * F
    times, ys = rk4(lip_closed_loop(lambda t: F, lambda t: f_hat, standing),
                    np.r_[X0, np.zeros(3)], 0.0, 6.0, 6000)
    error = dcm_of(ys) - shift_reference(X0, f_hat, MASS, B)
    steady = B / (MASS * K_XI) * (F - f_hat)  # from -K_xi e + (b/m)(F - F_hat) = 0
    e0 = B ** 2 / MASS * f_hat  # starting upright at the unshifted reference
    expected = steady + (e0 - steady) * np.exp(-K_XI * times)[:, None]
    np.testing.assert_allclose(error, expected, atol=1e-9)
    assert np.linalg.norm(error[-1]) > 1e-3
    if fraction == 0.0:  # no observer: the robot is pushed along the force
        assert np.all(np.sign(ys[-1, :3] - X0) == np.sign(F))


def test_linear_dcm_error_dynamics_while_walking():
    plan = plan_walk(4, step_length=0.25)
    traj, b = plan.trajectory, plan.b
    k = np.array([2.0, 3.0, 4.0])
    F, f_hat = np.array([35.0, -20.0, 8.0]), np.array([10.0, 15.0, -5.0])
    refs = lambda t: (traj.vrp(t), traj.dcm(t))
    t0, e0 = 0.5, np.array([0.02, -0.01, 0.005])
    x_init = traj.dcm(t0)
    xd_init = (shift_reference(traj.dcm(t0), f_hat, MASS, b) + e0 - x_init) / b
    times, ys = rk4(lip_closed_loop(lambda t: F, lambda t: f_hat, refs, k, b),
                    np.r_[x_init, xd_init], t0, 3.5, 3000)
    error = dcm_of(ys, b) - shift_reference(traj.dcm(times), f_hat, MASS, b)
    steady = b / MASS * (F - f_hat) / k
    expected = steady + (e0 - steady) * np.exp(-k * (times - t0)[:, None])
    np.testing.assert_allclose(error, expected, atol=1e-6)
    assert np.abs(steady).min() > 1e-3  # the mismatch is visible


def test_moving_estimate_adds_the_shift_rate():
    """With ``F_hat(t) = F (1 - exp(-k_F t))`` the error obeys
    ``-K_xi e + (b/m)(F - F_hat) + (b^2/m) dF_hat/dt`` (integrated alongside)."""
    F, k_f = np.array([40.0, -25.0, 10.0]), 5.0
    f_hat = lambda t: F * (1.0 - math.exp(-k_f * t))
    f_hat_dot = lambda t: F * k_f * math.exp(-k_f * t)
    lip = lip_closed_loop(lambda t: F, f_hat, standing)

    def augmented(t, y):
        e_full, e_lin = y[6:9], y[9:12]
        return np.r_[lip(t, y[:6]),
                     -K_XI * e_full + B / MASS * (F - f_hat(t)) + B ** 2 / MASS * f_hat_dot(t),
                     -K_XI * e_lin + B / MASS * (F - f_hat(t))]

    times, ys = rk4(augmented, np.r_[X0, np.zeros(9)], 0.0, 8.0, 8000)
    measured = dcm_of(ys) - shift_reference(X0, np.array([f_hat(t) for t in times]), MASS, B)
    np.testing.assert_allclose(measured, ys[:, 6:9], atol=1e-9)
    assert np.abs(measured - ys[:, 9:12]).max() > 1e-3  # the shift-rate term matters
    np.testing.assert_allclose(ys[-1, :3], X0 - B ** 2 / MASS * F, atol=1e-5)  # leaning in the end


@pytest.mark.parametrize("with_observer", [True, False])
def test_discrete_observer_in_the_loop(with_observer):
    """1 kHz zero-order-hold loop: observer (45)-(46), shifted references, compensated contact
    force; the point mass is integrated exactly over each tick (constant acceleration)."""
    F = np.array([50.0, -30.0, 0.0])
    obs = MomentumObserver(MASS, 10.0, DT)
    x, xd = X0.copy(), np.zeros(3)
    p_hat = obs.initial_state(xd)
    for k in range(8000):
        push = F if k * DT >= 0.2 else np.zeros(3)
        f_hat = obs.estimate(p_hat, xd)  # (45)
        f_used = f_hat if with_observer else np.zeros(3)
        v = dcm_tracking_law(*shift_references(X0, X0, f_used, MASS, B), x + B * xd, K_XI, B)
        f_contact = compensated_contact_force(x, v, f_used, MASS, B)
        _, p_hat = obs.step(p_hat, xd, f_contact + MASS * G_VEC)  # (46), F_known = F_contact + m g
        a = (f_contact + MASS * G_VEC + push) / MASS
        x, xd = x + xd * DT + a * DT ** 2 / 2, xd + a * DT
    np.testing.assert_allclose(xd, 0.0, atol=1e-6)
    cop = x - x[2] / f_contact[2] * f_contact
    if with_observer:
        np.testing.assert_allclose(f_hat, F, atol=1e-6)
        np.testing.assert_allclose(x, X0 - B ** 2 / MASS * F, atol=1e-6)
        np.testing.assert_allclose(cop, X0 - [0.0, 0.0, DZ], atol=1e-6)
    else:
        np.testing.assert_allclose(x, X0 + B / (MASS * K_XI) * F, atol=1e-6)
        assert (x - X0)[0] > 0.0  # pushed along the force, not leaning against it


# ------------------------------------------------------------------------------------------------
# 3. The Drake system


@pytest.fixture(scope="module")
def drake():
    pytest.importorskip("pydrake")
    from pydrake.systems.analysis import Simulator
    from pydrake.systems.framework import DiagramBuilder, LeafSystem

    from dcm_drake import DisturbanceObserver

    return Simulator, DiagramBuilder, LeafSystem, DisturbanceObserver


def test_system_matches_the_pure_recursion(drake):
    Simulator, _, _, DisturbanceObserver = drake
    F = np.array([30.0, -12.0, 6.0])
    n = 200
    vs, known = point_mass_velocities([0.4, -0.1, 0.05], n, lambda t: F * DT)
    expected = run_observer(MomentumObserver(M, K_F, DT), vs, known)

    obs = DisturbanceObserver(M, K_F, DT)
    assert not obs.HasAnyDirectFeedthrough()
    sim = Simulator(obs)
    ctx = sim.get_mutable_context()
    vel_port, known_port = obs.GetInputPort("com_velocity"), obs.GetInputPort("known_force")
    out = obs.GetOutputPort("perturbation_force")
    vel_port.FixValue(ctx, vs[0])
    known_port.FixValue(ctx, np.full(3, np.nan))  # not read at the first tick
    sim.Initialize()
    np.testing.assert_allclose(obs.momentum_estimate(ctx), M * vs[0])
    got = []
    for k in range(n):
        # at tick t_k: the velocity then, and the known force over the elapsed tick [t_k-1, t_k)
        vel_port.FixValue(ctx, vs[k])
        if k > 0:
            known_port.FixValue(ctx, known[k - 1])
        sim.AdvanceTo((k + 0.5) * DT)
        got.append(out.Eval(ctx).copy())
    got = np.array(got)
    np.testing.assert_allclose(got, expected, rtol=0.0, atol=1e-12)
    i = round(3.0 / K_F / DT)
    assert np.all(np.abs(got[i] - F) <= 0.1 * np.abs(F))


def test_system_in_a_diagram_with_a_point_mass(drake):
    """Zero-order-hold known force from another periodic system, a continuous point mass under a
    ramped push: the observer's timing convention reproduces the pure recursion."""
    Simulator, DiagramBuilder, LeafSystem, DisturbanceObserver = drake
    F0, r = np.array([20.0, -10.0, 5.0]), np.array([30.0, 15.0, -10.0])
    push = lambda t: F0 + r * t
    v0 = np.array([0.2, -0.3, 0.1])

    class ZohForce(LeafSystem):
        def __init__(self):
            super().__init__()
            index = self.DeclareDiscreteState(3)
            self.DeclareStateOutputPort("force", index)
            self.DeclareInitializationDiscreteUpdateEvent(self._update)
            self.DeclarePeriodicDiscreteUpdateEvent(DT, 0.0, self._update)

        def _update(self, context, state):
            state.get_mutable_vector(0).SetFromVector(known_force(context.get_time()))

    class PointMass(LeafSystem):
        def __init__(self):
            super().__init__()
            self.DeclareContinuousState(3)
            self._force = self.DeclareVectorInputPort("force", 3)
            self.DeclareVectorOutputPort(
                "velocity", 3,
                lambda context, out: out.SetFromVector(
                    context.get_continuous_state_vector().CopyToVector()),
                {self.xc_ticket()})

        def DoCalcTimeDerivatives(self, context, derivatives):
            a = (self._force.Eval(context) + push(context.get_time())) / M
            derivatives.get_mutable_vector().SetFromVector(a)

    builder = DiagramBuilder()
    zoh, mass = builder.AddSystem(ZohForce()), builder.AddSystem(PointMass())
    obs = builder.AddSystem(DisturbanceObserver(M, K_F, DT))
    builder.Connect(zoh.get_output_port(0), mass.get_input_port(0))
    builder.Connect(zoh.get_output_port(0), obs.GetInputPort("known_force"))
    builder.Connect(mass.get_output_port(0), obs.GetInputPort("com_velocity"))
    diagram = builder.Build()
    sim = Simulator(diagram)
    ctx = sim.get_mutable_context()
    mass.GetMyMutableContextFromRoot(ctx).SetContinuousState(v0)
    sim.Initialize()
    n = 200
    got = []
    for k in range(n):
        sim.AdvanceTo((k + 0.5) * DT)
        obs_context = obs.GetMyContextFromRoot(ctx)
        got.append(obs.GetOutputPort("perturbation_force").Eval(obs_context).copy())

    impulse = lambda t: F0 * DT + r * (t * DT + DT ** 2 / 2)
    vs, known = point_mass_velocities(v0, n, impulse)
    expected = run_observer(MomentumObserver(M, K_F, DT), vs, known)
    np.testing.assert_allclose(np.array(got), expected, rtol=0.0, atol=1e-9)
    i = round(3.0 / K_F / DT)
    assert np.all(np.abs(got[i] - push(i * DT)) <= 0.1 * np.abs(push(i * DT)))


def test_system_initialises_from_the_first_momentum(drake):
    Simulator, _, _, DisturbanceObserver = drake
    v0 = np.array([0.5, -0.3, 0.2])
    obs = DisturbanceObserver(M, K_F, DT)
    sim = Simulator(obs)
    ctx = sim.get_mutable_context()
    obs.GetInputPort("com_velocity").FixValue(ctx, v0)
    obs.GetInputPort("known_force").FixValue(ctx, np.zeros(3))  # coasting: no force, no push
    out = obs.GetOutputPort("perturbation_force")
    sim.Initialize()
    np.testing.assert_allclose(obs.momentum_estimate(ctx), M * v0)
    for t in (0.0005, 0.0105, 0.2005):
        sim.AdvanceTo(t)
        np.testing.assert_allclose(out.Eval(ctx), 0.0, atol=1e-12)
        np.testing.assert_allclose(obs.momentum_estimate(ctx), M * v0, atol=1e-12)

    # with the initialization events suppressed, the first periodic tick initialises
    from pydrake.systems.analysis import InitializeParams

    sim2 = Simulator(obs)
    ctx2 = sim2.get_mutable_context()
    obs.GetInputPort("com_velocity").FixValue(ctx2, v0)
    obs.GetInputPort("known_force").FixValue(ctx2, np.zeros(3))
    ctx2.SetTime(0.0103)  # starting between ticks: the first tick (t = 0.011) initialises
    sim2.Initialize(InitializeParams(suppress_initialization_events=True))
    np.testing.assert_allclose(obs.momentum_estimate(ctx2), 0.0)  # not initialised yet
    sim2.AdvanceTo(0.0505)
    np.testing.assert_allclose(out.Eval(ctx2), 0.0, atol=1e-12)
    np.testing.assert_allclose(obs.momentum_estimate(ctx2), M * v0, atol=1e-12)


@pytest.mark.parametrize("args, name", [
    ((0.0, K_F), "mass"), ((-2.0, K_F), "mass"), ((float("nan"), K_F), "mass"),
    ((M, 0.0), "gain"), ((M, -1.0), "gain"),
    ((M, K_F, 0.0), "period"), ((M, K_F, -1e-3), "period"),
    ((M, 1500.0, 1e-3), "gain \\* dt"), ((M, 20.0, 0.1), "gain \\* dt"),
])
def test_system_bad_arguments_raise(drake, args, name):
    DisturbanceObserver = drake[-1]
    with pytest.raises(ValueError, match=name):
        DisturbanceObserver(*args)


def test_system_ports(drake):
    obs = drake[-1](M, K_F)
    assert obs.period == DT and obs.mass == M and obs.gain == K_F
    for port in ("com_velocity", "known_force"):
        assert obs.GetInputPort(port).size() == 3
    assert obs.GetOutputPort("perturbation_force").size() == 3
