//! Dynamics against Pinocchio and roboticstoolbox-python on 3000 random states
//! (payloads 0, 2.5, 4 kg), data from tests/reference/make_core_reference.py.

mod support;

use puma::derivatives::rnea_derivatives;
use puma::dynamics::{forward_dynamics, gravity_torque, mass_matrix, rnea};
use puma::{Data, Model};
use support::{Fields, assert_below, read_npy, rel_err, worst_per_payload};

struct Case {
    payload: f64,
    q: puma::Vec6,
    v: puma::Vec6,
    a: puma::Vec6,
    tau: puma::Vec6,
    pin_rnea: puma::Vec6,
    pin_mass: puma::Mat6,
    pin_gravity: puma::Vec6,
    pin_aba: puma::Vec6,
    pin_dq: puma::Mat6,
    pin_dv: puma::Mat6,
    rtb_rne: puma::Vec6,
    rtb_inertia: puma::Mat6,
    rtb_gravload: puma::Vec6,
    rtb_accel: puma::Vec6,
}

fn cases() -> Vec<Case> {
    let t = read_npy("dynamics_reference.npy");
    assert!(
        t.rows >= 3000,
        "need ≥ 1000 states per payload, got {} rows",
        t.rows
    );
    (0..t.rows)
        .map(|i| {
            let mut f = Fields::new(t.row(i));
            Case {
                payload: f.take(1)[0],
                q: f.vec6(),
                v: f.vec6(),
                a: f.vec6(),
                tau: f.vec6(),
                pin_rnea: f.vec6(),
                pin_mass: f.mat6(),
                pin_gravity: f.vec6(),
                pin_aba: f.vec6(),
                pin_dq: f.mat6(),
                pin_dv: f.mat6(),
                rtb_rne: f.vec6(),
                rtb_inertia: f.mat6(),
                rtb_gravload: f.vec6(),
                rtb_accel: f.vec6(),
            }
        })
        .collect()
}

fn model_for(payload: f64) -> Model {
    Model::puma560().with_payload(payload).unwrap()
}

/// Runs `check` on every case and returns the worst error per payload.
fn worst(check: impl FnMut(&Model, &mut Data, &Case) -> f64) -> Vec<(f64, f64)> {
    worst_per_payload(&cases(), |c| c.payload, model_for, check)
}

#[test]
fn inverse_dynamics_matches_pinocchio_and_rtb() {
    let pin = worst(|m, d, c| {
        rel_err(
            rnea(m, d, &c.q, &c.v, &c.a).as_slice(),
            c.pin_rnea.as_slice(),
            1e-6,
        )
    });
    assert_below("rnea vs pin.rnea", &pin, 1e-9);
    let rtb = worst(|m, d, c| {
        rel_err(
            rnea(m, d, &c.q, &c.v, &c.a).as_slice(),
            c.rtb_rne.as_slice(),
            1e-6,
        )
    });
    assert_below("rnea vs rtb.rne", &rtb, 1e-9);
}

#[test]
fn mass_matrix_matches_pinocchio_and_rtb() {
    let pin = worst(|m, d, c| {
        rel_err(
            mass_matrix(m, d, &c.q).as_slice(),
            c.pin_mass.as_slice(),
            1e-6,
        )
    });
    assert_below("mass_matrix vs pin.crba", &pin, 1e-9);
    let rtb = worst(|m, d, c| {
        rel_err(
            mass_matrix(m, d, &c.q).as_slice(),
            c.rtb_inertia.as_slice(),
            1e-6,
        )
    });
    assert_below("mass_matrix vs rtb.inertia", &rtb, 1e-9);
}

#[test]
fn gravity_matches_pinocchio_and_rtb() {
    let pin = worst(|m, d, c| {
        rel_err(
            gravity_torque(m, d, &c.q).as_slice(),
            c.pin_gravity.as_slice(),
            1e-6,
        )
    });
    assert_below("gravity vs pin.computeGeneralizedGravity", &pin, 1e-9);
    let rtb = worst(|m, d, c| {
        rel_err(
            gravity_torque(m, d, &c.q).as_slice(),
            c.rtb_gravload.as_slice(),
            1e-6,
        )
    });
    assert_below("gravity vs rtb.gravload", &rtb, 1e-9);
}

#[test]
fn forward_dynamics_matches_pinocchio_and_rtb() {
    let pin = worst(|m, d, c| {
        rel_err(
            forward_dynamics(m, d, &c.q, &c.v, &c.tau).as_slice(),
            c.pin_aba.as_slice(),
            1e-6,
        )
    });
    assert_below("forward_dynamics vs pin.aba", &pin, 1e-9);
    let rtb = worst(|m, d, c| {
        rel_err(
            forward_dynamics(m, d, &c.q, &c.v, &c.tau).as_slice(),
            c.rtb_accel.as_slice(),
            1e-6,
        )
    });
    assert_below("forward_dynamics vs rtb.accel", &rtb, 1e-9);
}

#[test]
fn derivatives_match_pinocchio_compute_rnea_derivatives() {
    let dq = worst(|m, d, c| {
        rel_err(
            rnea_derivatives(m, d, &c.q, &c.v, &c.a).dtau_dq.as_slice(),
            c.pin_dq.as_slice(),
            1e-6,
        )
    });
    assert_below("dtau/dq (K0) vs pin", &dq, 1e-8);
    let dv = worst(|m, d, c| {
        rel_err(
            rnea_derivatives(m, d, &c.q, &c.v, &c.a).dtau_dv.as_slice(),
            c.pin_dv.as_slice(),
            1e-6,
        )
    });
    assert_below("dtau/dv (C0) vs pin", &dv, 1e-8);
    let m0 = worst(|m, d, c| {
        rel_err(
            rnea_derivatives(m, d, &c.q, &c.v, &c.a).mass.as_slice(),
            c.pin_mass.as_slice(),
            1e-6,
        )
    });
    assert_below("dtau/da (M0) vs pin", &m0, 1e-8);
    let tau = worst(|m, d, c| {
        rel_err(
            rnea_derivatives(m, d, &c.q, &c.v, &c.a).tau.as_slice(),
            c.pin_rnea.as_slice(),
            1e-6,
        )
    });
    assert_below("tau from the derivative pass vs pin", &tau, 1e-9);
}
