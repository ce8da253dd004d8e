//! Fixed-step classical Runge–Kutta (RK4) for the second-order system q̈ = f(t, q, q̇).

use crate::Vec6;

/// One RK4 step of size h from (t, q, v); `accel(t, q, v)` returns q̈.
#[inline]
pub fn rk4_step<F>(t: f64, h: f64, q: &Vec6, v: &Vec6, mut accel: F) -> (Vec6, Vec6)
where
    F: FnMut(f64, &Vec6, &Vec6) -> Vec6,
{
    let half = 0.5 * h;
    let a1 = accel(t, q, v);
    let q2 = q + v * half;
    let v2 = v + a1 * half;
    let a2 = accel(t + half, &q2, &v2);
    let q3 = q + v2 * half;
    let v3 = v + a2 * half;
    let a3 = accel(t + half, &q3, &v3);
    let q4 = q + v3 * h;
    let v4 = v + a3 * h;
    let a4 = accel(t + h, &q4, &v4);
    let sixth = h / 6.0;
    let q_next = q + (v + (v2 + v3) * 2.0 + v4) * sixth;
    let v_next = v + (a1 + (a2 + a3) * 2.0 + a4) * sixth;
    (q_next, v_next)
}

/// Integrates over [t, t + h] with `substeps` equal RK4 steps. `accel(t_mid, t, q, v)` is
/// also given the midpoint t_mid of the substep being taken, so that a piecewise-constant
/// input (the fault window) can switch at substep boundaries instead of inside a stage:
/// an edge on a boundary is then integrated exactly. (The plant takes its substeps itself,
/// to stop at its events: `crate::plant`.)
#[inline]
pub fn rk4<F>(t: f64, h: f64, substeps: usize, q: &mut Vec6, v: &mut Vec6, mut accel: F)
where
    F: FnMut(f64, f64, &Vec6, &Vec6) -> Vec6,
{
    let n = substeps.max(1);
    let dt = h / n as f64;
    for k in 0..n {
        let tk = t + dt * k as f64;
        let mid = tk + 0.5 * dt;
        let (qn, vn) = rk4_step(tk, dt, q, v, |ts, qs, vs| accel(mid, ts, qs, vs));
        *q = qn;
        *v = vn;
    }
}
