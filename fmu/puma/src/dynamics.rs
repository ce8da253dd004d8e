//! Rigid-body dynamics of the chain: recursive Newton–Euler, composite-rigid-body mass
//! matrix, gravity and bias torques, forward dynamics.
//!
//! Every algorithm is a plain function of `(model, data, q, v, a)` in the style of
//! Pinocchio: the [`Model`] is read-only and [`Data`] holds the scratch space. Everything
//! is fixed-size: no function here allocates.
//!
//! Conventions: each body is described in its joint frame (joint axis = +z), spatial
//! velocities are (ω, v at the frame origin), gravity enters as a fictitious base
//! acceleration −g. The motor armature Jm·G² adds `armature[i]·a[i]` to joint i, and
//! friction (when enabled in the model) adds [`Model::friction_torque`].

use nalgebra::{Matrix3, Vector3};

use crate::model::{Model, NJ};
use crate::{Mat6, Vec3, Vec6};

/// Scratch space shared by the algorithms. Create it once per model and reuse it.
#[derive(Debug, Clone)]
pub struct Data {
    /// Joint-frame rotation parent→child (the transpose of the child's orientation in
    /// the parent), per joint, at the last configuration.
    pub(crate) rot: [Matrix3<f64>; NJ],
    pub(crate) omega: [Vec3; NJ],
    pub(crate) vel: [Vec3; NJ],
    pub(crate) domega: [Vec3; NJ],
    pub(crate) dvel: [Vec3; NJ],
    pub(crate) moment: [Vec3; NJ],
    pub(crate) force: [Vec3; NJ],
    /// Composite inertias (mass, first moment, inertia about origin) in joint frames.
    pub(crate) c_mass: [f64; NJ],
    pub(crate) c_first: [Vec3; NJ],
    pub(crate) c_inertia: [Matrix3<f64>; NJ],
    /// Last mass matrix computed by [`mass_matrix`].
    pub mass: Mat6,
}

impl Data {
    /// Fresh scratch space (the model is not needed for a fixed 6-joint chain; it is taken
    /// for symmetry with the algorithms).
    pub fn new(_model: &Model) -> Self {
        Self::default()
    }
}

impl Default for Data {
    fn default() -> Self {
        let z = Vec3::zeros();
        Data {
            rot: [Matrix3::identity(); NJ],
            omega: [z; NJ],
            vel: [z; NJ],
            domega: [z; NJ],
            dvel: [z; NJ],
            moment: [z; NJ],
            force: [z; NJ],
            c_mass: [0.0; NJ],
            c_first: [z; NJ],
            c_inertia: [Matrix3::zeros(); NJ],
            mass: Mat6::zeros(),
        }
    }
}

/// Rotation parent→child for joint i at angle q: (R_placement · Rz(q))ᵀ.
#[inline(always)]
fn child_rotation(placement: &Matrix3<f64>, q: f64) -> Matrix3<f64> {
    let (s, c) = q.sin_cos();
    // R_placement · Rz(q): columns 0 and 1 mix, column 2 stays.
    let p = placement;
    let c0 = p.column(0) * c + p.column(1) * s;
    let c1 = p.column(1) * c - p.column(0) * s;
    let c2 = p.column(2);
    Matrix3::from_rows(&[c0.transpose(), c1.transpose(), c2.transpose()])
}

/// Updates `data.rot` for configuration q.
#[inline(always)]
fn update_rotations(model: &Model, data: &mut Data, q: &Vec6) {
    for (i, body) in model.bodies().iter().enumerate() {
        data.rot[i] = child_rotation(&body.placement_rot, q[i]);
    }
}

/// Inverse dynamics by recursive Newton–Euler: the joint torques that produce joint
/// accelerations `a` at position `q` and velocity `v` under gravity (armature and, when
/// enabled, friction included).
pub fn rnea(model: &Model, data: &mut Data, q: &Vec6, v: &Vec6, a: &Vec6) -> Vec6 {
    rnea_with_gravity(model, data, q, v, a, &model.gravity())
}

/// RNEA with an explicit gravity vector (zero gravity gives the pure inertial terms).
pub fn rnea_with_gravity(
    model: &Model,
    data: &mut Data,
    q: &Vec6,
    v: &Vec6,
    a: &Vec6,
    gravity: &Vec3,
) -> Vec6 {
    update_rotations(model, data, q);
    let bodies = model.bodies();
    let mut w_p = Vec3::zeros();
    let mut v_p = Vec3::zeros();
    let mut dw_p = Vec3::zeros();
    let mut dv_p = -gravity;
    for i in 0..NJ {
        let b = &bodies[i];
        let e = &data.rot[i];
        let r = &b.placement_pos;
        let qd = v[i];
        // Velocity and acceleration transported to the child frame, plus the joint terms.
        let w = e * w_p + Vector3::new(0.0, 0.0, qd);
        let vel = e * (v_p - r.cross(&w_p));
        let z_qd = Vector3::new(0.0, 0.0, qd);
        let dw = e * dw_p + Vector3::new(0.0, 0.0, a[i]) + w.cross(&z_qd);
        let dv = e * (dv_p - r.cross(&dw_p)) + vel.cross(&z_qd);
        // Body wrench f = I·a + v ×* (I·v), with the inertia at the joint-frame origin.
        let h = &b.first_moment;
        let ang_mom = b.inertia_origin * w + h.cross(&vel);
        let lin_mom = vel * b.mass + w.cross(h);
        data.moment[i] = b.inertia_origin * dw + h.cross(&dv) + w.cross(&ang_mom) + vel.cross(&lin_mom);
        data.force[i] = dv * b.mass + dw.cross(h) + w.cross(&lin_mom);
        data.omega[i] = w;
        data.vel[i] = vel;
        data.domega[i] = dw;
        data.dvel[i] = dv;
        w_p = w;
        v_p = vel;
        dw_p = dw;
        dv_p = dv;
    }
    let mut tau = Vec6::zeros();
    for i in (0..NJ).rev() {
        tau[i] = data.moment[i].z + model.links()[i].armature * a[i];
        if i > 0 {
            let et = data.rot[i].transpose();
            let f = et * data.force[i];
            let n = et * data.moment[i] + bodies[i].placement_pos.cross(&f);
            data.force[i - 1] += f;
            data.moment[i - 1] += n;
        }
    }
    tau + model.friction_torque(v)
}

