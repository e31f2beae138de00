"""Multi-step VRP/DCM preview with terminal constraint, in closed form.

Paper section II-C, eqs. (11)-(23); plus the closed-form CoM reference (beyond the paper). Pure numpy.

``n_wp`` VRP waypoints are joined by ``n_phi = n_wp - 1`` transition phases (11)-(12). The DCM
comes to rest on the last waypoint (terminal constraint (17)) and each phase ends where the next
one starts (backward iteration (18)). :class:`DcmTrajectory` runs that recursion once, in O(n_phi),
and then evaluates VRP, DCM and CoM at any time from per-phase coefficients. The linear maps of
(20)-(23) from the stacked waypoints ``v_wp`` (``[v1x, v1y, v1z, v2x, ...]``) to the DCM are exposed
for step adjustment (paper section III).

Time ``t`` is global (0 at the start of the first phase). Outside ``[0, duration]`` every reference
is held constant with zero derivatives: exact after the end (the DCM rests on the last waypoint),
and exact before the start when the DCM starts at rest on the first waypoint (design choice D2).
"""

from __future__ import annotations

import bisect
import functools
import itertools
import math
from typing import NamedTuple

import numpy as np

from dcm_drake._array_table import ArrayTable
from dcm_drake.method import kernels
from dcm_drake.method.interpolation import (
    PhasePolynomials,
    phase_polynomials,
    polyval,
)

_I3 = np.eye(3)


def check_waypoints_and_durations(vrp_waypoints, durations) -> tuple[np.ndarray, np.ndarray]:
    """Validates a VRP waypoint array (n_wp, 3) and phase durations (n_wp - 1,); returns copies."""
    waypoints = np.array(vrp_waypoints, dtype=float)
    durations = np.array(durations, dtype=float)
    if waypoints.ndim != 2 or waypoints.shape[1] != 3:
        raise ValueError(f"vrp_waypoints must have shape (n_wp, 3), got {waypoints.shape}")
    if waypoints.shape[0] < 2:
        raise ValueError(
            f"an empty plan: vrp_waypoints needs at least 2 waypoints, got {waypoints.shape[0]}"
        )
    if not np.isfinite(waypoints).all():
        bad = np.argwhere(~np.isfinite(waypoints))[0]
        raise ValueError(f"vrp_waypoints must be finite; waypoint {bad[0]} is {waypoints[bad[0]]}")
    if durations.shape != (waypoints.shape[0] - 1,):
        raise ValueError(
            f"durations must have shape (n_wp - 1,) = ({waypoints.shape[0] - 1},) for "
            f"{waypoints.shape[0]} waypoints, got {durations.shape}"
        )
    if not (np.isfinite(durations) & (durations > 0.0)).all():
        bad = int(np.argmax(~(np.isfinite(durations) & (durations > 0.0))))
        raise ValueError(f"durations must be finite and positive; phase {bad} lasts {durations[bad]}")
    return waypoints, durations


def boundary_dcm_maps(durations, b, order, poly=None) -> tuple[np.ndarray, np.ndarray]:
    """Scalar (n_phi, n_wp) maps from the waypoints to the phase start and end DCMs.

    Every 3x3 block of ``A_xi0`` (20) and ``A_xiT`` (21) is a multiple of the identity, so
    ``A_xi0 = kron(start, I3)`` and ``A_xiT = kron(end, I3)``; they depend on the timing only.
    ``poly``: ``phase_polynomials(order, durations, b)``, if computed already.
    """
    durations = np.asarray(durations, dtype=float)
    poly = phase_polynomials(order, durations, b) if poly is None else poly
    n_phi = durations.size
    start = dcm_start_rows(poly, np.concatenate(([0.0], np.cumsum(durations))), b, n_phi)
    end = np.vstack([start[1:], np.eye(1, n_phi + 1, n_phi)])  # (18), and (17) for the last phase
    return start, end


def backward_iteration(poly: PhasePolynomials, waypoints: np.ndarray, first_phase: int = 0, kinds=None) -> np.ndarray:
    """Phase start DCMs ``xi_0,phi`` for phases ``first_phase .. n_phi``, by the O(n_phi) recursion.

    Terminal constraint (17) ``xi_T,n_phi = v_wp,n_wp``; backward iteration (18)
    ``xi_T,phi = xi_0,phi+1``; (10) at ``t = 0`` (15): ``xi_0,phi = a_phi + gamma0_phi xi_T,phi``
    with ``a_phi = alpha0_phi v_wp,phi + beta0_phi v_wp,phi+1``. Returns (n_phi - first_phase, 3).
    ``kinds[phi]`` (an int array): the row of ``poly`` that holds phase phi's weights (default: phi).
    """
    waypoints = np.asarray(waypoints, dtype=float)
    weights = phase_weight_rows(poly, kinds)
    return _start_dcms_of(waypoints[first_phase:], weights[first_phase : waypoints.shape[0] - 1])


