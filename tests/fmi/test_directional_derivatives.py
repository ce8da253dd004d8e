"""Exact directional derivatives of the plant (model exchange and co-simulation) against central
differences and Pinocchio's ABA derivatives; a locked joint's rows."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from tests.reference import puma_pin
from tests.support import fmi_states
from tests.support.fmi_raw import OK

Q = [f"q[{i}]" for i in range(1, 7)]
QD = [f"qd[{i}]" for i in range(1, 7)]
TAU = [f"tau[{i}]" for i in range(1, 7)]
DER_Q = [f"der(q[{i}])" for i in range(1, 7)]
DER_QD = [f"der(qd[{i}])" for i in range(1, 7)]


# ------------------------------------------------------------------------------------------
# Exact directional derivatives.


def _jacobian(inst, unknowns, knowns):
    J = np.zeros((len(unknowns), len(knowns)))
    for k in range(len(knowns)):
        seed = np.zeros(len(knowns))
        seed[k] = 1.0
        s, col = inst.directional_derivative(unknowns, knowns, seed)
        assert s == OK, inst.messages()
        J[:, k] = col
    return J


def _central(inst, x0, tau0, k, h):
    """∂ẋ/∂(x, τ)_k by central differences through fmi2GetDerivatives."""
    out = []
    for sgn in (1, -1):
        x, tau = x0.copy(), tau0.copy()
        if k < 12:
            x[k] += sgn * h
        else:
            tau[k - 12] += sgn * h
        assert inst.set_states(list(x)) == OK and inst.set_reals(TAU, list(tau)) == OK
        s, dx = inst.derivatives()
        assert s == OK
        out.append(np.array(dx))
    assert inst.set_states(list(x0)) == OK and inst.set_reals(TAU, list(tau0)) == OK
    return (out[0] - out[1]) / (2 * h)


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_directional_derivatives_are_exact(plant_fmu, seed):
    rng = np.random.default_rng(seed)
    q = rng.uniform(-2.0, 2.0, 6)
    v = rng.uniform(-1.0, 1.0, 6)
    tau = rng.uniform(-0.5, 0.5, 6) * puma_pin.TAU_MAX
    inst = fmi_states.me_instance(plant_fmu, {"payload": 2.5, "stops": False})
    assert inst.set_time(0.1) == OK and inst.set_states(list(q) + list(v)) == OK
    assert inst.set_reals(TAU, list(tau)) == OK
    knowns = Q + QD + TAU
    J = _jacobian(inst, DER_Q + DER_QD, knowns)
    # Against central differences of fmi2GetDerivatives.
    x0 = np.concatenate([q, v])
    for k in range(18):
        h = 1e-6 * max(1.0, abs(np.concatenate([x0, tau])[k]))
        fd = _central(inst, x0, tau, k, h)
        assert np.allclose(J[:, k], fd, rtol=1e-6, atol=1e-6 * max(1.0, np.abs(fd).max())), (k, J[:, k], fd)
    # Against Pinocchio's analytic ABA derivatives.
    model = puma_pin.pin_model(2.5)
    data = model.createData()
    pin.computeABADerivatives(model, data, q, v, tau)
    minv = np.triu(data.Minv) + np.triu(data.Minv, 1).T
    ref = np.hstack([data.ddq_dq, data.ddq_dv, minv])
    scale = np.abs(ref).max()
    assert np.abs(J[6:] - ref).max() <= 1e-10 * scale, np.abs(J[6:] - ref).max() / scale
    assert np.array_equal(J[:6], np.hstack([np.zeros((6, 6)), np.eye(6), np.zeros((6, 6))]))
    # The structural zeros of ModelStructure/Derivatives: q1 and q6 to round-off.
    assert np.abs(J[6:, [0, 5]]).max() <= 1e-12 * scale
    inst.free()


def test_co_simulation_gives_the_same_jacobian(plant_fmu):
    cs = plant_fmu.instance()
    assert cs.init({"payload": 2.5}) == OK and cs.step(0.0, 1e-3) == OK
    s, x = cs.get_real(Q + QD)
    J_cs = _jacobian(cs, DER_QD, Q + QD + TAU)
    me = fmi_states.me_instance(plant_fmu, {"payload": 2.5})
    assert me.set_time(1e-3) == OK and me.set_states(x) == OK
    J_me = _jacobian(me, DER_QD, Q + QD + TAU)
    assert np.array_equal(J_cs, J_me)
    cs.free()
    me.free()


def test_a_locked_joint_has_zero_rows_and_takes_no_torque(plant_fmu):
    # Joint 3 beyond its upper stop, gravity pushing it in (q̈3 = +0.67 rad/s² if free).
    q0 = [1.0, 2.0, 4.712 + 0.01, 1.0, 1.0, 1.0]
    inst = fmi_states.me_instance(plant_fmu, {"payload": 4.0, **{f"q0[{i}]": x for i, x in enumerate(q0, 1)}})
    s, x = inst.states()
    assert x[2] == 4.712 and x[8] == 0.0
    J = _jacobian(inst, DER_Q + DER_QD, Q + QD + TAU)
    assert not J[[2, 8]].any() and not J[:, 12 + 2].any()
    inst.free()
