//! Exact first derivatives of inverse dynamics and the linearized state-space model.
//!
//! # Algorithm
//! A world-frame RNEA in the spirit of Carpentier & Mansard (RSS 2018), specialised to a
//! serial chain of revolute joints. With world-frame joint axes S_i, body velocities V_i,
//! accelerations A_i (A_0 = −g), inertias I_i, momenta h_i = I_i V_i and wrenches
//! F_i = I_i A_i + V_i ×* h_i, moving joint j rigidly turns everything outboard of j about
//! S_j, except the inboard velocity V_{j−1} and acceleration A_{j−1}. The rigid part leaves
//! every τ_k = S_kᵀ Σ_{i≥k} F_i unchanged for k ≥ j; only the correction from the fixed
//! inboard motion remains:
//!
//! ```text
//! W_j = S_j × V_{j−1},   ψ_j = S_j × A_{j−1} − W_j × V_{j−1}
//! B_k = Σ_{i≥k} ( I_i [V_i×] + (I_i [V_i×])ᵀ − H(h_i) ),   H(h)x = x ×* h
//! ∂τ_k/∂q_j = −(Ic_k S_k)·ψ_j + (B_kᵀ S_k)·W_j                 (j ≤ k)
//! ∂τ_k/∂q_j = S_k · ( S_j ×* Fc_j − Ic_j ψ_j + B_j W_j )        (j > k)
//! ∂τ_k/∂q̇_j = −(B_kᵀ S_k)·S_j − 2 (Ic_k S_k)·W_j               (j ≤ k)
//! ∂τ_k/∂q̇_j = S_k · ( −B_j S_j − 2 Ic_j W_j )                  (j > k)
//! ∂τ/∂q̈ = M
//! ```
//! (Ic, Fc: composite inertia and wrench of the subtree.) This is exact, O(n²) in 6-vector
//! dot products, and checked against Pinocchio's `computeRNEADerivatives`.

use crate::dynamics::Data;
use crate::error::{PumaError, Result};
use crate::kinematics::joint_frames;
use crate::model::{Model, NJ};
use crate::spatial::{
    cross_force, cross_motion, cross_motion_matrix, force_action_matrix, inertia_matrix,
};
use crate::{Mat6, Mat12, Mat12x6, Vec6};

/// Partial derivatives of the inverse dynamics τ(q, q̇, q̈).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RneaDerivatives {
    /// τ itself.
    pub tau: Vec6,
    /// ∂τ/∂q (K0 in the paper's notation).
    pub dtau_dq: Mat6,
    /// ∂τ/∂q̇ (C0).
    pub dtau_dv: Mat6,
    /// ∂τ/∂q̈ = M(q) (M0).
    pub mass: Mat6,
}

