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
//!
//! Speed: the rotation between consecutive joint frames is Rx(α)·Rz(q) (DH), so it is
//! applied as two plane rotations (8 multiplications per vector, about 30 per symmetric
//! inertia) instead of general 3×3 products.

use nalgebra::Vector3;

use crate::model::{Model, NJ};
use crate::{Mat6, Vec3, Vec6};

/// The rotation from a joint frame to its parent: Rx(α)·Rz(q), stored as the cosines and
/// sines of both angles.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct JointRotation {
    c: f64,
    s: f64,
    ca: f64,
    sa: f64,
}

impl JointRotation {
    const IDENTITY: JointRotation = JointRotation {
        c: 1.0,
        s: 0.0,
        ca: 1.0,
        sa: 0.0,
    };

    #[inline(always)]
    fn new(twist: (f64, f64), q: f64) -> Self {
        let (s, c) = q.sin_cos();
        JointRotation {
            c,
            s,
            ca: twist.0,
            sa: twist.1,
        }
    }

    /// Child coordinates → parent coordinates: Rx(α)·Rz(q)·x.
    #[inline(always)]
    fn in_parent(&self, x: &Vec3) -> Vec3 {
        let x0 = self.c * x.x - self.s * x.y;
        let y0 = self.s * x.x + self.c * x.y;
        Vector3::new(
            x0,
            self.ca * y0 - self.sa * x.z,
            self.sa * y0 + self.ca * x.z,
        )
    }

    /// Parent coordinates → child coordinates: Rz(q)ᵀ·Rx(α)ᵀ·x.
    #[inline(always)]
    fn in_child(&self, x: &Vec3) -> Vec3 {
        let y0 = self.ca * x.y + self.sa * x.z;
        let z0 = -self.sa * x.y + self.ca * x.z;
        Vector3::new(self.c * x.x + self.s * y0, -self.s * x.x + self.c * y0, z0)
    }

    /// R·I·Rᵀ for a symmetric I stored as (xx, yy, zz, xy, xz, yz).
    #[inline(always)]
    fn inertia_to_parent(&self, i: &Sym3) -> Sym3 {
        let (c, s) = (self.c, self.s);
        // About z by q.
        let (cc, ss, cs) = (c * c, s * s, c * s);
        let xx = cc * i.xx - 2.0 * cs * i.xy + ss * i.yy;
        let yy = ss * i.xx + 2.0 * cs * i.xy + cc * i.yy;
        let xy = cs * (i.xx - i.yy) + (cc - ss) * i.xy;
        let xz = c * i.xz - s * i.yz;
        let yz = s * i.xz + c * i.yz;
        let zz = i.zz;
        // About x by α.
        let (c, s) = (self.ca, self.sa);
        let (cc, ss, cs) = (c * c, s * s, c * s);
        Sym3 {
            xx,
            yy: cc * yy - 2.0 * cs * yz + ss * zz,
            zz: ss * yy + 2.0 * cs * yz + cc * zz,
            xy: c * xy - s * xz,
            xz: s * xy + c * xz,
            yz: cs * (yy - zz) + (cc - ss) * yz,
        }
    }
}

/// A symmetric 3×3 matrix.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct Sym3 {
    xx: f64,
    yy: f64,
    zz: f64,
    xy: f64,
    xz: f64,
    yz: f64,
}

impl Sym3 {
    #[inline(always)]
    fn from_matrix(m: &crate::Mat3) -> Sym3 {
        Sym3 {
            xx: m[(0, 0)],
            yy: m[(1, 1)],
            zz: m[(2, 2)],
            xy: m[(0, 1)],
            xz: m[(0, 2)],
            yz: m[(1, 2)],
        }
    }

    #[inline(always)]
    fn mul(&self, v: &Vec3) -> Vec3 {
        Vector3::new(
            self.xx * v.x + self.xy * v.y + self.xz * v.z,
            self.xy * v.x + self.yy * v.y + self.yz * v.z,
            self.xz * v.x + self.yz * v.y + self.zz * v.z,
        )
    }

