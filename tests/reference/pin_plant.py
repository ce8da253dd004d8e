"""The plant in Python without its stops: Pinocchio ABA, classical RK4 with the input held
over the step. Independent of the Rust code. (The stops are an event law:
stops_reference.py.)"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from tests.reference import puma_pin


def step(model, data, q, v, t, h, torque, max_step=1e-3):
    """Advances (q, v) from t to t + h; torque(ts, mid) gives the joint torque at stage time
    ts of the substep whose midpoint is mid (a window switches on substep boundaries)."""
    substeps = max(1, math.ceil(h / max_step - 1e-9))
    dt = h / substeps

    for j in range(substeps):
        ts = t + dt * j
        mid = ts + dt / 2

        def acc(tt, qs, vs, mid=mid):
            return pin.aba(model, data, qs, vs, torque(tt, mid)).copy()

        a1 = acc(ts, q, v)
        q2, v2 = q + v * (dt / 2), v + a1 * (dt / 2)
        a2 = acc(ts + dt / 2, q2, v2)
        q3, v3 = q + v2 * (dt / 2), v + a2 * (dt / 2)
        a3 = acc(ts + dt / 2, q3, v3)
        q4, v4 = q + v3 * dt, v + a3 * dt
        a4 = acc(ts + dt, q4, v4)
        q = q + (v + 2 * (v2 + v3) + v4) * (dt / 6)
        v = v + (a1 + 2 * (a2 + a3) + a4) * (dt / 6)
    return q, v


def fall(payload: float, t_end: float = 1.0, h: float = 1e-3, q0=None):
    """The unactuated arm falling from q0 (default: the paper's start) with no stops; rows
    (t, q[6])."""
    model = puma_pin.pin_model(payload)
    data = model.createData()
    q = np.ones(6) if q0 is None else np.array(q0, float)
    v = np.zeros(6)
    zero = np.zeros(6)
    rows = [np.concatenate([[0.0], q])]
    for k in range(int(round(t_end / h))):
        q, v = step(model, data, q, v, k * h, h, lambda *_: zero)
        rows.append(np.concatenate([[(k + 1) * h], q]))
    return np.array(rows)
