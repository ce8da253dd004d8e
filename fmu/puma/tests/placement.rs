//! Pole placement against scipy.signal.place_poles on 360 random self-conjugate pole sets
//! (Appendix 2 model; Pinocchio's linearization with 0 and 2.5 kg, rebuilt by ours to
//! ~1e-14 and placed on ours) and, for robustness κ(X), on sets with repeated poles and the
//! presets; continuity in the design payload and the poles (gain and the 6 s fault run);
//! and every error case.

mod support;

use nalgebra::DMatrix;
use puma::closed_loop::run;
use puma::control::{
    ControlLaw, Controller, DesignSpec, LinearSource, Mode, Preset, poles_from_pairs,
};
use puma::eigen::{Pole, eigenvalues, sort_poles};
use puma::error::PumaError;
use puma::fault::{Fault, FaultSpec};
use puma::place::{Form, PlaceOptions, place, place_poles, place_poles_12};
use puma::plant::{Plant, PlantSettings};
use puma::trajectory::Trajectory;
use puma::{Mat12, Mat12x6, Model, Vec6};
use support::{Fields, read_npy};

fn match_distance(got: &[Pole], want: &[Pole]) -> f64 {
    let mut free: Vec<Pole> = got.to_vec();
    let mut worst = 0.0f64;
    for w in want {
        let (i, d) = free
            .iter()
            .enumerate()
            .map(|(i, g)| (i, (g - w).norm() / w.norm().max(1.0)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap();
        worst = worst.max(d);
        free.remove(i);
    }
    worst
}

#[test]
fn places_random_pole_sets_like_scipy() {
    let t = read_npy("placement_reference.npy");
    assert!(t.rows >= 300);
    let mut worst_ours = [0.0f64; 3];
    let mut worst_vs_scipy = [0.0f64; 3];
    let mut count = [0usize; 3];
    let mut worst_scipy_own = 0.0f64;
    // Models 1 and 2 are placed on our own linearization (0 and 2.5 kg), once it is checked
    // to be Pinocchio's pair (see our_linearization_rebuilds_the_reference_state_space).
    let ours = [None, Some(design_model(0.0)), Some(design_model(2.5))];
    for r in 0..t.rows {
        let mut f = Fields::new(t.row(r));
        let id = f.take(1)[0] as usize;
        let mut a = Mat12::from_column_slice(f.take(144));
        let mut b = Mat12x6::from_column_slice(f.take(72));
        if let Some(ss) = &ours[id] {
            let (ea, eb) = (
                support::rel_err(ss.a.as_slice(), a.as_slice(), 0.0),
                support::rel_err(ss.b.as_slice(), b.as_slice(), 0.0),
            );
            assert!(
                ea <= 1e-12 && eb <= 1e-12,
                "model {id}: A {ea:.2e}, B {eb:.2e}"
            );
            (a, b) = (ss.a, ss.b);
        }
        let (re, im) = (f.take(12).to_vec(), f.take(12).to_vec());
        let (sre, sim) = (f.take(12).to_vec(), f.take(12).to_vec());
        let want: Vec<Pole> = re.iter().zip(&im).map(|(r, i)| Pole::new(*r, *i)).collect();
        let scipy: Vec<Pole> = sre
            .iter()
            .zip(&sim)
            .map(|(r, i)| Pole::new(*r, *i))
            .collect();
        let k = place_poles(&a, &b, &want).unwrap_or_else(|e| panic!("case {r}: {e} for {want:?}"));
        let got = eigenvalues(&(a - b * k)).unwrap();
        let d = match_distance(&got, &want);
        assert!(
            d <= 1e-8,
            "case {r} (model {id}): achieved poles off by {d:.2e} relative\n{got:?}\n{want:?}"
        );
        worst_ours[id] = worst_ours[id].max(d);
        // scipy reaches the same set; its own placement error bounds how close the two
        // achieved sets can be (YT leaves up to ~1e-8 on some nearly repeated sets).
        let scipy_own = match_distance(&scipy, &want);
        let ds = match_distance(&got, &scipy);
        assert!(
            ds <= 1e-8 + scipy_own,
            "case {r}: ours and scipy's achieved poles differ by {ds:.2e} (scipy vs requested {scipy_own:.2e})"
        );
        worst_scipy_own = worst_scipy_own.max(scipy_own);
        worst_vs_scipy[id] = worst_vs_scipy[id].max(ds);
        count[id] += 1;
    }
    for id in 0..3 {
        eprintln!(
            "model {id}: {} sets, worst |achieved - requested| {:.1e}, worst |ours - scipy| {:.1e}",
            count[id], worst_ours[id], worst_vs_scipy[id]
        );
        assert!(count[id] >= 100);
    }
    eprintln!("scipy's own worst |achieved - requested|: {worst_scipy_own:.1e}");
}

fn design_model(payload: f64) -> puma::derivatives::StateSpace {
    let spec = DesignSpec::paper_point(
        payload,
        LinearSource::Rne,
        poles_from_pairs(&puma::paper::PAPER_POLE_PAIRS),
    );
    spec.linear_model(&Model::puma560())
        .unwrap()
        .state_space()
        .unwrap()
}

#[test]
fn our_linearization_rebuilds_the_reference_state_space() {
    // Models 1 and 2 of the reference are (A, B) from Pinocchio's computeRNEADerivatives at
    // the §5.3 point with 0 and 2.5 kg; rebuild them with our own linearization before
    // trusting the placements on them.
    let t = read_npy("placement_reference.npy");
    for (id, payload) in [(1usize, 0.0), (2, 2.5)] {
        let ss = design_model(payload);
        let mut rows = 0;
        let (mut worst_a, mut worst_b) = (0.0f64, 0.0f64);
        for r in 0..t.rows {
            let mut f = Fields::new(t.row(r));
            if f.take(1)[0] as usize != id {
                continue;
            }
            let a = Mat12::from_column_slice(f.take(144));
            let b = Mat12x6::from_column_slice(f.take(72));
            worst_a = worst_a.max(support::rel_err(ss.a.as_slice(), a.as_slice(), 0.0));
            worst_b = worst_b.max(support::rel_err(ss.b.as_slice(), b.as_slice(), 0.0));
            // The fixed blocks are exact.
            assert_eq!(
                a.fixed_view::<6, 12>(0, 0),
                ss.a.fixed_view::<6, 12>(0, 0),
                "model {id}: A's top rows are [0 I]"
            );
            assert_eq!(b.fixed_view::<6, 6>(0, 0), ss.b.fixed_view::<6, 6>(0, 0));
            rows += 1;
        }
        eprintln!(
            "model {id} ({payload} kg): our (A, B) vs Pinocchio's, max relative error A {worst_a:.1e}, B {worst_b:.1e} ({rows} rows)"
        );
        assert!(rows >= 100);
        assert!(
            worst_a <= 1e-12 && worst_b <= 1e-12,
            "model {id}: A off by {worst_a:.2e}, B by {worst_b:.2e} (relative)"
        );
    }
    // And the payload matters at that level: the 0 kg pair is not the 2.5 kg one.
    let d = support::rel_err(
        design_model(0.0).b.as_slice(),
        design_model(2.5).b.as_slice(),
        0.0,
    );
    assert!(d > 1e-2, "{d}");
}

fn real_poles(v: &[f64]) -> Vec<Pole> {
    v.iter().map(|x| Pole::new(*x, 0.0)).collect()
}

#[test]
fn repeated_poles_up_to_rank_b() {
    let ss = design_model(2.5);
    // Every pole six times: the maximum multiplicity rank(B) = 6 allows.
    let mut poles = real_poles(&[-2.0; 6]);
    poles.extend(real_poles(&[-5.0; 6]));
    let k = place_poles(&ss.a, &ss.b, &poles).unwrap();
    let got = eigenvalues(&(ss.a - ss.b * k)).unwrap();
    assert!(match_distance(&got, &poles) < 1e-8, "{got:?}");
    // Complex pairs repeated three times.
    let poles = poles_from_pairs(&[
        (-1.0, 1.0),
        (-1.0, 1.0),
        (-1.0, 1.0),
        (-3.0, 0.5),
        (-3.0, 0.5),
        (-3.0, 0.5),
    ]);
    let k = place_poles(&ss.a, &ss.b, &poles).unwrap();
    let got = eigenvalues(&(ss.a - ss.b * k)).unwrap();
    assert!(match_distance(&got, &poles) < 1e-8, "{got:?}");
}

#[test]
fn rejects_a_set_that_is_not_self_conjugate() {
    let ss = design_model(2.5);
    let mut poles = real_poles(&[-1.0, -2.0, -3.0, -4.0, -5.0, -6.0, -7.0, -8.0, -9.0, -10.0]);
    poles.push(Pole::new(-1.0, 1.0));
    poles.push(Pole::new(-1.0, 2.0));
    match place_poles(&ss.a, &ss.b, &poles) {
        Err(PumaError::NotSelfConjugate { re, im }) => assert_eq!((re, im), (-1.0, 1.0)),
        other => panic!("expected NotSelfConjugate, got {other:?}"),
    }
}

#[test]
fn rejects_multiplicity_above_rank_b() {
    let ss = design_model(0.0);
    let mut poles = real_poles(&[-2.0; 7]);
    poles.extend(real_poles(&[-3.0, -4.0, -5.0, -6.0, -7.0]));
    match place_poles(&ss.a, &ss.b, &poles) {
        Err(PumaError::Multiplicity {
            multiplicity: 7,
            rank: 6,
            re,
            ..
        }) => assert_eq!(re, -2.0),
        other => panic!("expected Multiplicity, got {other:?}"),
    }
}

#[test]
fn rejects_an_uncontrollable_pair() {
    // Joint 6 unactuated: B's last column zero → rank 5 < 6 columns.
    let ss = design_model(2.5);
    let mut b = ss.b;
    b.column_mut(5).fill(0.0);
    let poles = real_poles(&[
        -1.0, -2.0, -3.0, -4.0, -5.0, -6.0, -7.0, -8.0, -9.0, -10.0, -11.0, -12.0,
    ]);
    assert!(matches!(
        place_poles(&ss.a, &b, &poles),
        Err(PumaError::RankDeficientInput {
            rank: 5,
            columns: 6
        })
    ));
    // Decouple joint 6 (q̈6 = 0, nothing drives it) and drop its input: B keeps full
    // column rank, but the joint-6 double integrator cannot be moved.
    let mut a = DMatrix::from_column_slice(12, 12, ss.a.as_slice());
    a.row_mut(11).fill(0.0);
    let mut b5 = DMatrix::from_column_slice(12, 5, &ss.b.as_slice()[..60]);
    b5.row_mut(11).fill(0.0);
    match place(&a, &b5, &poles, PlaceOptions::default()) {
        Err(PumaError::Uncontrollable { re, im, margin }) => {
            assert!(margin < 1e-10);
            assert!(
                re.abs() < 1e-6 && im.abs() < 1e-6,
                "the stuck mode is at 0, got {re}{im:+}j"
            );
        }
        other => panic!("expected Uncontrollable, got {other:?}"),
    }
}

#[test]
fn rejects_wrong_count_and_non_finite_poles() {
    let ss = design_model(2.5);
    let poles = real_poles(&[-1.0; 3]);
    assert!(matches!(
        place_poles(&ss.a, &ss.b, &poles),
        Err(PumaError::PoleCount {
            expected: 12,
            got: 3
        })
    ));
    let mut poles = real_poles(&[
        -1.0, -2.0, -3.0, -4.0, -5.0, -6.0, -7.0, -8.0, -9.0, -10.0, -11.0, -12.0,
    ]);
    poles[4] = Pole::new(f64::NAN, 0.0);
    assert!(matches!(
        place_poles(&ss.a, &ss.b, &poles),
        Err(PumaError::NotFinite { .. })
    ));
}

#[test]
fn design_reports_open_and_closed_poles() {
    let poles = poles_from_pairs(&puma::control::TUNED_POLE_PAIRS);
    let d = DesignSpec::paper_point(2.5, LinearSource::Rne, poles)
        .design(&Model::puma560())
        .unwrap();
    let mut want = poles.to_vec();
    sort_poles(&mut want);
    assert!(match_distance(&d.closed_poles, &want) < 1e-8);
    assert!(
        d.open_poles.iter().any(|p| p.re > 0.0),
        "the open loop at the design point is unstable"
    );
}

const KINDS: [&str; 9] = [
    "tuned preset",
    "hybrid preset",
    "paper's poles",
    "6 distinct pairs",
    "3 pairs x2",
    "2 pairs x3",
    "6 reals x2",
    "4 reals x3",
    "mixed, repeated",
];

#[test]
fn as_robust_as_scipy_on_repeated_poles_and_the_presets() {
    // tests/reference/placement_reference.py: scipy's YT and KNV0 (maxiter 100) on the same
    // (A, B) and poles. κ(X) is the condition number of the unit-column eigenvector basis,
    // np.linalg.cond(X) for scipy's.
    let t = read_npy("placement_condition_reference.npy");
    assert!(t.rows >= 70);
    let mut worst = [0.0f64; 9];
    let mut count = [0usize; 9];
    let mut general = 0;
    for r in 0..t.rows {
        let mut f = Fields::new(t.row(r));
        let (kind, model) = (f.take(1)[0] as usize, f.take(1)[0] as usize);
        let a = DMatrix::from_column_slice(12, 12, f.take(144));
        let b = DMatrix::from_column_slice(12, 6, f.take(72));
        let (re, im) = (f.take(12).to_vec(), f.take(12).to_vec());
        let (k_yt, k_knv0) = (f.take(1)[0], f.take(1)[0]);
        let (sre, sim) = (f.take(12).to_vec(), f.take(12).to_vec());
        let want: Vec<Pole> = re.iter().zip(&im).map(|(r, i)| Pole::new(*r, *i)).collect();
        let scipy: Vec<Pole> = sre
            .iter()
            .zip(&sim)
            .map(|(r, i)| Pole::new(*r, *i))
            .collect();
        let p = place(&a, &b, &want, PlaceOptions::default())
            .unwrap_or_else(|e| panic!("row {r}: {e} for {want:?}"));
        assert_eq!(
            p.form,
            if model == 2 {
                Form::General
            } else {
                Form::SecondOrder
            }
        );
        general += (model == 2) as usize;
        let closed = &a - &b * &p.gain;
        let got = eigenvalues(&Mat12::from_column_slice(closed.as_slice())).unwrap();
        let d = match_distance(&got, &want);
        assert!(
            d <= 1e-8,
            "row {r} ({}): achieved poles off by {d:.2e}",
            KINDS[kind]
        );
        // The reported basis is the closed loop's: (A − BK) X = X Λ.
        let closed_c = closed.map(|v| nalgebra::Complex::new(v, 0.0));
        let mut residual = 0.0f64;
        for (c, lam) in p.poles.iter().enumerate() {
            let x = p.eigenvectors.column(c);
            residual = residual.max((&closed_c * x - x * *lam).norm() / closed.norm());
        }
        assert!(
            residual <= 1e-10,
            "row {r}: (A - BK)X - XΛ = {residual:.2e}"
        );
        // scipy's achieved poles are its own placement's (for the record; YT leaves ~1e-8).
        assert!(
            match_distance(&scipy, &want) <= 1e-6,
            "row {r}: scipy missed"
        );
        let best = if k_knv0.is_nan() {
            k_yt
        } else {
            k_yt.min(k_knv0)
        };
        let ratio = p.condition / best;
        assert!(
            ratio <= 2.0,
            "row {r} ({}, model {model}): κ {:.3} against scipy's {best:.3}",
            KINDS[kind],
            p.condition
        );
        if kind <= 2 {
            eprintln!(
                "{} (model {model}): κ(X) ours {:.4}, scipy YT {k_yt:.4}, {} sweeps",
                KINDS[kind], p.condition, p.sweeps
            );
        }
        worst[kind] = worst[kind].max(ratio);
        count[kind] += 1;
    }
    for k in 0..9 {
        eprintln!(
            "{}: {} sets, worst κ(ours)/κ(scipy's best) {:.3}",
            KINDS[k], count[k], worst[k]
        );
    }
    assert!(general >= 10, "the general path is exercised");
}

/// The tuned law of `mode` with Kg designed for `payload` and `poles`.
fn tuned_law(mode: Mode, payload: f64, poles: [Pole; 12]) -> ControlLaw {
    let model = Model::puma560();
    let v = Preset::Tuned.values(mode).unwrap();
    let feedback = DesignSpec::paper_point(payload, LinearSource::Rne, poles)
        .design(&model)
        .unwrap()
        .gain;
    ControlLaw {
        mode,
        pid: v.pid,
        feedback,
        feedback_ki: v.feedback_ki,
        derivative: v.derivative,
        compensation: v.compensation,
        tau_max: Vec6::from_row_slice(&model.limits().torque),
        anti_windup: v.anti_windup,
    }
}

/// The paper's fault case 1 (40 N·m lock-in on joint 2, 1.5–2.5 s), 2.5 kg, 6 s at 1 ms: q(t).
fn fault_case_1(law: ControlLaw) -> Vec<Vec6> {
    let model = Model::puma560();
    let traj = Trajectory::paper();
    let fault = Fault::new(FaultSpec::paper_case(1, 1.0)).unwrap();
    let mut plant = Plant::new(
        model.clone(),
        fault,
        PlantSettings::default(),
        traj.start(),
        Vec6::zeros(),
    )
    .unwrap();
    let mut ctrl = Controller::new(law, traj, model, 0.0).unwrap();
    let mut q = Vec::with_capacity(6001);
    run(&mut plant, &mut ctrl, 1e-3, 6000, |s| q.push(s.q)).unwrap();
    q
}

fn ulps(x: f64, k: i64) -> f64 {
    f64::from_bits((x.to_bits() as i64 + k) as u64)
}

#[test]
fn a_few_ulps_of_payload_or_poles_move_the_gain_and_the_run_by_round_off_only() {
    // The measurement before this placement: one ulp of design.payload moved the
    // tuned pole-placement run of fault case 1 by 4.9e-3 rad and the hybrid by 2.2e-3 rad.
    let presets = [
        (Mode::PolePlacement, puma::control::TUNED_POLE_PAIRS),
        (Mode::Hybrid, puma::control::TUNED_HYBRID_POLE_PAIRS),
    ];
    for (mode, pairs) in presets {
        let poles = poles_from_pairs(&pairs);
        let base = tuned_law(mode, 2.5, poles);
        let k0 = base.feedback;
        let q0 = fault_case_1(base);
        // Each pair's real and imaginary part, a few ulps up or down (both members alike,
        // as a user's pole_re/pole_im would be), then each member alone.
        let mut moved = poles;
        for (i, p) in moved.iter_mut().enumerate() {
            let k = [3, -2, 1, -4, 2, -1][i / 2];
            *p = Pole::new(ulps(p.re, k), ulps(p.im.abs(), -k).copysign(p.im));
        }
        let mut one = poles;
        one[7] = Pole::new(ulps(one[7].re, 2), one[7].im);
        let cases = [
            (
                "design.payload + 1 ulp",
                tuned_law(mode, ulps(2.5, 1), poles),
            ),
            (
                "design.payload - 1 ulp",
                tuned_law(mode, ulps(2.5, -1), poles),
            ),
            ("every pole a few ulps", tuned_law(mode, 2.5, moved)),
            ("one pole of a pair 2 ulps", tuned_law(mode, 2.5, one)),
        ];
        for (what, law) in cases {
            let dk = (law.feedback - k0).norm() / k0.norm();
            let q = fault_case_1(law);
            let dq = q
                .iter()
                .zip(&q0)
                .map(|(a, b)| (a - b).amax())
                .fold(0.0f64, f64::max);
            eprintln!(
                "{}, {what}: |ΔK|/|K| = {dk:.2e}, max |Δq| over 6 s = {dq:.2e} rad",
                mode.name()
            );
            assert!(dk <= 1e-9, "{what}: K moved by {dk:.2e}");
            assert!(dq <= 1e-9, "{what}: the run moved by {dq:.2e} rad");
        }
    }
}

#[test]
fn the_second_order_form_places_the_same_closed_loop_on_every_plant() {
    // Its eigenvectors [y; λy] are admissible whatever A21, A22 and B2 are, so the same
    // poles give the same A − BK on the 0, 2.5 and 4 kg models and on the paper's.
    let poles = poles_from_pairs(&puma::control::TUNED_POLE_PAIRS);
    let closed = |source: LinearSource, payload: f64| {
        let ss = DesignSpec::paper_point(payload, source, poles)
            .linear_model(&Model::puma560())
            .unwrap()
            .state_space()
            .unwrap();
        let p = place_poles_12(&ss.a, &ss.b, &poles).unwrap();
        assert_eq!(p.form, Form::SecondOrder);
        let k = nalgebra::SMatrix::<f64, 6, 12>::from_column_slice(p.gain.as_slice());
        (ss.a - ss.b * k, p.condition)
    };
    let (reference, kappa) = closed(LinearSource::Rne, 2.5);
    for (source, payload) in [
        (LinearSource::Rne, 0.0),
        (LinearSource::Rne, 4.0),
        (LinearSource::Appendix2, 0.0),
    ] {
        let (m, k) = closed(source, payload);
        let d = (m - reference).norm() / reference.norm();
        assert!(
            d <= 1e-12,
            "{source:?} {payload} kg: A - BK differs by {d:.2e}"
        );
        assert_eq!(k, kappa);
    }
    // The top rows stay exactly [0 I].
    assert_eq!(
        reference.fixed_view::<6, 6>(0, 0),
        nalgebra::Matrix6::zeros()
    );
    assert_eq!(
        reference.fixed_view::<6, 6>(0, 6),
        nalgebra::Matrix6::identity()
    );
}
