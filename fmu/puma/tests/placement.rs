//! Pole placement against scipy.signal.place_poles on 360 random self-conjugate pole sets
//! (Appendix 2 model; Pinocchio's linearization with 0 and 2.5 kg, rebuilt by ours to
//! ~1e-14 and placed on ours), and every error case.

mod support;

use nalgebra::DMatrix;
use puma::control::{DesignSpec, LinearSource, poles_from_pairs};
use puma::eigen::{Pole, eigenvalues, sort_poles};
use puma::error::PumaError;
use puma::place::{PlaceOptions, place, place_poles};
use puma::{Mat12, Mat12x6, Model};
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