def start_dcms(poly: PhasePolynomials, waypoints: np.ndarray, first_phase: int = 0, kinds=None) -> list:
    """:func:`backward_iteration` as a flat list ``[x, y, z, x, y, z, ...]`` of Python floats."""
    return backward_iteration(poly, waypoints, first_phase, kinds).ravel().tolist()


def phase_weight_rows(poly: PhasePolynomials, kinds=None) -> np.ndarray:
    """(n_phi, 3): the weights ``(alpha0, beta0, gamma0)`` of (15) of each phase, phase phi's from row
    ``kinds[phi]`` of ``poly`` (default: row phi)."""
    rows = np.stack((poly.alpha0, poly.beta0, poly.gamma0), axis=1)
    return rows if kinds is None else rows[kinds]


def phase_weight_triples(poly: PhasePolynomials, kind_list) -> list:
    """``[(alpha0, beta0, gamma0), ...]``: the weights of (15) of each phase, phase j's in row
    ``kind_list[j]`` of ``poly``, as Python floats."""
    alpha0, beta0, gamma0 = poly.alpha0.tolist(), poly.beta0.tolist(), poly.gamma0.tolist()
    return [(alpha0[kind], beta0[kind], gamma0[kind]) for kind in kind_list]


def start_dcms_flat(flat: list, weights) -> list:
    """:func:`start_dcms` from the waypoints as a flat list ``[x, y, z, x, ...]`` of Python floats,
    with the weights of their phases (:func:`phase_weight_triples` or :func:`phase_weight_rows`)."""
    waypoints = np.asarray(flat, dtype=float).reshape(-1, 3)
    weights = np.asarray(weights, dtype=float).reshape(-1, 3)
    n_phi = waypoints.shape[0] - 1
    if n_phi < 1:
        return []
    return _start_dcms_of(waypoints, weights[weights.shape[0] - n_phi :]).ravel().tolist()  # (its phases': the last)


