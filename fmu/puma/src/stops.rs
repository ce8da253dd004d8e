//! The mechanical stops at the Table 1 position limits: rigid, inelastic, unilateral
//! contacts. One law, used by co-simulation ([`crate::plant`], which locates every contact
//! and release inside its RK4 step) and by model exchange ([`crate::hybrid`], where the
//! importer's solver locates them as state events).
//!
//! Each joint is **free** or **held** on one of its stops ±q_max; σ_j = +1 on the upper stop,
//! −1 on the lower. With the joints L held and the rest F free:
//!
//! - **Held dynamics.** q̈_L = 0 and M_FF q̈_F = (τ − h)_F; the stops supply the torque
//!   τ_stop = M q̈ + h − τ on L (0 on free joints), so M q̈ + h = τ + τ_stop holds in full.
//!   The magnitude λ_j = −σ_j τ_stop,j is positive while the stop pushes.
//! - **Impact.** A stop acts on its own joint only, by an impulse. All joints in contact C
//!   (those held and those at or past a stop) take their impulses together:
//!   q̇⁺ = q̇⁻ + M⁻¹ E_C ι with ι_j = −σ_j p_j. The separating velocities w_j = −σ_j q̇_j
//!   and the impulse magnitudes p solve the linear complementarity problem
//!   w⁺ = w⁻ + A p ≥ 0, p ≥ 0, w⁺ᵀp = 0, with A = Σ (M⁻¹)_CC Σ positive definite (so the
//!   solution is unique). Restitution is 0: a joint that takes an impulse ends at rest on
//!   its stop; one that the others' impulses carry away from its stop leaves it. The
//!   generalized momentum M q̇ changes only on the joints in contact, by the impulses, and the
//!   kinetic energy changes by −½ pᵀA p ≤ 0. (Zeroing the one velocity component instead
//!   balances no momentum and can even add energy through the coupling.)
//! - **Contact torques.** The joints that rest in contact after the impact solve the same
//!   problem one derivative up: separating accelerations α = α⁰ + A_R λ ≥ 0, λ ≥ 0,
//!   αᵀλ = 0, α⁰ those with no stop torque. Joints with λ > 0 are held, the rest are free.
//! - **Release.** A held joint leaves when its stop would have to pull (λ < 0).
//!
//! **Events.** Two indicators per joint, each positive between events:
//! - a free joint: q_max + ε − q and q + q_max + ε. The contact margin ε lets a joint pass
//!   its stop by ε before the event finds it; [`resolve`] puts it back on the stop, so the
//!   indicator of a joint on its stop that is free (just released, or resting with no
//!   torque) is ε, never identically 0, and an importer's root finder starts clean;
//! - a held joint: λ + δ in place of the indicator of its stop. The release margin δ (a
//!   hysteresis) keeps the indicator ≥ δ right after a joint is held, however light the
//!   contact, and a release happens once the stop would pull with δ.
//!
//! [`resolve`] does nothing while every indicator is positive, and leaves every indicator
//! positive: a switch never triggers another at once, and the stops change only when an
//! indicator says so, at state events, time events and input changes alike.

use crate::dynamics::{Data, bias_torque, forward_dynamics, mass_matrix, solve_spd};
use crate::model::{Model, NJ};
use crate::{Mat6, Vec6};

/// What a joint's stop is doing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Stop {
    /// Moving freely.
    #[default]
    Free,
    /// Held on +q_max.
    Upper,
    /// Held on −q_max.
    Lower,
}

impl Stop {
    /// As a byte, for saved states.
    pub fn code(self) -> u8 {
        match self {
            Stop::Free => 0,
            Stop::Upper => 1,
            Stop::Lower => 2,
        }
    }
    /// From [`Stop::code`].
    pub fn from_code(c: u8) -> Option<Stop> {
        Some(match c {
            0 => Stop::Free,
            1 => Stop::Upper,
            2 => Stop::Lower,
            _ => return None,
        })
    }
    /// σ: +1 on the upper stop, −1 on the lower, 0 free.
    pub fn side(self) -> f64 {
        match self {
            Stop::Free => 0.0,
            Stop::Upper => 1.0,
            Stop::Lower => -1.0,
        }
    }
}

/// The stops of the six joints.
pub type Stops = [Stop; NJ];

