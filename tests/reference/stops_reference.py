"""An independent reference of the mechanical stops (fmu/puma/README.md, "Mechanical stops"): the arm
with rigid inelastic stops at its Table 1 position limits, written with Pinocchio (crba, rnea,
potential energy) and scipy (solve_ivp with located events, nnls for the contact problems),
sharing no code with the Rust plant.

Each joint is free or held on a stop (mode +1 upper, -1 lower, 0 free). Held joints have
q̈ = 0 and the free ones solve M_FF q̈_F = (τ − h)_F; the stops supply s = (M q̈ + h − τ) on the
held joints. A free joint reaching q_max + ε (or −q_max − ε), or a held joint whose stop would
pull with more than δ, is an event. There every joint in contact (held, or at or past a stop)
is put on its stop and all of them take their impulses together: with σ the sides, A =
Σ (M⁻¹)_CC Σ, w the separating velocities −σ q̇_C, the impulse magnitudes p ≥ 0 minimise
½ pᵀA p + wᵀp (the same complementarity problem, here solved as a non-negative least-squares
problem through the Cholesky factor of A, not by the Rust enumeration). q̇⁺ = q̇ − M⁻¹ E_C Σ p.
The contacts that then rest solve the same problem one derivative up for their contact torques
λ; those with λ > 0 are held, the others are free. A contact the impact sends away so slowly
that its acceleration brings it back within the margin (w⁺² ≤ 2|α|ε) stays on its stop
(constrained to w⁺ = 0), as in the Rust law.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from scipy.integrate import solve_ivp
from scipy.optimize import nnls

from tests.reference import puma_pin

CONTACT_MARGIN = 1e-10  # rad
RELEASE_MARGIN = 1e-9  # N·m


def _lcp(A: np.ndarray, b: np.ndarray) -> np.ndarray:
    """x ≥ 0 with w = b + A x ≥ 0, xᵀw = 0, for a positive definite A: the minimiser of
    ½ xᵀA x + bᵀx over x ≥ 0, i.e. min ‖Lᵀx + L⁻¹b‖ with A = L Lᵀ."""
    if len(b) == 0:
        return np.zeros(0)
    L = np.linalg.cholesky(A)
    x, _ = nnls(L.T, -np.linalg.solve(L, b))
    return x


class Arm:
    """The arm with its stops; `tau(t)` is the applied joint torque (default none)."""

    def __init__(self, payload: float, tau=None):
        self.model = puma_pin.pin_model(payload)
        self.data = self.model.createData()
        self.qmax = puma_pin.Q_MAX
        self.tau = (lambda t: np.zeros(6)) if tau is None else tau
        self.mode = np.zeros(6, dtype=int)

    def mass(self, q):
        return puma_pin.mass_matrix(self.model, self.data, q)

    def dynamics(self, t, q, v):
        """(q̈, stop torque s) with the held joints held."""
        tau = self.tau(t)
        held = self.mode != 0
        if not held.any():
            return pin.aba(self.model, self.data, q, v, tau).copy(), np.zeros(6)
        M = self.mass(q)
        h = pin.rnea(self.model, self.data, q, v, np.zeros(6)).copy()
        free = ~held
        qdd = np.zeros(6)
        qdd[free] = np.linalg.solve(M[np.ix_(free, free)], (tau - h)[free])
        return qdd, np.where(held, M @ qdd + h - tau, 0.0)

    def rhs(self, t, x):
        q, v = x[:6], x[6:]
        qdd, _ = self.dynamics(t, q, v)
        return np.concatenate([np.where(self.mode == 0, v, 0.0), qdd])

    def indicator(self, k: int, t, x) -> float:
        """Indicator k: 2j the upper stop of joint j, 2j + 1 the lower one."""
        j, upper = divmod(k, 2)[0], k % 2 == 0
        q = x[j]
        if upper and self.mode[j] == 1:
            return RELEASE_MARGIN - self.dynamics(t, x[:6], x[6:])[1][j]
        if not upper and self.mode[j] == -1:
            return RELEASE_MARGIN + self.dynamics(t, x[:6], x[6:])[1][j]
        return self.qmax[j] + CONTACT_MARGIN - q if upper else q + self.qmax[j] + CONTACT_MARGIN

    def resolve(self, t, x, fired=()):
        """The stop law at time t; `fired` names the joints whose contact indicator the
        integrator stopped on (its root is found only to a tolerance, on either side).
        Returns the new state and the kinetic energy change of the impact."""
        q, v = x[:6].copy(), x[6:].copy()
        side = np.where(self.mode != 0, self.mode, np.where(q >= self.qmax, 1, np.where(q <= -self.qmax, -1, 0)))
        for j in fired:
            if self.mode[j] == 0 and side[j] == 0:
                side[j] = 1 if q[j] > 0 else -1
        contact = np.flatnonzero(side)
        sig = side[contact].astype(float)
        q[contact] = sig * self.qmax[contact]
        M = self.mass(q)
        Minv = np.linalg.inv(M)
        A = np.outer(sig, sig) * Minv[np.ix_(contact, contact)]
        w = -sig * v[contact]
        v0 = v.copy()
        bilateral = np.zeros(len(contact), bool)
        while True:
            p = self._impulses(A, w, bilateral)
            v = v0 - Minv[:, contact] @ (sig * p)
            w_plus = -sig * v[contact]
            rest = bilateral | (p > 0) | (w_plus <= 0)
            v[contact[rest]] = 0.0
            h = pin.rnea(self.model, self.data, q, v, np.zeros(6)).copy()
            alpha0 = -sig * (Minv @ (self.tau(t) - h))[contact]
            lam = np.zeros(len(contact))
            lam[rest] = _lcp(A[np.ix_(rest, rest)], alpha0[rest])
            alpha = alpha0 + A @ lam
            # A bounce whose flight stays within the contact margin joins the contact.
            merge = ~rest & (alpha < 0) & (w_plus**2 <= 2 * -alpha * CONTACT_MARGIN)
            if not merge.any():
                break
            bilateral |= merge
        de = 0.5 * v @ M @ v - 0.5 * v0 @ M @ v0
        self.mode[contact] = 0
        held = rest & (lam > 0)
        self.mode[contact[held]] = side[contact[held]]
        return np.concatenate([q, v]), de

    @staticmethod
    def _impulses(A, w, bilateral):
        """The impulse magnitudes: w⁺ = w + A p = 0 on the bilateral contacts, the
        complementarity problem on the others (eliminating the bilateral ones first)."""
        b, u = bilateral, ~bilateral
        p = np.zeros(len(w))
        if not b.any():
            return _lcp(A, w)
        # p_b = −A_bb⁻¹ (w_b + A_bu p_u): the Schur complement problem for p_u.
        Abb_inv = np.linalg.inv(A[np.ix_(b, b)])
        S = A[np.ix_(u, u)] - A[np.ix_(u, b)] @ Abb_inv @ A[np.ix_(b, u)]
        r = w[u] - A[np.ix_(u, b)] @ Abb_inv @ w[b]
        p[u] = _lcp(S, r) if u.any() else np.zeros(0)
        p[b] = -Abb_inv @ (w[b] + A[np.ix_(b, u)] @ p[u])
        return p

    def energy(self, x) -> float:
        """Kinetic (armature included) plus potential energy, J."""
        q, v = x[:6], x[6:]
        return 0.5 * v @ self.mass(q) @ v + pin.computePotentialEnergy(self.model, self.data, q)


def simulate(payload: float, t_end: float, times: np.ndarray, q0=None, qd0=None, tau=None, rtol=1e-12, atol=1e-12):
    """q(t) at `times` (rows) from (q0, q̇0) (default: the paper's start, at rest) with the
    applied torque tau(t) (default none), the events as (time, joint 1…6, "stop" | "leave" |
    "touch": reached and left in the same instant), and the energy at every event instant
    just before and just after it, as rows (t, E⁻, E⁺)."""
    arm = Arm(payload, tau)
    x = np.concatenate(
        [np.ones(6) if q0 is None else np.asarray(q0, float), np.zeros(6) if qd0 is None else np.asarray(qd0, float)]
    )
    if min(arm.indicator(k, 0.0, x) for k in range(12)) <= 0:
        x, _ = arm.resolve(0.0, x)
    t = 0.0
    q_at = np.full((len(times), 6), np.nan)
    events, energies, energy_between = [], [], []
    while t < t_end:
        fns = []
        for k in range(12):

            def g(tt, xx, k=k):
                return arm.indicator(k, tt, xx)

            g.terminal, g.direction = True, -1
            fns.append(g)
        sol = solve_ivp(arm.rhs, (t, t_end), x, method="DOP853", rtol=rtol, atol=atol, events=fns, dense_output=True)
        mask = (times >= t - 1e-15) & (times <= sol.t[-1] + 1e-15)
        if mask.any():
            q_at[mask] = sol.sol(times[mask])[:6].T
        e_seg = [arm.energy(sol.y[:, i]) for i in range(sol.y.shape[1])]
        energy_between.append((min(e_seg), max(e_seg)))
        if sol.status != 1:
            break
        t_stop = sol.t[-1]
        fired = sorted({k // 2 for k, te in enumerate(sol.t_events) if len(te) and arm.mode[k // 2] == 0})
        before = arm.mode.copy()
        e_minus = arm.energy(sol.y[:, -1])
        x, _ = arm.resolve(t_stop, sol.y[:, -1], fired)
        energies.append((t_stop, e_minus, arm.energy(x)))
        for j in range(6):
            if before[j] != arm.mode[j]:
                events.append((t_stop, j + 1, "stop" if arm.mode[j] else "leave"))
            elif j in fired:
                events.append((t_stop, j + 1, "touch"))
        t = t_stop
    return q_at, events, np.array(energies).reshape(-1, 3), energy_between
