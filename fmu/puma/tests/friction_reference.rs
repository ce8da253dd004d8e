//! Friction-on dynamics against roboticstoolbox-python's Puma560 with its own friction, on
//! 450 random states (payloads 0, 2.5, 4 kg; about one velocity in seven exactly zero);
//! data from tests/reference/make_core_reference.py.
//!
//! Conventions. rtb's `Link.friction(q̇)` returns the torque the friction *applies*,
//! −(B·G²·q̇ + |G|·Tc±) with Tc+ for q̇ > 0, Tc− (negative) for q̇ < 0 and 0 at q̇ = 0, and
//! its `rne` subtracts it. [`Model::friction_torque`] returns the torque the actuator must
//! *supply*, +(B·G²·q̇ + |G|·Tc±), and [`rnea`] adds it: the same dynamics, opposite sign of
//! the friction term itself. Both refer motor-side B and Tc to the joint with |G| (the
//! PUMA's gear ratios of joints 1 and 3 are negative), and pick Tc± by the sign of the
//! joint velocity, not the motor velocity.

mod support;

use puma::derivatives::rnea_derivatives;
use puma::dynamics::{forward_dynamics, rnea};
use puma::{Data, Mat6, Model, Vec6};
use support::{Fields, assert_below, read_npy, rel_err, worst_per_payload};

struct Case {
    payload: f64,
    q: Vec6,
    v: Vec6,
    a: Vec6,
    tau: Vec6,
    rtb_rne: Vec6,
    rtb_accel: Vec6,
    rtb_friction: Vec6,
    rtb_viscous: Vec6,
    pin_dv: Mat6,
}

fn cases() -> Vec<Case> {
    let t = read_npy("friction_reference.npy");
    assert!(t.rows >= 450, "need 150 states per payload, got {}", t.rows);
    assert_eq!(t.cols, 1 + 4 * 6 + 4 * 6 + 36);
    (0..t.rows)
        .map(|i| {
            let mut f = Fields::new(t.row(i));
            Case {
                payload: f.take(1)[0],
                q: f.vec6(),
                v: f.vec6(),
                a: f.vec6(),
                tau: f.vec6(),
                rtb_rne: f.vec6(),
                rtb_accel: f.vec6(),
                rtb_friction: f.vec6(),
                rtb_viscous: f.vec6(),
                pin_dv: f.mat6(),
            }
        })
        .collect()
}

/// Worst error per payload of `check` over all cases, friction on.
fn worst(check: impl FnMut(&Model, &mut Data, &Case) -> f64) -> Vec<(f64, f64)> {
    worst_per_payload(
        &cases(),
        |c| c.payload,
        |p| {
            Model::puma560()
                .with_payload(p)
                .unwrap()
                .with_friction(true)
        },
        check,
    )
}

#[test]
fn friction_torque_is_minus_rtb_friction() {
    let model = Model::puma560().with_friction(true);
    let mut zeros = 0;
    let mut worst = 0.0f64;
    for c in cases() {
        let ours = model.friction_torque(&c.v);
        let want = -c.rtb_friction;
        worst = worst.max(rel_err(ours.as_slice(), want.as_slice(), 1.0));
        for i in 0..6 {
            if c.v[i] == 0.0 {
                // No stiction: exactly zero at rest, in both.
                assert_eq!(ours[i], 0.0);
                assert_eq!(c.rtb_friction[i], 0.0);
                zeros += 1;
            } else {
                // Friction always opposes the motion.
                assert!(ours[i] * c.v[i] > 0.0);
            }
        }
        // Our viscous coefficient is rtb's B·G².
        for i in 0..6 {
            let ours = model.links()[i].viscous;
            assert!(
                (ours - c.rtb_viscous[i]).abs() <= 1e-14 * ours,
                "joint {}: B·G² = {ours} vs rtb {}",
                i + 1,
                c.rtb_viscous[i]
            );
        }
    }
    eprintln!("friction_torque vs −rtb.friction: max relative error {worst:.2e}");
    assert!(zeros > 200, "only {zeros} zero velocities in the data");
    assert!(worst <= 1e-14, "{worst:e}");
}

#[test]
fn friction_on_inverse_dynamics_matches_rtb() {
    let errs = worst(|m, d, c| {
        rel_err(
            rnea(m, d, &c.q, &c.v, &c.a).as_slice(),
            c.rtb_rne.as_slice(),
            1e-6,
        )
    });
    assert_below("rnea (friction) vs rtb.rne (friction)", &errs, 1e-9);
    // The friction term is not negligible in these states: without it the error is large.
    let off = worst(|m, d, c| {
        let m = m.with_friction(false);
        rel_err(
            rnea(&m, d, &c.q, &c.v, &c.a).as_slice(),
            c.rtb_rne.as_slice(),
            1e-6,
        )
    });
    for (_, e) in off {
        assert!(e > 1e-2, "friction changes rne by only {e:e}");
    }
}

#[test]
fn friction_on_forward_dynamics_matches_rtb() {
    let errs = worst(|m, d, c| {
        rel_err(
            forward_dynamics(m, d, &c.q, &c.v, &c.tau).as_slice(),
            c.rtb_accel.as_slice(),
            1e-6,
        )
    });
    assert_below("forward_dynamics (friction) vs rtb.accel", &errs, 1e-9);
}

#[test]
fn friction_on_derivatives_add_the_viscous_diagonal() {
    // Viscous friction adds B·G² to ∂τ/∂q̇; Coulomb friction is flat away from q̇ = 0 (and
    // ∂τ/∂q is unchanged). Pinocchio's derivatives carry no friction.
    let dv = worst(|m, d, c| {
        let want = c.pin_dv + Mat6::from_diagonal(&c.rtb_viscous);
        rel_err(
            rnea_derivatives(m, d, &c.q, &c.v, &c.a).dtau_dv.as_slice(),
            want.as_slice(),
            1e-6,
        )
    });
    assert_below("dtau/dv (friction) vs pin + diag(rtb B·G²)", &dv, 1e-8);
    let tau = worst(|m, d, c| {
        let with = rnea_derivatives(m, d, &c.q, &c.v, &c.a);
        let without = rnea_derivatives(&m.with_friction(false), d, &c.q, &c.v, &c.a);
        assert_eq!(with.dtau_dq, without.dtau_dq);
        assert_eq!(with.mass, without.mass);
        rel_err(with.tau.as_slice(), c.rtb_rne.as_slice(), 1e-6)
    });
    assert_below("tau of the derivative pass (friction) vs rtb", &tau, 1e-9);
}