    #[inline(always)]
    fn add(&mut self, o: &Sym3) {
        self.xx += o.xx;
        self.yy += o.yy;
        self.zz += o.zz;
        self.xy += o.xy;
        self.xz += o.xz;
        self.yz += o.yz;
    }
}

/// Scratch space shared by the algorithms. Create it once per model and reuse it.
#[derive(Debug, Clone)]
pub struct Data {
    rot: [JointRotation; NJ],
    moment: [Vec3; NJ],
    force: [Vec3; NJ],
    c_mass: [f64; NJ],
    c_first: [Vec3; NJ],
    c_inertia: [Sym3; NJ],
    inertia: [Sym3; NJ],
}

impl Data {
    /// Scratch space for `model` (caches its bodies' inertias in symmetric form).
    pub fn new(model: &Model) -> Self {
        let mut d = Self::default();
        for (i, b) in model.bodies().iter().enumerate() {
            d.inertia[i] = Sym3::from_matrix(&b.inertia_origin);
        }
        d
    }
}

impl Default for Data {
    fn default() -> Self {
        let z = Vec3::zeros();
        Data {
            rot: [JointRotation::IDENTITY; NJ],
            moment: [z; NJ],
            force: [z; NJ],
            c_mass: [0.0; NJ],
            c_first: [z; NJ],
            c_inertia: [Sym3::default(); NJ],
            inertia: [Sym3::default(); NJ],
        }
    }
}

