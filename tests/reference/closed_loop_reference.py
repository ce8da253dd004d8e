"""An independent closed-loop simulation of the paper's scenario in Python.

Pinocchio's ABA for the arm, classical RK4 with the command held over each step, the
controller law and discretisation as documented in the `puma::control` module (left
Riemann integral, conditional-integration anti-windup), Table 1 torque saturation, the fault
added to the saturated torque. These runs never reach a position stop (the stop law is
stops_reference.py). Nothing here calls the Rust code.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from tests.reference import pin_plant, puma_pin

Q_START = np.ones(6)
Q_GOAL = np.array([1.5, 3.0, 4.0, 1.5, 1.5, 1.5])
PAPER_KP = np.array([450.0, 1200.0, 200.0, 120.0, 120.0, 120.0])
PAPER_KD = np.array([-20.0, -200.0, -20.0, -50.0, -50.0, -50.0])
TUNED_KI = np.array([300.0, 1200.0, 500.0, 500.0, 500.0, 500.0])


def septic(t: float, t0: float = 0.0, duration: float = 5.0):
    """7th-degree rest-to-rest blend: desired q, qd, qdd at t."""
    if t <= t0:
        s, ds, dds = 0.0, 0.0, 0.0
    elif t >= t0 + duration:
        s, ds, dds = 1.0, 0.0, 0.0
    else:
        x = (t - t0) / duration
        s = 35 * x**4 - 84 * x**5 + 70 * x**6 - 20 * x**7
        ds = 140 * x**3 - 420 * x**4 + 420 * x**5 - 140 * x**6
        dds = 420 * x**2 - 1680 * x**3 + 2100 * x**4 - 840 * x**5
    delta = Q_GOAL - Q_START
    return Q_START + delta * s, delta * ds / duration, delta * dds / duration**2


def fault_torque(
    t: float,
    mid: float,
    healthy: np.ndarray,
    kind: str,
    joint: int,
    amplitude: float,
    t_on: float = 1.5,
    t_off: float = 2.5,
    omega: float = 0.3,
    decay: float = 0.5,
):
    """The torque at stage time t of the substep whose midpoint is mid: the fault acts over
    the substeps whose midpoint lies in [t_on, t_off]."""
    out = healthy.copy()
    if kind != "none" and t_on <= mid <= t_off:
        shape = {
            "constant": amplitude,
            "sine": amplitude * math.sin(omega * t),
            "exponential": amplitude * math.exp(-decay * t),
        }[kind]
        out[joint - 1] += shape
    return out


def run(
    h: float = 1e-3,
    t_end: float = 6.0,
    payload: float = 2.5,
    fault: str = "constant",
    joint: int = 2,
    amplitude: float = 40.0,
    max_step: float = 1e-3,
    sample_period: float = 0.0,
) -> np.ndarray:
    """Tuned PID (|Kd|, Ki3 = 500, gravity compensation, anti-windup). Returns rows
    (t, q[6], qd[6], tau_cmd[6]) at every communication point.

    Schedule of the FMUs: the controller samples at the start of each step and its command
    reaches the plant one step later (the plant holds tau_{k-1} over [t_k, t_k+1]); over
    the first step it holds the controller's initial output law(t_0, q_0)."""
    model = puma_pin.pin_model(payload)
    data = model.createData()
    ctrl_data = model.createData()
    kp, ki, kd = PAPER_KP, TUNED_KI, np.abs(PAPER_KD)
    q, v = Q_START.copy(), np.zeros(6)
    z = np.zeros(6)
    last = None
    steps = int(round(t_end / h))
    rows = []

    next_sample = 0
    held_u = None

    def law(t):
        nonlocal z, last, next_sample, held_u
        if sample_period > 0.0:
            # sampled controller: update only at multiples of the period (integer counting)
            if t + 1e-9 * sample_period >= next_sample * sample_period:
                next_sample = math.floor((t + 1e-9 * sample_period) / sample_period) + 1
            else:
                return held_u
        qd_, vd_, _ = septic(t)
        if last is not None:
            t_prev, e_prev, hold = last
            z = z + np.where(hold, 0.0, e_prev * (t - t_prev))
        e = qd_ - q
        ed = vd_ - v
        u = kp * e + ki * z + kd * ed + pin.computeGeneralizedGravity(model, ctrl_data, q)
        last = (t, e, (np.abs(u) > puma_pin.TAU_MAX) & (u * e > 0))
        held_u = u
        return u

    held = law(0.0)
    for k in range(steps + 1):
        t = k * h
        u = held
        held = law(t)
        rows.append(np.concatenate([[t], q, v, u]))
        if k == steps:
            break
        healthy = np.clip(u, -puma_pin.TAU_MAX, puma_pin.TAU_MAX)
        q, v = pin_plant.step(
            model,
            data,
            q,
            v,
            t,
            h,
            lambda ts, mid, healthy=healthy: fault_torque(ts, mid, healthy, fault, joint, amplitude),
            max_step=max_step,
        )
    return np.array(rows)