/// Gravity torque g(q): the torque that holds the arm still at q.
pub fn gravity_torque(model: &Model, data: &mut Data, q: &Vec6) -> Vec6 {
    let z = Vec6::zeros();
    rnea(model, data, q, &z, &z)
}

/// Bias torque h(q, v) = C(q, v)·v + g(q) (+ friction): RNEA at zero acceleration.
pub fn bias_torque(model: &Model, data: &mut Data, q: &Vec6, v: &Vec6) -> Vec6 {
    rnea(model, data, q, v, &Vec6::zeros())
}

/// Transforms a composite inertia (m, h, I_origin) from child joint frame coordinates to the
/// parent joint frame. `et` rotates child→parent, `r` is the child origin in the parent.
#[inline(always)]
fn inertia_to_parent(
    m: f64,
    h: &Vec3,
    inertia: &Matrix3<f64>,
    et: &Matrix3<f64>,
    r: &Vec3,
) -> (Vec3, Matrix3<f64>) {
    let h_rot = et * h;
    let i_rot = et * inertia * et.transpose();
    let sr = crate::model::skew(r);
    let sh = crate::model::skew(&h_rot);
    // Parallel-axis theorem for a spatial inertia given by its first moment.
    let i_par = i_rot - sr * sh - sh * sr - sr * sr * m;
    (h_rot + r * m, i_par)
}

/// Joint-space mass matrix M(q) by the composite-rigid-body algorithm, armature included.
/// The result is also stored in `data.mass`.
pub fn mass_matrix(model: &Model, data: &mut Data, q: &Vec6) -> Mat6 {
    update_rotations(model, data, q);
    let bodies = model.bodies();
    for i in 0..NJ {
        data.c_mass[i] = bodies[i].mass;
        data.c_first[i] = bodies[i].first_moment;
        data.c_inertia[i] = bodies[i].inertia_origin;
    }
    let mut m = Mat6::zeros();
    for i in (0..NJ).rev() {
        // Wrench needed to accelerate the composite body i about its own axis.
        let ic = &data.c_inertia[i];
        let mut n = ic.column(2).into_owned();
        let mut f = Vector3::new(0.0, 0.0, 1.0).cross(&data.c_first[i]);
        m[(i, i)] = n.z + model.links()[i].armature;
        // Carry it down the chain to every ancestor's axis.
        for j in (0..i).rev() {
            let et = data.rot[j + 1].transpose();
            let f_p = et * f;
            n = et * n + bodies[j + 1].placement_pos.cross(&f_p);
            f = f_p;
            m[(i, j)] = n.z;
            m[(j, i)] = n.z;
        }
        if i > 0 {
            let et = data.rot[i].transpose();
            let (h, inertia) =
                inertia_to_parent(data.c_mass[i], &data.c_first[i], ic, &et, &bodies[i].placement_pos);
            data.c_mass[i - 1] += data.c_mass[i];
            data.c_first[i - 1] += h;
            data.c_inertia[i - 1] += inertia;
        }
    }
    data.mass = m;
    m
}

/// Forward dynamics: joint accelerations produced by torques `tau` at (q, v), solving
/// M(q)·a = tau − h(q, v) by Cholesky. M is positive definite for every q (armature makes
/// it so even at singular poses), so the factorisation cannot fail for a finite state;
/// a non-finite state gives non-finite accelerations, which callers check.
pub fn forward_dynamics(model: &Model, data: &mut Data, q: &Vec6, v: &Vec6, tau: &Vec6) -> Vec6 {
    let rhs = tau - bias_torque(model, data, q, v);
    let m = mass_matrix(model, data, q);
    solve_spd(&m, &rhs)
}

/// Solves M x = b for a symmetric positive definite 6×6 M by an unrolled Cholesky
/// factorisation (returns NaN when M is not positive definite).
#[inline]
pub fn solve_spd(m: &Mat6, b: &Vec6) -> Vec6 {
    let mut l = [[0.0f64; NJ]; NJ];
    for j in 0..NJ {
        let mut d = m[(j, j)];
        for k in 0..j {
            d -= l[j][k] * l[j][k];
        }
        let d = d.sqrt();
        l[j][j] = d;
        let inv = 1.0 / d;
        for i in (j + 1)..NJ {
            let mut s = m[(i, j)];
            for k in 0..j {
                s -= l[i][k] * l[j][k];
            }
            l[i][j] = s * inv;
        }
    }
    let mut y = [0.0f64; NJ];
    for i in 0..NJ {
        let mut s = b[i];
        for k in 0..i {
            s -= l[i][k] * y[k];
        }
        y[i] = s / l[i][i];
    }
    let mut x = Vec6::zeros();
    for i in (0..NJ).rev() {
        let mut s = y[i];
        for k in (i + 1)..NJ {
            s -= l[k][i] * x[k];
        }
        x[i] = s / l[i][i];
    }
    x
}