/// Computes τ and its exact partial derivatives at (q, v, a). No allocation.
pub fn rnea_derivatives(
    model: &Model,
    _data: &mut Data,
    q: &Vec6,
    v: &Vec6,
    a: &Vec6,
) -> RneaDerivatives {
    let frames = joint_frames(model, q);
    let g = model.gravity();
    let mut s = [Vec6::zeros(); NJ];
    let mut vel = [Vec6::zeros(); NJ + 1]; // vel[i+1] = V_i, vel[0] = base
    let mut acc = [Vec6::zeros(); NJ + 1];
    acc[0] = Vec6::new(0.0, 0.0, 0.0, -g.x, -g.y, -g.z);
    let mut inertia = [Mat6::zeros(); NJ];
    let mut force = [Vec6::zeros(); NJ];
    let mut bterm = [Mat6::zeros(); NJ];
    for i in 0..NJ {
        let f = &frames[i];
        let z = f.rotation.column(2).into_owned();
        let p = f.translation;
        s[i] = Vec6::new(z.x, z.y, z.z, 0.0, 0.0, 0.0);
        let pz = p.cross(&z);
        s[i][3] = pz.x;
        s[i][4] = pz.y;
        s[i][5] = pz.z;
        vel[i + 1] = vel[i] + s[i] * v[i];
        acc[i + 1] = acc[i] + s[i] * a[i] + cross_motion(&vel[i + 1], &s[i]) * v[i];
        // Body inertia moved from its joint frame to world axes about the world origin.
        let b = &model.bodies()[i];
        let r = &f.rotation;
        let h_rot = r * b.first_moment;
        let i_rot = r * b.inertia_origin * r.transpose();
        let sp = crate::model::skew(&p);
        let sh = crate::model::skew(&h_rot);
        let i_o = i_rot - sp * sh - sh * sp - sp * sp * b.mass;
        inertia[i] = inertia_matrix(b.mass, &(h_rot + p * b.mass), &i_o);
        let mom = inertia[i] * vel[i + 1];
        force[i] = inertia[i] * acc[i + 1] + cross_force(&vel[i + 1], &mom);
        let x = inertia[i] * cross_motion_matrix(&vel[i + 1]);
        bterm[i] = x + x.transpose() - force_action_matrix(&mom);
    }
    // Backward accumulation of composites (in place).
    for i in (1..NJ).rev() {
        let (head, tail) = inertia.split_at_mut(i);
        head[i - 1] += tail[0];
        let (head, tail) = force.split_at_mut(i);
        head[i - 1] += tail[0];
        let (head, tail) = bterm.split_at_mut(i);
        head[i - 1] += tail[0];
    }
    let mut w = [Vec6::zeros(); NJ];
    let mut psi = [Vec6::zeros(); NJ];
    let mut u = [Vec6::zeros(); NJ];
    let mut bs = [Vec6::zeros(); NJ];
    let mut yq = [Vec6::zeros(); NJ];
    let mut yv = [Vec6::zeros(); NJ];
    for j in 0..NJ {
        w[j] = cross_motion(&s[j], &vel[j]);
        psi[j] = cross_motion(&s[j], &acc[j]) - cross_motion(&w[j], &vel[j]);
        u[j] = inertia[j] * s[j];
        bs[j] = bterm[j].tr_mul(&s[j]);
        yq[j] = cross_force(&s[j], &force[j]) - inertia[j] * psi[j] + bterm[j] * w[j];
        yv[j] = -(bterm[j] * s[j]) - inertia[j] * w[j] * 2.0;
    }
    let mut out = RneaDerivatives {
        tau: Vec6::zeros(),
        dtau_dq: Mat6::zeros(),
        dtau_dv: Mat6::zeros(),
        mass: Mat6::zeros(),
    };
    let armature = model.armature();
    for k in 0..NJ {
        out.tau[k] = s[k].dot(&force[k]) + armature[k] * a[k];
        for j in 0..NJ {
            if j <= k {
                out.dtau_dq[(k, j)] = -u[k].dot(&psi[j]) + bs[k].dot(&w[j]);
                out.dtau_dv[(k, j)] = -bs[k].dot(&s[j]) - 2.0 * u[k].dot(&w[j]);
                let m = u[k].dot(&s[j]);
                out.mass[(k, j)] = m;
                out.mass[(j, k)] = m;
            } else {
                out.dtau_dq[(k, j)] = s[k].dot(&yq[j]);
                out.dtau_dv[(k, j)] = s[k].dot(&yv[j]);
            }
        }
        out.mass[(k, k)] += armature[k];
    }
    if model.friction() {
        // Viscous friction is linear in q̇; Coulomb friction has zero derivative off q̇ = 0.
        out.tau += model.friction_torque(v);
        for k in 0..NJ {
            out.dtau_dv[(k, k)] += model.links()[k].viscous;
        }
    }
    out
}

/// The linearized dynamics δτ = M0 δq̈ + C0 δq̇ + K0 δq about a point (paper eq. 3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearModel {
    /// ∂τ/∂q̈.
    pub m0: Mat6,
    /// ∂τ/∂q̇.
    pub c0: Mat6,
    /// ∂τ/∂q.
    pub k0: Mat6,
}

/// Linearizes the inverse dynamics exactly about (q*, q̇*, q̈*).
pub fn linearize(model: &Model, data: &mut Data, q: &Vec6, v: &Vec6, a: &Vec6) -> LinearModel {
    let d = rnea_derivatives(model, data, q, v, a);
    LinearModel {
        m0: d.mass,
        c0: d.dtau_dv,
        k0: d.dtau_dq,
    }
}

/// The state-space pair of the linear model, x = (δq, δq̇), u = δτ:
///
/// A = [0 I; −M0⁻¹K0 −M0⁻¹C0],  B = [0; +M0⁻¹].
///
/// The paper's eqs. 4 and 6 print B = [0; −M0⁻¹]. Solving eq. 3 for δq̈ gives
/// δq̈ = M0⁻¹(δτ − C0 δq̇ − K0 δq), so the input enters with a plus sign; the paper's own
/// gains K_ge/K_ged also place the printed poles only with +M0⁻¹ (REFERENCE §2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StateSpace {
    /// 12×12 state matrix.
    pub a: Mat12,
    /// 12×6 input matrix.
    pub b: Mat12x6,
}

impl LinearModel {
    /// Builds (A, B); fails when M0 is singular.
    pub fn state_space(&self) -> Result<StateSpace> {
        let chol = self.m0.cholesky().ok_or(PumaError::Singular {
            what: "M0",
            rcond: 0.0,
        })?;
        let minv = chol.inverse();
        let mut a = Mat12::zeros();
        let mut b = Mat12x6::zeros();
        a.fixed_view_mut::<6, 6>(0, 6).copy_from(&Mat6::identity());
        a.fixed_view_mut::<6, 6>(6, 0)
            .copy_from(&(-(minv * self.k0)));
        a.fixed_view_mut::<6, 6>(6, 6)
            .copy_from(&(-(minv * self.c0)));
        b.fixed_view_mut::<6, 6>(6, 0).copy_from(&minv);
        Ok(StateSpace { a, b })
    }
}