/// Contact margin ε, rad: a free joint's event is found this far past its stop.
pub const CONTACT_MARGIN: f64 = 1e-10;
/// Release margin δ, N·m: a held joint leaves once its stop would pull with this torque.
pub const RELEASE_MARGIN: f64 = 1e-9;
/// Number of event indicators (two per joint).
pub const INDICATORS: usize = 2 * NJ;

/// Whether any joint is held.
#[inline]
pub fn any_held(stops: &Stops) -> bool {
    stops.iter().any(|s| *s != Stop::Free)
}

/// q̈ with the held joints held (forward dynamics when none is).
#[inline]
pub fn acceleration(
    model: &Model,
    data: &mut Data,
    q: &Vec6,
    v: &Vec6,
    tau: &Vec6,
    stops: &Stops,
) -> Vec6 {
    if any_held(stops) {
        held_dynamics(model, data, q, v, tau, stops).0
    } else {
        forward_dynamics(model, data, q, v, tau)
    }
}

/// q̈ and the torque the stops supply (0 on free joints).
#[inline]
pub fn dynamics(
    model: &Model,
    data: &mut Data,
    q: &Vec6,
    v: &Vec6,
    tau: &Vec6,
    stops: &Stops,
) -> (Vec6, Vec6) {
    if any_held(stops) {
        held_dynamics(model, data, q, v, tau, stops)
    } else {
        (forward_dynamics(model, data, q, v, tau), Vec6::zeros())
    }
}

/// M with the held rows and columns replaced by the identity: solving with it gives
/// M_FF⁻¹ on the free rows and 0 on the held ones (for right-hand sides zero there).
pub fn held_matrix(m: &Mat6, held: &[bool; NJ]) -> Mat6 {
    let mut out = *m;
    for i in 0..NJ {
        if held[i] {
            for k in 0..NJ {
                out[(i, k)] = 0.0;
                out[(k, i)] = 0.0;
            }
            out[(i, i)] = 1.0;
        }
    }
    out
}

/// q̈ with the joints `stops` holds kept still (q̈_L = 0), and the torque their stops supply.
pub fn held_dynamics(
    model: &Model,
    data: &mut Data,
    q: &Vec6,
    v: &Vec6,
    tau: &Vec6,
    stops: &Stops,
) -> (Vec6, Vec6) {
    let held: [bool; NJ] = core::array::from_fn(|i| stops[i] != Stop::Free);
    let m = mass_matrix(model, data, q);
    let h = bias_torque(model, data, q, v);
    let mut rhs = tau - h;
    for i in 0..NJ {
        if held[i] {
            rhs[i] = 0.0;
        }
    }
    let qdd = solve_spd(&held_matrix(&m, &held), &rhs);
    let full = m * qdd + h - tau;
    let stop = Vec6::from_fn(|i, _| if held[i] { full[i] } else { 0.0 });
    (qdd, stop)
}

/// The event indicators at (q, τ_stop): for joint j, entries 2j (upper stop) and 2j + 1
/// (lower stop), as the module docs give them.
#[inline]
pub fn indicators(
    qmax: &[f64; NJ],
    q: &Vec6,
    stop_torque: &Vec6,
    stops: &Stops,
) -> [f64; INDICATORS] {
    let mut z = [0.0; INDICATORS];
    for j in 0..NJ {
        let up = qmax[j] + CONTACT_MARGIN - q[j];
        let lo = q[j] + qmax[j] + CONTACT_MARGIN;
        let (u, l) = match stops[j] {
            Stop::Free => (up, lo),
            Stop::Upper => (RELEASE_MARGIN - stop_torque[j], lo),
            Stop::Lower => (up, RELEASE_MARGIN + stop_torque[j]),
        };
        z[2 * j] = u;
        z[2 * j + 1] = l;
    }
    z
}

/// The smallest indicator that needs no dynamics: those of the free joints (+∞ if none).
#[inline]
pub fn free_margin(qmax: &[f64; NJ], q: &Vec6, stops: &Stops) -> f64 {
    let mut m = f64::INFINITY;
    for j in 0..NJ {
        if stops[j] == Stop::Free {
            m = m
                .min(qmax[j] + CONTACT_MARGIN - q[j])
                .min(q[j] + qmax[j] + CONTACT_MARGIN);
        }
    }
    m
}

