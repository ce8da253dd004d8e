//! Spatial (6-D) vector algebra in Featherstone's convention, used by the world-frame
//! derivative algorithm: a motion vector is (ω, v_O), a force vector is (n_O, f), both
//! about the same origin O; entries 0..3 are angular, 3..6 linear.

use crate::model::skew;
use crate::{Mat3, Mat6, Vec3, Vec6};

#[inline(always)]
fn ang(x: &Vec6) -> Vec3 {
    x.fixed_rows::<3>(0).into_owned()
}

#[inline(always)]
fn lin(x: &Vec6) -> Vec3 {
    x.fixed_rows::<3>(3).into_owned()
}

#[inline(always)]
fn join(a: Vec3, l: Vec3) -> Vec6 {
    Vec6::new(a.x, a.y, a.z, l.x, l.y, l.z)
}

/// Motion cross product m1 × m2 (the derivative of a motion vector moving with m1).
#[inline(always)]
pub fn cross_motion(m1: &Vec6, m2: &Vec6) -> Vec6 {
    let (w1, v1, w2, v2) = (ang(m1), lin(m1), ang(m2), lin(m2));
    join(w1.cross(&w2), w1.cross(&v2) + v1.cross(&w2))
}

/// Force cross product m ×* f.
#[inline(always)]
pub fn cross_force(m: &Vec6, f: &Vec6) -> Vec6 {
    let (w, v, n, fl) = (ang(m), lin(m), ang(f), lin(f));
    join(w.cross(&n) + v.cross(&fl), w.cross(&fl))
}

/// Matrix of x ↦ m × x.
#[inline(always)]
pub fn cross_motion_matrix(m: &Vec6) -> Mat6 {
    let sw = skew(&ang(m));
    let sv = skew(&lin(m));
    let mut out = Mat6::zeros();
    out.fixed_view_mut::<3, 3>(0, 0).copy_from(&sw);
    out.fixed_view_mut::<3, 3>(3, 3).copy_from(&sw);
    out.fixed_view_mut::<3, 3>(3, 0).copy_from(&sv);
    out
}

/// Matrix of x ↦ x ×* h for a fixed force h (Pinocchio's "force cross matrix" up to sign).
#[inline(always)]
pub fn force_action_matrix(h: &Vec6) -> Mat6 {
    let sn = -skew(&ang(h));
    let sf = -skew(&lin(h));
    let mut out = Mat6::zeros();
    out.fixed_view_mut::<3, 3>(0, 0).copy_from(&sn);
    out.fixed_view_mut::<3, 3>(0, 3).copy_from(&sf);
    out.fixed_view_mut::<3, 3>(3, 0).copy_from(&sf);
    out
}

/// 6×6 spatial inertia about the origin from mass, first moment h = m·c and rotational
/// inertia about the origin, all in the same axes.
#[inline(always)]
pub fn inertia_matrix(mass: f64, first_moment: &Vec3, inertia_origin: &Mat3) -> Mat6 {
    let sh = skew(first_moment);
    let mut out = Mat6::zeros();
    out.fixed_view_mut::<3, 3>(0, 0).copy_from(inertia_origin);
    out.fixed_view_mut::<3, 3>(0, 3).copy_from(&sh);
    out.fixed_view_mut::<3, 3>(3, 0).copy_from(&sh.transpose());
    out.fixed_view_mut::<3, 3>(3, 3)
        .copy_from(&(Mat3::identity() * mass));
    out
}
