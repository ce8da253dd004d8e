"""An independent reference of PumaPlant's model exchange: the same hybrid system (README,
"Model exchange") written with Pinocchio and scipy.integrate.solve_ivp, sharing no code with
the FMU.

A free joint that reaches its Table 1 stop ±q_max stops inelastically (q = ±q_max, q̇ = 0)
and is held there (q̈ = 0) while the torque its stop must supply, s = (M q̈ + h − τ)_j,
pushes it back (s ≤ 0 at the upper stop, s ≥ 0 at the lower one); it leaves when s changes
sign. With joints L held, the others solve M_FF q̈_F = (τ − h)_F. solve_ivp integrates between
events and stops at the first zero of q_max − q, q + q_max (free joints) or of s (held
joints); the modes switch there and the integration starts again.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from scipy.integrate import solve_ivp

from tests.reference import puma_pin


class Hybrid:
    def __init__(self, payload: float, tau=None):
        self.model = puma_pin.pin_model(payload)
        self.data = self.model.createData()
        self.qmax = puma_pin.Q_MAX
        self.tau = np.zeros(6) if tau is None else np.asarray(tau, float)
        self.mode = np.zeros(6, dtype=int)  # 0 free, +1 on the upper stop, -1 on the lower

    def accelerations(self, q, v):
        """(q̈, s): held joints have q̈ = 0 and supply s."""
        held = self.mode != 0
        if not held.any():
            return pin.aba(self.model, self.data, q, v, self.tau).copy(), np.zeros(6)
        M = puma_pin.mass_matrix(self.model, self.data, q)
        h = pin.rnea(self.model, self.data, q, v, np.zeros(6)).copy()
        free = ~held
        qdd = np.zeros(6)
        qdd[free] = np.linalg.solve(M[np.ix_(free, free)], (self.tau - h)[free])
        s = np.where(held, M @ qdd + h - self.tau, 0.0)
        return qdd, s

    def rhs(self, t, x):
        q, v = x[:6], x[6:]
        qdd, _ = self.accelerations(q, v)
        dq = np.where(self.mode == 0, v, 0.0)
        return np.concatenate([dq, qdd])

    def indicators(self, x):
        q, v = x[:6], x[6:]
        _, s = self.accelerations(q, v)
        out = []
        for j in range(6):
            if self.mode[j] == 0:
                out += [self.qmax[j] - q[j], q[j] + self.qmax[j]]
            elif self.mode[j] == 1:
                out += [-s[j], q[j] + self.qmax[j]]
            else:
                out += [self.qmax[j] - q[j], s[j]]
        return np.array(out)

    def switch(self, x, fired=()):
        """The modes after an event at state x (and the state, changed by a stop). `fired`
        are the indicators solve_ivp stopped on: their root is found only to its tolerance,
        so the joint they name switches even a hair before its stop."""
        x = x.copy()
        released = set()
        for k in fired:
            j = k // 2
            if self.mode[j] == 0:
                self.mode[j] = 1 if k % 2 == 0 else -1
                x[j] = self.mode[j] * self.qmax[j]
                x[6 + j] = 0.0
            else:
                # At the root the stop's torque is zero to the root's tolerance, and so is
                # the free acceleration: the joint leaves, not locked again by its sign.
                self.mode[j] = 0
                released.add(j)
        for _ in range(13):
            q, v = x[:6], x[6:]
            changed = False
            qdd, _ = self.accelerations(q, v)
            for j in range(6):
                if self.mode[j] != 0 or (j in released and x[6 + j] == 0):
                    continue
                up = q[j] >= self.qmax[j] - 1e-9 and (v[j] > 0 or (v[j] == 0 and qdd[j] > 0))
                lo = q[j] <= -self.qmax[j] + 1e-9 and (v[j] < 0 or (v[j] == 0 and qdd[j] < 0))
                if up or lo:
                    self.mode[j] = 1 if up else -1
                    x[j] = self.mode[j] * self.qmax[j]
                    x[6 + j] = 0.0
                    changed = True
            _, s = self.accelerations(x[:6], x[6:])
            for j in range(6):
                if (self.mode[j] == 1 and s[j] > 0) or (self.mode[j] == -1 and s[j] < 0):
                    self.mode[j] = 0
                    changed = True
            if not changed:
                break
        return x


def fall(payload: float, t_end: float, times: np.ndarray, q0=None, rtol=1e-12, atol=1e-12):
    """q(t) at `times` of the arm falling with no torque from q0 (default: 1 rad on every
    joint), and the events as (time, joint 1…6, "stop" | "leave" | "touch": a stop
    reached and left in the same instant)."""
    hy = Hybrid(payload)
    x = np.concatenate([np.ones(6) if q0 is None else np.asarray(q0, float), np.zeros(6)])
    x = hy.switch(x)
    t = 0.0
    q_at = np.full((len(times), 6), np.nan)
    events = []
    while t < t_end:
        fns = []
        for k in range(12):

            def g(tt, xx, k=k):
                return hy.indicators(xx)[k]

            g.terminal, g.direction = True, -1
            fns.append(g)
        sol = solve_ivp(hy.rhs, (t, t_end), x, method="DOP853", rtol=rtol, atol=atol, events=fns, dense_output=True)
        t_stop = sol.t[-1]
        mask = (times >= t - 1e-15) & (times <= t_stop + 1e-15)
        if mask.any():
            q_at[mask] = sol.sol(times[mask])[:6].T
        if sol.status != 1:  # reached t_end
            break
        before = hy.mode.copy()
        fired = [k for k, te in enumerate(sol.t_events) if len(te)]
        x = hy.switch(sol.y[:, -1], fired)
        for j in range(6):
            if before[j] != hy.mode[j]:
                events.append((t_stop, j + 1, "stop" if hy.mode[j] else "leave"))
            elif any(k // 2 == j for k in fired):
                # Reached its stop and was pulled away at once: it rests at the stop.
                events.append((t_stop, j + 1, "touch"))
        t = t_stop
    return q_at, events