/// The smallest event indicator at (q, q̇) with torque τ (dynamics only when a joint is held).
#[inline]
pub fn min_indicator(
    model: &Model,
    data: &mut Data,
    q: &Vec6,
    v: &Vec6,
    tau: &Vec6,
    stops: &Stops,
) -> f64 {
    let qmax = &model.limits().position;
    if !any_held(stops) {
        return free_margin(qmax, q, stops);
    }
    let (_, s) = held_dynamics(model, data, q, v, tau, stops);
    indicators(qmax, q, &s, stops)
        .into_iter()
        .fold(f64::INFINITY, f64::min)
}

/// What [`resolve`] did.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Resolution {
    /// Whether q or q̇ changed (a joint put back on its stop, an impact).
    pub changed: bool,
    /// The generalized impulses of the stops, ι = M (q̇⁺ − q̇⁻), N·m·s (0 off contact).
    pub impulse: Vec6,
    /// The change of kinetic energy at the impact, J (never positive).
    pub energy_change: f64,
}

/// The joints in contact at one instant: indices, sides σ, and A = Σ (M⁻¹)_CC Σ.
struct Contacts {
    /// Joint of each contact (the first `n` entries).
    joint: [usize; NJ],
    /// σ of each contact.
    side: [f64; NJ],
    /// Number of contacts.
    n: usize,
    /// Columns of M⁻¹ for the contacts.
    minv: [Vec6; NJ],
    /// A on the leading n × n block, the identity past it.
    coupling: Mat6,
}

impl Contacts {
    /// Separating velocities (or accelerations) −σ x_C of a joint vector x.
    fn separating(&self, x: &Vec6) -> Vec6 {
        Vec6::from_fn(|a, _| {
            if a < self.n {
                -self.side[a] * x[self.joint[a]]
            } else {
                0.0
            }
        })
    }
}

/// The event law at one instant: when an indicator is not positive, the joints in contact
/// (held, or at or past a stop) are put on their stops, take their impulses together and
/// are held or released by their contact torques (module docs); `tau` is the torque acting
/// at that instant. Does nothing while every indicator is positive.
///
/// A contact that the impact leaves separating so slowly that its acceleration brings it
/// back within the contact margin (w⁺² ≤ 2 |α| ε, α < 0) is kept on its stop with the rest
/// (its separating velocity is then constrained to 0, not ≥ 0): the model cannot resolve a
/// flight shorter than its margin, and without this rule two stops coupled through the
/// mass matrix would pass such micro-bounces back and forth without end.
pub fn resolve(
    model: &Model,
    data: &mut Data,
    q: &mut Vec6,
    v: &mut Vec6,
    tau: &Vec6,
    stops: &mut Stops,
) -> Resolution {
    if min_indicator(model, data, q, v, tau, stops) > 0.0 {
        return Resolution::default();
    }
    let qmax = model.limits().position;
    let mut changed = false;
    // The joints in contact, their sides, and the free ones put back on their stops.
    let mut c = Contacts {
        joint: [0; NJ],
        side: [0.0; NJ],
        n: 0,
        minv: [Vec6::zeros(); NJ],
        coupling: Mat6::identity(),
    };
    for j in 0..NJ {
        let s = match stops[j] {
            Stop::Free if q[j] >= qmax[j] => 1.0,
            Stop::Free if q[j] <= -qmax[j] => -1.0,
            Stop::Free => continue,
            held => held.side(),
        };
        if q[j] != s * qmax[j] {
            q[j] = s * qmax[j];
            changed = true;
        }
        c.joint[c.n] = j;
        c.side[c.n] = s;
        c.n += 1;
    }
    let n = c.n;
    let m = mass_matrix(model, data, q);
    for a in 0..n {
        let mut e = Vec6::zeros();
        e[c.joint[a]] = 1.0;
        c.minv[a] = solve_spd(&m, &e);
    }
    for a in 0..n {
        for b in 0..n {
            c.coupling[(a, b)] = c.side[a] * c.side[b] * c.minv[b][c.joint[a]];
        }
    }
    let w_minus = c.separating(v);
    let v_minus = *v;
    // Impact, then contact torques; contacts that would only bounce within the margin join
    // the resting ones as bilateral and the impact is solved again (at most n times).
    let mut bilateral = [false; NJ];
    let (mut p, mut resting, mut lambda): (Vec6, [bool; NJ], Vec6);
    loop {
        p = complementarity(&c.coupling, &w_minus, n, &bilateral);
        *v = v_minus;
        for a in 0..n {
            *v -= c.minv[a] * (c.side[a] * p[a]);
        }
        let w = c.separating(v);
        resting = core::array::from_fn(|a| a < n && (bilateral[a] || p[a] > 0.0 || w[a] <= 0.0));
        for a in 0..n {
            if resting[a] {
                v[c.joint[a]] = 0.0;
            }
        }
        // Contact torques of the resting contacts: α = α⁰ + A λ ≥ 0, λ ≥ 0, αᵀλ = 0.
        let h = bias_torque(model, data, q, v);
        let alpha0 = c.separating(&solve_spd(&m, &(tau - h)));
        let rest_matrix = held_matrix(&c.coupling, &core::array::from_fn(|a| !resting[a]));
        let rest_alpha = Vec6::from_fn(|a, _| if resting[a] { alpha0[a] } else { 0.0 });
        lambda = complementarity(&rest_matrix, &rest_alpha, n, &[false; NJ]);
        let alpha = alpha0 + c.coupling * lambda;
        let mut more = false;
        for a in 0..n {
            if !resting[a] && alpha[a] < 0.0 && w[a] * w[a] <= 2.0 * -alpha[a] * CONTACT_MARGIN {
                bilateral[a] = true;
                more = true;
            }
        }
        if !more {
            break;
        }
    }
    let mut impulse = Vec6::zeros();
    let mut energy_change = 0.0;
    if p.iter().any(|&x| x != 0.0) {
        for a in 0..n {
            impulse[c.joint[a]] = -c.side[a] * p[a];
        }
        energy_change = -0.5 * p.dot(&(c.coupling * p));
    }
    if *v != v_minus {
        changed = true;
    }
    for a in 0..n {
        let j = c.joint[a];
        stops[j] = match (resting[a] && lambda[a] > 0.0, c.side[a] > 0.0) {
            (false, _) => Stop::Free,
            (true, true) => Stop::Upper,
            (true, false) => Stop::Lower,
        };
    }
    Resolution {
        changed,
        impulse,
        energy_change,
    }
}

