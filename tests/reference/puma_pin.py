"""Independent reference models of the PUMA 560 for the tests.

`pin_model(payload)` builds a Pinocchio model from the published rtb numbers (standard DH,
JointModelRZ, armature Jm*G^2), the same construction as ../shared/bench/bench.cpp;
`rtb_model(payload)` is roboticstoolbox-python's own Puma560 without friction.
Neither touches the project's Rust code.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

# d, a, alpha, m, r (link frame), Ixx, Iyy, Izz, Jm*G^2  (REFERENCE.md section 3)
PUMA = [
    (0.67183, 0.0, np.pi / 2, 0.0, (0.0, 0.0, 0.0), (0.0, 0.35, 0.0), 200e-6 * 62.6111**2),
    (0.0, 0.4318, 0.0, 17.4, (-0.3638, 0.006, 0.2275), (0.13, 0.524, 0.539), 200e-6 * 107.815**2),
    (0.15005, 0.0203, -np.pi / 2, 4.8, (-0.0203, -0.0141, 0.07), (0.066, 0.086, 0.0125), 200e-6 * 53.7063**2),
    (0.4318, 0.0, np.pi / 2, 0.82, (0.0, 0.019, 0.0), (1.8e-3, 1.3e-3, 1.8e-3), 33e-6 * 76.0364**2),
    (0.0, 0.0, -np.pi / 2, 0.34, (0.0, 0.0, 0.0), (0.3e-3, 0.4e-3, 0.3e-3), 33e-6 * 71.923**2),
    (0.0, 0.0, 0.0, 0.09, (0.0, 0.0, 0.032), (0.15e-3, 0.15e-3, 0.04e-3), 33e-6 * 76.686**2),
]

TAU_MAX = np.array([206.0, 206.0, 206.0, 73.0, 54.0, 28.0])
Q_MAX = np.array([5.585, 4.363, 4.712, 5.236, 3.491, 9.285])


def _dh(d: float, a: float, alpha: float) -> pin.SE3:
    ca, sa = np.cos(alpha), np.sin(alpha)
    R = np.array([[1, 0, 0], [0, ca, -sa], [0, sa, ca]])
    return pin.SE3(R, np.array([a, 0.0, d]))


def pin_model(payload: float = 2.5) -> pin.Model:
    """Pinocchio model; the payload is a point mass at the frame-6 origin (rtb's payload())."""
    model = pin.Model()
    parent = 0
    place = pin.SE3.Identity()
    armature = []
    for i, (d, a, alpha, m, r, principal, arm) in enumerate(PUMA):
        j = model.addJoint(parent, pin.JointModelRZ(), place, f"j{i + 1}")
        X = _dh(d, a, alpha)
        inertia = pin.Inertia(m, np.array(r), np.diag(principal))
        if i == 5 and payload:
            inertia = inertia + pin.Inertia(payload, np.zeros(3), np.zeros((3, 3)))
        model.appendBodyToJoint(j, X.act(inertia), pin.SE3.Identity())
        armature.append(arm)
        parent = j
        place = X
    model.armature = np.array(armature)
    model.gravity = pin.Motion(np.array([0, 0, -9.81]), np.zeros(3))
    return model


def rtb_model(payload: float = 2.5):
    """roboticstoolbox-python's Puma560 with the payload and no friction (payload first:
    rtb 1.5.0 loses it otherwise)."""
    import roboticstoolbox as rtb

    robot = rtb.models.DH.Puma560()
    if payload:
        robot.payload(payload)
    return robot.nofriction(coulomb=True, viscous=True)


def mass_matrix(model: pin.Model, data: pin.Data, q: np.ndarray) -> np.ndarray:
    M = pin.crba(model, data, q).copy()
    return np.triu(M) + np.triu(M, 1).T