def _start_dcms_of(waypoints: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """The (n_wp - 1, 3) phase start DCMs through ``waypoints`` (n_wp, 3), phase phi's weights of
    (15) in row phi of ``weights``, by the compiled backward iteration (15), (17), (18)."""
    starts = np.empty((max(waypoints.shape[0] - 1, 0), 3))
    if waypoints.shape[1:] != (3,) or weights.shape != starts.shape:  # (the kernel reads without bounds checks)
        raise ValueError(f"(n_wp, 3) waypoints, (n_wp - 1, 3) weights expected, got {waypoints.shape}, {weights.shape}")
    if starts.shape[0]:
        kernels.backward_iteration(waypoints, weights, starts)
    return starts


def dcm_start_rows(poly, phase_starts, b, n_rows) -> np.ndarray:
    """The first ``n_rows`` rows of the scalar start map (see :func:`boundary_dcm_maps`).

    Unrolling the backward iteration (15), (17), (18), the products of ``gamma0 = e^(-T/b)``
    telescope: ``xi_0,phi = sum_(k >= phi) e^(-(t_k - t_phi)/b) (alpha0_k v_k + beta0_k v_k+1)
    + e^(-(t_end - t_phi)/b) v_n_wp``. One row costs O(n_phi).
    """
    n_phi = phase_starts.size - 1
    lag = phase_starts[None, :] - phase_starts[:n_rows, None]  # t_k - t_phi, (n_rows, n_phi + 1)
    decay = np.exp(-np.maximum(lag, 0.0) / b) * (lag >= 0.0)  # lag <= 0 is exact 0 for k < phi
    rows = np.zeros((n_rows, n_phi + 1))
    rows[:, :-1] = decay[:, :-1] * poly.alpha0  # alpha0_k v_k
    rows[:, 1:] += decay[:, :-1] * poly.beta0  # beta0_k v_k+1
    rows[:, -1] += decay[:, -1]  # terminal constraint (17)
    return rows


class PhaseTable(NamedTuple):
    """A timing's per-phase constants, in the forms the backward iteration and evaluation at one
    time read: Python floats and lists (single entries of numpy arrays are slow to read), each
    phase's polynomials in row ``kinds[phi]`` of ``poly`` (a walk has a few distinct durations).
    Built once per timing; read-only (the arrays are flagged so, the lists are never written).

    Attributes:
        poly: the :func:`phase_polynomials` of the distinct durations; kinds, kind_list: its row
            per phase; durations, duration_list: the phase durations; starts: the n_phi + 1 phase
            start times, ending with the duration; polynomials: ``poly.polynomials`` as lists (7,
            rows, coefficients); sigma_end, gamma0: those of ``poly`` as lists; weights: the
            :func:`phase_weight_rows` of the phases, (n_phi, 3); sigma_end_column: ``poly.sigma_end``
            per phase, (n_phi, 1).
    """

    poly: PhasePolynomials
    kinds: np.ndarray
    kind_list: list
    durations: np.ndarray
    duration_list: list
    starts: list
    polynomials: list
    sigma_end: list
    gamma0: list
    weights: np.ndarray
    sigma_end_column: np.ndarray

    @classmethod
    def of(cls, poly: PhasePolynomials, durations, kinds=None) -> "PhaseTable":
        """The table of phases with these (valid) ``durations``, phase phi in row ``kinds[phi]`` of
        ``poly`` (default: row phi)."""
        durations = np.asarray(durations, dtype=float)
        kinds = np.arange(durations.size) if kinds is None else np.asarray(kinds, dtype=np.intp)
        duration_list, kind_list = durations.tolist(), kinds.tolist()
        return cls(
            poly, kinds, kind_list, durations, duration_list,
            list(itertools.accumulate(duration_list, initial=0.0)), poly.polynomials.tolist(),
            poly.sigma_end.tolist(), poly.gamma0.tolist(), phase_weight_rows(poly, kinds),
            poly.sigma_end[kinds][:, None],
        )

    def start_dcms(self, flat: list, first_phase: int = 0) -> list:
        """:func:`start_dcms` for phases ``first_phase ..`` from the waypoints ``first_phase ..`` as
        a flat list of Python floats."""
        return start_dcms_flat(flat, self.weights[first_phase:])


class Instant(NamedTuple):
    """One time of a :class:`DcmTrajectory`, looked up (:meth:`DcmTrajectory.instant`): phase
    ``phi``, local time ``tl``, whether held outside the plan, whether after its end (then at rest
    on the last waypoint, and the weights are not used), ``sigma(tl)`` and the weights
    ``(alpha, beta, gamma)`` of (10)."""

    phi: int
    tl: float
    held: bool
    after_end: bool
    sigma: float
    alpha: float
    beta: float
    gamma: float


def _elementwise(method):
    """Lets a method of a scalar time also take an array of times, stacking the results."""

    @functools.wraps(method)
    def wrapper(self, t, *args, **kwargs):
        if isinstance(t, (float, int)) or np.ndim(t) == 0:  # the fast path first: np.ndim costs ~2 us
            return method(self, t, *args, **kwargs)
        return np.array([method(self, ti, *args, **kwargs) for ti in np.asarray(t, dtype=float)])

    return wrapper


class DcmTrajectory:
    """VRP, DCM and CoM references through VRP waypoints, with the terminal constraint (17).

    Args:
        vrp_waypoints: (n_wp, 3) VRP waypoints in world coordinates [m], n_wp >= 2.
        durations: (n_wp - 1,) phase durations [s], each > 0.
        b: DCM time constant ``sqrt(dz_vrp / g)`` [s], > 0.
        order: VRP interpolation polynomial order of Table I: 0, 1, 3 or 5.

    The DCM obeys ``xi_dot = (xi - v) / b`` (3) exactly and ends at rest on the last waypoint;
    D1-D3 are *not* imposed here (see :func:`dcm_drake.method.transitions.solve_boundary_waypoints`).
    """

    def __init__(self, vrp_waypoints, durations, b, order=5):
        self._setup_per_phase(*check_waypoints_and_durations(vrp_waypoints, durations), b, order)

    @classmethod
    def _with_durations(cls, trajectory: "DcmTrajectory", durations: np.ndarray) -> "DcmTrajectory":
        """The constructor on ``trajectory``'s waypoints (shared, not copied) and new ``durations``,
        a valid float array not to be written to afterwards (step-timing adaptation re-plans online:
        no checks and no copies)."""
        new = cls.__new__(cls)
        new._setup_per_phase(trajectory._waypoints, durations, trajectory.b, trajectory.order)
        return new

    def _setup_per_phase(self, waypoints, durations, b, order):
        """:meth:`_setup` with the polynomials of each phase (what the constructor computes)."""
        self._setup(waypoints, PhaseTable.of(phase_polynomials(order, durations, b), durations))
        self._own_poly = self._table.poly  # one row per phase, exactly what boundary_maps computes

    @classmethod
    def from_checked(
        cls, vrp_waypoints, durations, poly: PhasePolynomials, dcm_phase_start=None, kinds=None
    ) -> "DcmTrajectory":
        """Like the constructor, for inputs already validated by :func:`check_waypoints_and_durations`,
        the timing's already computed ``phase_polynomials`` and, if known, the phase start DCMs of
        the :func:`backward_iteration` (the planning layer's fast path). ``kinds[phi]`` (an int
        array) is the row of ``poly`` for phase phi: a walk has a few distinct phase durations only,
        so ``poly`` may hold just those (default: one row per phase)."""
        return cls.from_table(vrp_waypoints, PhaseTable.of(poly, durations, kinds), dcm_phase_start)

    @classmethod
    def from_table(cls, vrp_waypoints, table: PhaseTable, dcm_phase_start=None) -> "DcmTrajectory":
        """:meth:`from_checked` for a timing's :class:`PhaseTable`, kept (a planner reuses one per
        timing); ``vrp_waypoints`` and ``dcm_phase_start`` must not be written to afterwards."""
        trajectory = cls.__new__(cls)
        trajectory._setup(vrp_waypoints, table, dcm_phase_start)
        return trajectory

    def _setup(self, waypoints, table: PhaseTable, dcm_phase_start=None):
        poly, self._table, self._own_poly = table.poly, table, None
        self._waypoints, self._durations = waypoints, table.durations
        self.b, self.order = poly.b, poly.order
        self.n_waypoints = self._waypoints.shape[0]
        self.n_phases = self.n_waypoints - 1
        # Python floats and lists where one-time evaluation reads single entries (numpy scalars are slow).
        self._duration_list, self._kind = table.duration_list, table.kind_list
        self._start_list, self.duration = table.starts[:-1], table.starts[-1]  # the n_phi phase start times
        (self._f, self._f_dot, self._f_ddot, self._sigma, self._sigma_dot, self._rho, self._rho_dot) = table.polynomials
        self._sigma_end, self._decay = table.sigma_end, table.gamma0  # gamma_phi(0) = e^(-T/b)
        self._build_phases(table, dcm_phase_start)
        self._com_cache: tuple[bytes, np.ndarray] | None = None

    # ----------------------------------------------------------------------------- construction
    def _build_phases(self, table: PhaseTable, dcm_phase_start):
        """Per-phase coefficients and the O(n_phi) backward iteration (15), (17), (18).

        The polynomials depend on a phase's duration only, so they are kept once per row of
        ``table.poly`` and phase phi reads row ``self._kind[phi]``.
        """
        wp = self._waypoints
        if dcm_phase_start is None:
            dcm_phase_start = _start_dcms_of(wp, table.weights)
        elif dcm_phase_start.shape != (self.n_phases, 3):  # (the kernel below reads without bounds checks)
            raise ValueError(f"dcm_phase_start must have shape ({self.n_phases}, 3), got {dcm_phase_start.shape}")
        # xi(t) = v0 + sigma(t) dv + e^((t-T)/b) c, c = xi_T - v0 - sigma_T dv: the homogeneous part;
        # dv, xi_T (18), (17) and c computed by one compiled loop, into one array.
        coefficients = np.empty((3, self.n_phases, 3))
        kernels.phase_coefficients(wp, dcm_phase_start, table.sigma_end_column, coefficients)
        for array in (dcm_phase_start, coefficients):
            array.setflags(write=False)
        self.dcm_phase_start, self._v0 = dcm_phase_start, wp[:-1]
        self._dv, self.dcm_phase_end, self._c = coefficients  # (views of its rows, read-only)

    def _weights(self, phi, t, sigma_t=None) -> tuple[float, float, float]:
        """``(alpha, beta, gamma)`` of (10) for phase ``phi`` at local time ``t`` (``sigma_t``:
        ``sigma(t)``, if the caller has it already)."""
        kind = self._kind[phi]
        sigma_t = polyval(self._sigma[kind], t) if sigma_t is None else sigma_t
        sigma_end = self._sigma_end[kind]
        gamma = math.exp((t - self._duration_list[phi]) / self.b)
        alpha = 1.0 - sigma_t - gamma * (1.0 - sigma_end)
        beta = sigma_t - gamma * sigma_end
        return alpha, beta, gamma

    # ----------------------------------------------------------------------------- plan data
    @property
    def vrp_waypoints(self) -> np.ndarray:
        """(n_wp, 3) VRP waypoints [m] (a copy)."""
        return self._waypoints.copy()

    @property
    def durations(self) -> np.ndarray:
        """(n_phi,) phase durations [s] (a copy)."""
        return self._durations.copy()

    @property
    def phase_start_times(self) -> np.ndarray:
        """(n_phi + 1,) global times at which each phase starts, ending with ``duration`` [s]."""
        return np.array(self._phase_start_list())

    def _phase_start_list(self) -> list:
        """:attr:`phase_start_times` as a list of Python floats (for the contact schedule)."""
        return [*self._start_list, self.duration]

    def locate(self, t) -> tuple[int, float, bool]:
        """``(phase index, local time, held)`` at global time ``t``; ``held`` outside [0, duration]."""
        t = float(t)
        if t != t:
            raise ValueError("time t is NaN")
        if t <= 0.0:
            return 0, 0.0, t < 0.0
        if t >= self.duration:
            return self.n_phases - 1, self._duration_list[-1], t > self.duration
        phi = bisect.bisect_right(self._start_list, t) - 1
        return phi, t - self._start_list[phi], False

    def piece(self, t) -> int:
        """The piece of the time axis ``t`` lies in: 0 before the start, ``1 + phi`` in phase phi
        (its start included, as :meth:`locate` finds it), ``n_phases + 1`` after the end."""
        phi, _, held = self.locate(t)
        return (0 if t < 0.0 else self.n_phases + 1) if held else 1 + phi

    @property
    def piece_spans(self) -> list:
        """Per :meth:`piece`, its ``(start, end)`` times [s] (``-inf`` and ``inf`` for the open ends)."""
        starts = self._phase_start_list()
        return [(-math.inf, 0.0), *zip(starts[:-1], starts[1:]), (starts[-1], math.inf)]

    @functools.cached_property
    def pieces_at_rest(self) -> tuple:
        """Per :meth:`piece`, whether every reference :meth:`references_into` gives (with the default
        CoM) is the same, bit for bit, at every time in it: before the start and after the end (the
        CoM then on the last waypoint) the references are held; in a phase, when its ``dv``, ``c``
        and CoM constant are exact positive zeros and its ``v0`` has no negative zero, so that (5),
        (10) and the CoM's closed form add only zeros of one sign to constants. (What a planner
        need not rewrite through such a piece.) Checked by evaluating each piece at rest at a few
        times."""
        K, n = self._default_com_constants, self.n_phases

        def zeros(*arrays):
            return all(np.all((a == 0.0) & ~np.signbit(a)) for a in arrays)

        at_rest = [True]
        for phi in range(n):
            at_rest.append(zeros(self._dv[phi], self._c[phi], K[phi]) and not np.any(np.signbit(self._v0[phi])
                                                                                     & (self._v0[phi] == 0.0)))
        at_rest.append(bool(np.array_equal(K[n], self._waypoints[-1])))
        for piece, (start, end) in enumerate(self.piece_spans):
            if math.isinf(start) or math.isinf(end):  # (a second of the open ends)
                start, end = (end - 1.0, end) if math.isinf(start) else (start, start + 1.0)
            if at_rest[piece]:
                times = [start + f * (end - start) for f in (0.001, 0.25, 0.5, 0.999)]
                if piece >= 1 and piece <= n:
                    times.append(start)
                values = {self.references_into(t, np.empty((5, 3))).tobytes() for t in times}
                at_rest[piece] = len(values) == 1
        return tuple(at_rest)

    # ----------------------------------------------------------------------------- evaluation
    @_elementwise
    def vrp(self, t) -> np.ndarray:
        """VRP reference (5) [m]."""
        phi, tl, held = self.locate(t)
        if held and t > 0.0:
            return self._waypoints[-1].copy()
        return self._v0[phi] + polyval(self._f[self._kind[phi]], tl) * self._dv[phi]

    @_elementwise
    def vrp_dot(self, t) -> np.ndarray:
        """VRP reference velocity [m/s]."""
        phi, tl, held = self.locate(t)
        return (0.0 if held else polyval(self._f_dot[self._kind[phi]], tl)) * self._dv[phi]

    @_elementwise
    def vrp_ddot(self, t) -> np.ndarray:
        """VRP reference acceleration [m/s^2]."""
        phi, tl, held = self.locate(t)
        return (0.0 if held else polyval(self._f_ddot[self._kind[phi]], tl)) * self._dv[phi]

    @_elementwise
    def dcm(self, t) -> np.ndarray:
        """DCM reference (10) [m]."""
        phi, tl, held = self.locate(t)
        if held and t > 0.0:
            return self._waypoints[-1].copy()
        gamma = math.exp((tl - self._duration_list[phi]) / self.b)
        return self._v0[phi] + polyval(self._sigma[self._kind[phi]], tl) * self._dv[phi] + gamma * self._c[phi]

    @_elementwise
    def dcm_dot(self, t) -> np.ndarray:
        """DCM reference velocity [m/s] (the time derivative of (10))."""
        phi, tl, held = self.locate(t)
        if held:
            return np.zeros(3)
        gamma = math.exp((tl - self._duration_list[phi]) / self.b)
        return polyval(self._sigma_dot[self._kind[phi]], tl) * self._dv[phi] + (gamma / self.b) * self._c[phi]

    def evaluate(self, t) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(vrp, dcm, dcm_dot)`` at one time: the three calls a 1 kHz control loop makes, sharing
        one phase lookup (the same values as :meth:`vrp`, :meth:`dcm`, :meth:`dcm_dot`)."""
        vrp, dcm, dcm_dot = self.references_into(t, np.empty((5, 3)), with_com=False)[:3]
        return vrp, dcm, dcm_dot

    def evaluate_floats(self, t) -> tuple[list, list, list]:
        """:meth:`evaluate` as lists of Python floats (for callers that go on on floats)."""
        vrp, dcm, dcm_dot = self.references_into(t, np.empty((5, 3)), with_com=False)[:3].tolist()
        return vrp, dcm, dcm_dot

    def references_into(self, t, out: np.ndarray, com0=None, with_com: bool = True) -> np.ndarray:
        """``out`` (5, 3) filled with the references at time ``t``: VRP (5), DCM (10), DCM rate,
        and (``with_com``) the CoM and its velocity (:meth:`com_and_velocity`) -- what a 1 kHz
        planner reads, by one compiled call (``kernels.references_at``; the numpy methods give the
        same values)."""
        t = float(t)
        if t != t:
            raise ValueError("time t is NaN")
        K = self._com_phase_constants(com0) if with_com else self._v0  # (K is not read without the CoM)
        kernels.references_at_table(t, self.evaluation_table.rows, K, self.b, with_com, out)
        return out

    @functools.cached_property
    def _starts(self) -> np.ndarray:
        """The phase start times and, last, the duration, as an array (for the compiled evaluation)."""
        starts = np.array(self._table.starts)
        starts.setflags(write=False)
        return starts

    @functools.cached_property
    def _phase_lists(self) -> tuple[list, list, list, list]:
        """Each phase's ``v0``, ``dv`` and ``c`` (see :meth:`_build_phases`), and the last waypoint,
        as lists of floats, made at the first evaluation on floats."""
        return self._v0.tolist(), self._dv.tolist(), self._c.tolist(), self._waypoints[-1].tolist()

    # ----------------------------------------------------------------------------- CoM (closed form)
    def _com_phase_constants(self, com0) -> np.ndarray:
        """Per-phase constants ``K`` of the CoM solution, propagated from ``com0`` through the phases.

        In a phase, ``x(t) = v0 + rho(t) dv + (c/2) e^((t-T)/b) + K e^(-t/b)`` solves
        ``xdot = -(x - xi)/b`` (2) exactly for the DCM (10): ``rho = sum_j (-b)^j sigma^(j)`` answers
        the polynomial part, ``c/2`` the exponential part; ``K`` matches the phase's start CoM.
        """
        if com0 is None:  # the common case (a 1 kHz loop): computed once
            return self._default_com_constants
        return self._com_constants_from(com0)

    @functools.cached_property
    def _default_com_constants(self) -> np.ndarray:
        return self._com_constants_from(self.dcm_phase_start[0])

    def _com_constants_from(self, com0) -> np.ndarray:
        """:meth:`_com_constants` of a caller's ``com0``, checked; the last one's kept."""
        com0 = np.asarray(com0, dtype=float)
        if com0.shape != (3,) or not np.all(np.isfinite(com0)):
            raise ValueError(f"com0 must be a finite 3-vector, got {com0!r}")
        key = com0.tobytes()
        if self._com_cache is None or self._com_cache[0] != key:
            self._com_cache = (key, self._com_constants(com0))
        return self._com_cache[1]

    def _com_constants(self, com0: np.ndarray) -> np.ndarray:
        """(n_phi + 1, 3): ``K`` of each phase (see :meth:`_com_phase_constants`), and last the CoM
        at the end of the plan, by a compiled loop over the phases."""
        K, poly, table = np.empty((self.n_phases + 1, 3)), self._table.poly, self._table
        kernels.com_phase_constants(com0, self._v0, self._dv, self._c, poly.rho, poly.gamma0, table.kinds,
                                    table.durations, K)
        return K

    @_elementwise
    def com(self, t, com0=None) -> np.ndarray:
        """CoM reference [m], the exact solution of (2) from ``com0`` (default: the DCM start, at rest)."""
        return self.com_and_velocity(t, com0)[0]

    @_elementwise
    def com_dot(self, t, com0=None) -> np.ndarray:
        """CoM reference velocity [m/s]."""
        return self.com_and_velocity(t, com0)[1]

    def com_and_velocity(self, t: float, com0=None) -> tuple[np.ndarray, np.ndarray]:
        """``(com(t), com_dot(t))`` at one time, computed together."""
        com, com_dot = self.com_and_velocity_floats(t, com0)
        return np.array(com), np.array(com_dot)

    def com_and_velocity_floats(self, t: float, com0=None) -> tuple[list, list]:
        """:meth:`com_and_velocity` as lists of Python floats (see :meth:`evaluate_floats`)."""
        com, com_dot = self.references_into(t, np.empty((5, 3)), com0)[3:].tolist()
        return com, com_dot

    # ----------------------------------------------------------------------------- matrices (20)-(23)
    @functools.cached_property
    def boundary_maps(self) -> tuple[np.ndarray, np.ndarray]:
        """Scalar (n_phi, n_wp) maps to the phase start and end DCMs: ``A_xi0 = kron(start, I3)``,
        ``A_xiT = kron(end, I3)`` (see :func:`boundary_dcm_maps`)."""
        # (From the polynomials of every phase, computed anew unless the constructor did: those of a
        # table of distinct durations may differ in the last bit, and A_xi0 is the same for both.)
        return boundary_dcm_maps(self._durations, self.b, self.order, self._own_poly)

    @functools.cached_property
    def A_xi0(self) -> np.ndarray:
        """(3 n_phi, 3 n_wp) map from stacked waypoints to the phase start DCMs (20)."""
        return np.kron(self.boundary_maps[0], _I3)

    @functools.cached_property
    def A_xiT(self) -> np.ndarray:
        """(3 n_phi, 3 n_wp) map from stacked waypoints to the phase end DCMs (21)."""
        return np.kron(self.boundary_maps[1], _I3)

    def A_xi(self, t) -> np.ndarray:
        """(3, 3 n_wp) matrix ``A_xi,phi(t)`` of (22)-(23): ``dcm(t) = A_xi(t) @ v_wp``."""
        return np.kron(self.dcm_weights(t), _I3)

    def vrp_weights(self, t) -> np.ndarray:
        """(n_wp,) scalar weights of each waypoint in ``vrp(t)`` (5): ``vrp(t) = weights @ waypoints``."""
        phi, tl, held = self.locate(t)
        weights = np.zeros(self.n_waypoints)
        if held and t > 0.0:
            weights[-1] = 1.0
            return weights
        f = polyval(self._f[self._kind[phi]], tl)
        weights[phi], weights[phi + 1] = 1.0 - f, f
        return weights

    def instant(self, t) -> "Instant":
        """The :class:`Instant` at time ``t``: its phase lookup and the weights (10) there, which
        :meth:`moved_references_at` and :meth:`dcm_weights_at` share (one lookup for both)."""
        phi, tl, held = self.locate(t)
        if held and t > 0.0:
            return Instant(phi, tl, held, True, 0.0, 0.0, 0.0, 0.0)
        sigma = polyval(self._sigma[self._kind[phi]], tl)
        return Instant(phi, tl, held, False, sigma, *self._weights(phi, tl, sigma))

    def offset_terms(self, phi: int, offsets) -> tuple:
        """What waypoint ``offsets`` (n_wp, 3) add in phase ``phi``, as 9 Python floats: the phase's
        start and end offsets, and what (23) adds through its end DCM ``xi_T`` (the product with
        the map of (21)). A function of ``phi`` and ``offsets`` only: a caller whose offsets stay
        may keep it for the phase."""
        offsets = np.asarray(offsets, dtype=float)
        (ax, ay, az), (ex, ey, ez) = offsets[phi : phi + 2].tolist()
        mx, my, mz = self._through_end(phi, offsets).tolist()
        return ax, ay, az, ex, ey, ez, mx, my, mz

    def _through_end(self, phi: int, offsets: np.ndarray) -> np.ndarray:
        """(3,) what waypoint ``offsets`` (n_wp, 3) add to phase ``phi``'s end DCM (21)."""
        return self.boundary_maps[1][phi] @ offsets

    def moved_references_into(self, t, offsets: np.ndarray, out: np.ndarray, weights: np.ndarray) -> None:
        """:meth:`moved_references` into the rows of ``out`` (3, 3), and :meth:`dcm_weights` into
        ``weights`` (n_wp), by one compiled call (``kernels.moved_references``: the same values,
        with the product with the map (23) as numpy's; ``offsets``: a float array)."""
        t = float(t)
        if t != t:
            raise ValueError("time t is NaN")
        kernels.moved_references_table(t, self.evaluation_table.rows, self.b, offsets, self.boundary_maps[1], out,
                                       weights)

    def offset_terms_table(self, offsets) -> np.ndarray:
        """(n_phi, 9): the :meth:`offset_terms` of every phase, each as that method computes it (for
        a compiled evaluation that looks the phase up itself)."""
        table = np.array([self.offset_terms(phi, offsets) for phi in range(self.n_phases)])
        table.setflags(write=False)
        return table

    @functools.cached_property
    def evaluation_table(self) -> ArrayTable:
        """The phases' arrays as one argument of the compiled evaluations at one time
        (``kernels.references_at_table`` and the others after it), in the order of
        ``kernels._phase_views``."""
        table = self._table
        arrays = (self._starts, self._durations, table.kinds, table.poly.polynomials, table.poly.sigma_end,
                  table.poly.gamma0, self._v0, self._dv, self._c, self._waypoints[-1])
        return ArrayTable(np.ascontiguousarray(a) for a in arrays)  # (copies of the strided ones: constants)

    def moved_references(self, t, offsets) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(vrp, dcm, dcm_dot)`` at time ``t`` of this trajectory with its waypoints moved by
        ``offsets`` (n_wp, 3): ``vrp(t) + vrp_weights(t) @ offsets``, and likewise for the DCM,
        exactly by linearity (27), with one phase lookup and without the weight vectors."""
        return self.moved_references_at(self.instant(t), offsets)

    def moved_references_at(self, at: "Instant", offsets) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`moved_references` at the :class:`Instant` ``at``."""
        if at.after_end:
            return self._waypoints[-1] + offsets[-1], self._waypoints[-1] + offsets[-1], np.zeros(3)
        # On Python floats, coordinate by coordinate, but for the product with the map (23).
        terms = self.offset_terms(at.phi, offsets)
        x, y, z = self.moved_dcm_at(at, terms)
        (vx, vy, vz), b = self._moved_vrp(at, terms), self.b
        vrp, dcm = np.array([vx, vy, vz]), np.array([x, y, z])
        return vrp, dcm, np.zeros(3) if at.held else np.array([(x - vx) / b, (y - vy) / b, (z - vz) / b])

    def moved_dcm_at(self, at: "Instant", terms: tuple) -> list:
        """The DCM (10) of :meth:`moved_references_at`, as 3 Python floats, for the
        :meth:`offset_terms` ``terms`` of the instant's phase (after the end: the last offset)."""
        if at.after_end:
            return [w + m for w, m in zip(self._phase_lists[3], terms[3:6])]
        phi, sigma, alpha, beta, gamma = at.phi, at.sigma, at.alpha, at.beta, at.gamma
        v0, dv, c, _ = self._phase_lists
        (x, y, z), (dx, dy, dz), (cx, cy, cz) = v0[phi], dv[phi], c[phi]  # (unpacked: cheaper than loops)
        ax, ay, az, ex, ey, ez, mx, my, mz = terms
        x = x + sigma * dx + gamma * cx + (gamma * mx + alpha * ax + beta * ex)
        y = y + sigma * dy + gamma * cy + (gamma * my + alpha * ay + beta * ey)
        z = z + sigma * dz + gamma * cz + (gamma * mz + alpha * az + beta * ez)
        return [x, y, z]

    def _moved_vrp(self, at: "Instant", terms: tuple) -> tuple[float, float, float]:
        """The VRP (5) of :meth:`moved_references_at` (not after the end), as Python floats."""
        phi = at.phi
        f = polyval(self._f[self._kind[phi]], at.tl)
        v0, dv, _, _ = self._phase_lists
        (x, y, z), (dx, dy, dz), g = v0[phi], dv[phi], 1.0 - f
        ax, ay, az, ex, ey, ez = terms[:6]
        return x + f * dx + (g * ax + f * ex), y + f * dy + (g * ay + f * ey), z + f * dz + (g * az + f * ez)

    def dcm_weights(self, t) -> np.ndarray:
        """(n_wp,) scalar weights of each waypoint in ``dcm(t)``; ``A_xi(t) = kron(weights, I3)``."""
        return self.dcm_weights_at(self.instant(t))

    def dcm_weights_at(self, at: "Instant") -> np.ndarray:
        """:meth:`dcm_weights` at the :class:`Instant` ``at``."""
        weights = np.zeros(self.n_waypoints)
        if at.after_end:
            weights[-1] = 1.0
            return weights
        phi = at.phi
        weights += at.gamma * self.boundary_maps[1][phi]  # (23)
        weights[phi] += at.alpha
        weights[phi + 1] += at.beta
        return weights