/// Solves the (mixed) linear complementarity problem w = b + A x on the leading n × n block
/// (n ≤ 6) of a positive definite A: w_i = 0 where `bilateral` (x_i of either sign), and
/// w ≥ 0, x ≥ 0, wᵀx = 0 elsewhere; the solution is unique. Every active set is tried,
/// fewest active first, and the first one that holds exactly is taken, else the one that
/// misses by the least (rounding at a degenerate contact). Entries past n are 0.
pub fn complementarity(a: &Mat6, b: &Vec6, n: usize, bilateral: &[bool; NJ]) -> Vec6 {
    let mut best = Vec6::zeros();
    let mut best_miss = f64::INFINITY;
    let scale = (0..n).fold(0.0f64, |s, i| s.max(a[(i, i)]));
    let forced = (0..n).fold(0u32, |f, i| if bilateral[i] { f | 1 << i } else { f });
    for active in 0..=n {
        for set in 0u32..(1u32 << n) {
            if set.count_ones() as usize != active || set & forced != forced {
                continue;
            }
            // Rows held at x = 0: not in the active set, or past n.
            let zero: [bool; NJ] = core::array::from_fn(|i| i >= n || (set >> i) & 1 == 0);
            let mut rhs = -b;
            for i in 0..NJ {
                if zero[i] {
                    rhs[i] = 0.0;
                }
            }
            let x = solve_spd(&held_matrix(a, &zero), &rhs);
            let w = b + a * x;
            let mut miss = 0.0f64;
            for i in 0..n {
                miss = if bilateral[i] {
                    miss
                } else if (set >> i) & 1 == 1 {
                    miss.max(-x[i] * scale)
                } else {
                    miss.max(-w[i])
                };
            }
            if miss <= 0.0 {
                return x;
            }
            if miss < best_miss {
                best_miss = miss;
                best = x;
            }
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::rnea;

    fn kinetic(model: &Model, data: &mut Data, q: &Vec6, v: &Vec6) -> f64 {
        0.5 * v.dot(&(mass_matrix(model, data, q) * v))
    }

    #[test]
    fn the_complementarity_problem_is_solved_exactly() {
        // Hand-checked 2×2: A = [[2, 1], [1, 2]], b = (−1, 1): only the first contact pushes,
        // x = (0.5, 0), w = (0, 1.5).
        let mut a = Mat6::identity();
        a[(0, 0)] = 2.0;
        a[(0, 1)] = 1.0;
        a[(1, 0)] = 1.0;
        a[(1, 1)] = 2.0;
        let b = Vec6::new(-1.0, 1.0, 0.0, 0.0, 0.0, 0.0);
        let x = complementarity(&a, &b, 2, &[false; NJ]);
        assert!(
            (x - Vec6::new(0.5, 0.0, 0.0, 0.0, 0.0, 0.0)).amax() < 1e-15,
            "{x}"
        );
        // Both approaching: x = A⁻¹(1, 1) = (1/3, 1/3).
        let x = complementarity(
            &a,
            &Vec6::new(-1.0, -1.0, 0.0, 0.0, 0.0, 0.0),
            2,
            &[false; NJ],
        );
        assert!((x - Vec6::new(1.0 / 3.0, 1.0 / 3.0, 0.0, 0.0, 0.0, 0.0)).amax() < 1e-15);
        // Both separating: nothing.
        let x = complementarity(
            &a,
            &Vec6::new(1.0, 1.0, 0.0, 0.0, 0.0, 0.0),
            2,
            &[false; NJ],
        );
        assert_eq!(x, Vec6::zeros());
    }

    #[test]
    fn an_impact_stops_the_joint_balances_momentum_and_loses_energy() {
        let model = Model::puma560();
        let mut data = Data::new(&model);
        let qmax = model.limits().position;
        let mut q = Vec6::new(0.3, 0.9, qmax[2] + 2.0 * CONTACT_MARGIN, 0.4, 0.8, -0.2);
        let mut v = Vec6::new(0.1, -0.4, 1.2, -0.3, 0.5, 0.2);
        let v0 = v;
        let mut stops = [Stop::Free; NJ];
        let tau = rnea(&model, &mut data, &q, &Vec6::zeros(), &Vec6::zeros());
        let r = resolve(&model, &mut data, &mut q, &mut v, &tau, &mut stops);
        assert!(r.changed);
        assert_eq!(q[2], qmax[2]);
        assert_eq!(v[2], 0.0);
        // M Δq̇ = ι e_3: the momentum changes on joint 3 only, by the impulse.
        let m = mass_matrix(&model, &mut data, &q);
        let dp = m * (v - v0);
        for i in 0..NJ {
            let want = if i == 2 { r.impulse[2] } else { 0.0 };
            assert!((dp[i] - want).abs() < 1e-12, "{i}: {} vs {want}", dp[i]);
        }
        assert!(r.impulse[2] < 0.0, "the upper stop pushes down");
        // The other joints' velocities moved by ι (M⁻¹)_j3 through the coupling.
        assert!((v - v0).amax() > 1e-3);
        let de = kinetic(&model, &mut data, &q, &v) - kinetic(&model, &mut data, &q, &v0);
        assert!(
            de < 0.0 && (de - r.energy_change).abs() < 1e-12,
            "{de} {}",
            r.energy_change
        );
    }

    #[test]
    fn a_resting_joint_is_held_while_pushed_and_released_when_pulled() {
        let model = Model::puma560();
        let mut data = Data::new(&model);
        let qmax = model.limits().position;
        let mut q = Vec6::new(0.3, 0.9, qmax[2], 0.4, 0.8, -0.2);
        let mut v = Vec6::zeros();
        let mut stops = [Stop::Free; NJ];
        // A free joint exactly on its stop is at margin ε: nothing to resolve.
        let mut push = Vec6::zeros();
        push[2] = 150.0;
        assert!((free_margin(&qmax, &q, &stops) - CONTACT_MARGIN).abs() < 1e-15);
        assert!(!resolve(&model, &mut data, &mut q, &mut v, &push, &mut stops).changed);
        assert_eq!(stops[2], Stop::Free);
        // Past it, pushed in: held, with a positive indicator.
        q[2] = qmax[2] + 2.0 * CONTACT_MARGIN;
        resolve(&model, &mut data, &mut q, &mut v, &push, &mut stops);
        assert_eq!(stops[2], Stop::Upper);
        assert_eq!(q[2], qmax[2]);
        let (qdd, s) = held_dynamics(&model, &mut data, &q, &v, &push, &stops);
        assert_eq!(qdd[2], 0.0);
        assert!(s[2] < 0.0);
        let z = indicators(&qmax, &q, &s, &stops);
        assert!(z.iter().all(|&x| x > 0.0), "{z:?}");
        // The full equation of motion with the stop torque holds.
        let back = rnea(&model, &mut data, &q, &v, &qdd);
        assert!((back - (push + s)).amax() < 1e-10);
        // Pulled away: the indicator crosses, the joint is released and is then at ε.
        let mut pull = Vec6::zeros();
        pull[2] = -200.0;
        assert!(min_indicator(&model, &mut data, &q, &v, &pull, &stops) < 0.0);
        resolve(&model, &mut data, &mut q, &mut v, &pull, &mut stops);
        assert_eq!(stops[2], Stop::Free);
        let z = min_indicator(&model, &mut data, &q, &v, &pull, &stops);
        assert!((z - CONTACT_MARGIN).abs() < 1e-15, "{z}");
        assert!(forward_dynamics(&model, &mut data, &q, &v, &pull)[2] < 0.0);
    }

    #[test]
    fn simultaneous_impacts_are_solved_together() {
        let model = Model::puma560();
        let mut data = Data::new(&model);
        let qmax = model.limits().position;
        let mut q = Vec6::new(0.3, qmax[1], qmax[2], 0.4, 0.8, -0.2);
        let mut v = Vec6::new(0.0, 0.8, 1.1, 0.0, 0.0, 0.0);
        let v0 = v;
        let mut stops = [Stop::Free; NJ];
        // Joint 3's event finds joint 2 past its stop too, within its margin: both at once.
        q[1] += CONTACT_MARGIN * 0.5;
        q[2] += CONTACT_MARGIN * 2.0;
        let r = resolve(
            &model,
            &mut data,
            &mut q,
            &mut v,
            &Vec6::zeros(),
            &mut stops,
        );
        // Each contact ends at rest or separating, the impulses push, momentum balances.
        for j in [1, 2] {
            assert!(
                v[j] <= 0.0 && r.impulse[j] <= 0.0,
                "{j}: {} {}",
                v[j],
                r.impulse[j]
            );
            assert!(r.impulse[j] == 0.0 || v[j] == 0.0);
        }
        let m = mass_matrix(&model, &mut data, &q);
        let dp = m * (v - v0) - r.impulse;
        assert!(dp.amax() < 1e-12, "{dp}");
        assert!(r.energy_change < 0.0);
    }

    #[test]
    fn a_bounce_shorter_than_the_margin_is_merged_with_the_contact() {
        // Joint 5 rests on its upper stop, pushed in; joint 6 hits its lower stop fast. The
        // impact's coupling would send joint 5 away at a fraction of a µrad/s, to come back
        // within the margin and kick joint 6 off again: both are held instead.
        let model = Model::puma560();
        let mut data = Data::new(&model);
        let qmax = model.limits().position;
        let mut q = Vec6::new(
            0.9,
            3.3,
            4.7,
            -5.2,
            qmax[4],
            -qmax[5] - 2.0 * CONTACT_MARGIN,
        );
        let mut v = Vec6::new(0.0, 0.0, 0.0, 0.0, 0.0, -54.0);
        let mut stops = [Stop::Free; NJ];
        stops[4] = Stop::Upper;
        let tau = Vec6::new(0.0, 0.0, 0.0, 0.0, 54.0, -28.0);
        let r = resolve(&model, &mut data, &mut q, &mut v, &tau, &mut stops);
        assert_eq!((stops[4], stops[5]), (Stop::Upper, Stop::Lower));
        assert_eq!((v[4], v[5]), (0.0, 0.0));
        assert!(r.energy_change < 0.0);
        let m = mass_matrix(&model, &mut data, &q);
        let dp = m * v - m * Vec6::new(0.0, 0.0, 0.0, 0.0, 0.0, -54.0) - r.impulse;
        assert!(dp.amax() < 1e-10, "{dp}");
        let (_, s) = held_dynamics(&model, &mut data, &q, &v, &tau, &stops);
        assert!(indicators(&qmax, &q, &s, &stops).iter().all(|&z| z > 0.0));
    }
}