/// Updates the joint rotations for configuration q (and the inertia cache, should the data
/// have been built for another model).
#[inline(always)]
fn update_rotations(model: &Model, data: &mut Data, q: &Vec6) {
    for (i, body) in model.bodies().iter().enumerate() {
        data.rot[i] = JointRotation::new(body.twist, q[i]);
        data.inertia[i] = Sym3::from_matrix(&body.inertia_origin);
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
    rnea_at_rotations(model, data, v, a, gravity)
}

/// RNEA body, with `data.rot` already set for the configuration.
#[inline(always)]
fn rnea_at_rotations(model: &Model, data: &mut Data, v: &Vec6, a: &Vec6, gravity: &Vec3) -> Vec6 {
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
        let mut w = e.in_child(&w_p);
        w.z += qd;
        let vel = e.in_child(&(v_p - r.cross(&w_p)));
        // w × (z q̇) and vel × (z q̇), written out.
        let mut dw = e.in_child(&dw_p) + Vector3::new(w.y * qd, -w.x * qd, 0.0);
        dw.z += a[i];
        let dv = e.in_child(&(dv_p - r.cross(&dw_p))) + Vector3::new(vel.y * qd, -vel.x * qd, 0.0);
        // Body wrench f = I·a + v ×* (I·v), with the inertia at the joint-frame origin.
        let h = &b.first_moment;
        let inertia = &data.inertia[i];
        let ang_mom = inertia.mul(&w) + h.cross(&vel);
        let lin_mom = vel * b.mass + w.cross(h);
        data.moment[i] = inertia.mul(&dw) + h.cross(&dv) + w.cross(&ang_mom) + vel.cross(&lin_mom);
        data.force[i] = dv * b.mass + dw.cross(h) + w.cross(&lin_mom);
        w_p = w;
        v_p = vel;
        dw_p = dw;
        dv_p = dv;
    }
    let mut tau = Vec6::zeros();
    for i in (0..NJ).rev() {
        tau[i] = data.moment[i].z + model.links()[i].armature * a[i];
        if i > 0 {
            let e = &data.rot[i];
            let f = e.in_parent(&data.force[i]);
            let n = e.in_parent(&data.moment[i]) + bodies[i].placement_pos.cross(&f);
            data.force[i - 1] += f;
            data.moment[i - 1] += n;
        }
    }
    if model.friction() {
        tau + model.friction_torque(v)
    } else {
        tau
    }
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

/// Joint-space mass matrix M(q) by the composite-rigid-body algorithm, armature included.
pub fn mass_matrix(model: &Model, data: &mut Data, q: &Vec6) -> Mat6 {
    update_rotations(model, data, q);
    mass_matrix_at_rotations(model, data)
}

/// CRBA body, with `data.rot` already set for the configuration.
///
/// Two passes: the composite inertias first, then the axis wrenches of all bodies carried
/// down one level at a time. The per-body chains are independent, so interleaving them
/// (instead of finishing one body's chain before the next) lets the CPU overlap them; the
/// first version was latency-bound.
#[inline(always)]
fn mass_matrix_at_rotations(model: &Model, data: &mut Data) -> Mat6 {
    let bodies = model.bodies();
    for i in 0..NJ {
        data.c_mass[i] = bodies[i].mass;
        data.c_first[i] = bodies[i].first_moment;
        data.c_inertia[i] = data.inertia[i];
    }
    for i in (1..NJ).rev() {
        // Composite inertia to the parent frame: rotate, then the parallel-axis theorem
        // I' = I − [r][h] − [h][r] − m[r][r], with [a][b] = b aᵀ − (a·b) 1.
        let e = &data.rot[i];
        let mass = data.c_mass[i];
        let r = &bodies[i].placement_pos;
        let h_rot = e.in_parent(&data.c_first[i]);
        let mut ip = e.inertia_to_parent(&data.c_inertia[i]);
        let diag = 2.0 * r.dot(&h_rot) + mass * r.dot(r);
        let mr = r * mass;
        ip.xx += diag - 2.0 * h_rot.x * r.x - mr.x * r.x;
        ip.yy += diag - 2.0 * h_rot.y * r.y - mr.y * r.y;
        ip.zz += diag - 2.0 * h_rot.z * r.z - mr.z * r.z;
        ip.xy -= h_rot.x * r.y + r.x * h_rot.y + mr.x * r.y;
        ip.xz -= h_rot.x * r.z + r.x * h_rot.z + mr.x * r.z;
        ip.yz -= h_rot.y * r.z + r.y * h_rot.z + mr.y * r.z;
        data.c_mass[i - 1] += mass;
        data.c_first[i - 1] += h_rot + mr;
        data.c_inertia[i - 1].add(&ip);
    }
    let mut m = Mat6::zeros();
    // Wrench that accelerates composite body i about its own axis: I·(z, 0).
    let n = &mut data.moment;
    let f = &mut data.force;
    for i in 0..NJ {
        let ic = &data.c_inertia[i];
        let h = &data.c_first[i];
        n[i] = Vector3::new(ic.xz, ic.yz, ic.zz);
        f[i] = Vector3::new(-h.y, h.x, 0.0);
        m[(i, i)] = ic.zz + model.links()[i].armature;
    }
    // Carry every wrench down to each ancestor's axis, one level at a time.
    for j in (0..NJ - 1).rev() {
        let e = &data.rot[j + 1];
        let r = &bodies[j + 1].placement_pos;
        for i in (j + 1)..NJ {
            let f_p = e.in_parent(&f[i]);
            n[i] = e.in_parent(&n[i]) + r.cross(&f_p);
            f[i] = f_p;
            m[(i, j)] = n[i].z;
            m[(j, i)] = n[i].z;
        }
    }
    m
}

/// Forward dynamics: joint accelerations produced by torques `tau` at (q, v), solving
/// M(q)·a = tau − h(q, v) by Cholesky. M is positive definite for every q (armature makes
/// it so even at singular poses), so the factorisation cannot fail for a finite state;
/// a non-finite state gives non-finite accelerations, which callers check.
pub fn forward_dynamics(model: &Model, data: &mut Data, q: &Vec6, v: &Vec6, tau: &Vec6) -> Vec6 {
    update_rotations(model, data, q);
    let rhs = tau - rnea_at_rotations(model, data, v, &Vec6::zeros(), &model.gravity());
    let m = mass_matrix_at_rotations(model, data);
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
