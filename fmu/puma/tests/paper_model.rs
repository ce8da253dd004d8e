//! The paper's own linear model (Appendix 1/2) and printed gains.

use puma::control::{DesignSpec, LinearSource, poles_from_pairs};
use puma::eigen::{Pole, eigenvalues, sort_poles};
use puma::paper::{
    self, APPENDIX2_Q, PAPER_POLE_PAIRS, appendix1, appendix1_mass, appendix2, paper_feedback_gain,
};
use puma::{Mat6, Model, Vec6};

/// Largest distance between two pole multisets under a greedy nearest matching (a
/// defective eigenvalue such as the 5-fold zero scatters by ε^(1/5), so sorted order is not
/// a fair comparison).
fn match_distance(got: &[Pole], want: &[Pole]) -> f64 {
    let mut free: Vec<Pole> = got.to_vec();
    let mut worst = 0.0f64;
    for w in want {
        let (i, d) = free
            .iter()
            .enumerate()
            .map(|(i, g)| (i, (g - w).norm()))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap();
        worst = worst.max(d);
        free.remove(i);
    }
    worst
}

fn round_to(x: f64, digits: i32) -> f64 {
    let s = 10f64.powi(digits);
    (x * s).round() / s
}

#[test]
fn appendix1_reproduces_table2() {
    // Table 2: M11 at (q2, q3) = (0.0584, 1.658), (0.0584, −2.142), (−1.742, 2.058).
    for (q2, q3, printed) in [
        (0.0584, 1.658, 5.341),
        (0.0584, -2.142, 3.793),
        (-1.742, 2.058, 2.67),
    ] {
        let q = Vec6::new(0.0, q2, q3, 0.0, 0.0, 0.0);
        let m11 = appendix1_mass(&q)[(0, 0)];
        let digits = if printed == 2.67 { 2 } else { 3 };
        assert_eq!(round_to(m11, digits), printed, "M11({q2}, {q3}) = {m11}");
    }
}

#[test]
fn appendix1_reproduces_appendix2_mass_matrix_at_shifted_q3() {
    let q = Vec6::from_row_slice(&APPENDIX2_Q);
    let m = appendix1_mass(&q);
    let printed = paper::mat(&paper::APPENDIX2_M0);
    for i in 0..6 {
        for j in 0..6 {
            assert_eq!(
                round_to(m[(i, j)], 4),
                printed[(i, j)],
                "M0({},{}) = {}",
                i + 1,
                j + 1,
                m[(i, j)]
            );
        }
    }
    // At the q3 the text names, it does not: M0(2,2) would be 3.88, not 4.4814.
    let named = appendix1_mass(&Vec6::from_row_slice(&paper::DESIGN_Q));
    assert!(
        (named[(1, 1)] - 4.4814).abs() > 0.5,
        "M0(2,2) at q3 = -2.142 is {}",
        named[(1, 1)]
    );
}

#[test]
fn appendix1_velocity_terms_match_appendix2_where_the_paper_is_consistent() {
    let q = Vec6::from_row_slice(&APPENDIX2_Q);
    let lin = appendix1(
        &q,
        &Vec6::from_row_slice(&paper::DESIGN_QD),
        &Vec6::from_row_slice(&paper::DESIGN_QDD),
    );
    let c0 = paper::mat(&paper::APPENDIX2_C0);
    let k0 = paper::mat(&paper::APPENDIX2_K0);
    // REFERENCE §2: these entries agree; the rest of the printed C0/K0 do not (README.md, "How the paper was read").
    for (i, j) in [(1, 1), (1, 2), (2, 1)] {
        assert!(
            (lin.c0[(i, j)] - c0[(i, j)]).abs() < 6e-4,
            "C0({},{}) = {} vs {}",
            i + 1,
            j + 1,
            lin.c0[(i, j)],
            c0[(i, j)]
        );
    }
    for (i, j) in [(1, 1), (1, 4), (4, 4)] {
        assert!(
            (lin.k0[(i, j)] - k0[(i, j)]).abs() < 6e-4,
            "K0({},{}) = {} vs {}",
            i + 1,
            j + 1,
            lin.k0[(i, j)],
            k0[(i, j)]
        );
    }
}

#[test]
fn appendix2_open_loop_poles_are_those_measured() {
    // REFERENCE §2: 0.8502±2.908j, ±0.0882j, 0 (×5), −0.228±1.829j, −0.294.
    let ss = appendix2().state_space().unwrap();
    let ev = eigenvalues(&ss.a).unwrap();
    let mut want = vec![
        Pole::new(0.8502, 2.908),
        Pole::new(0.8502, -2.908),
        Pole::new(0.0, 0.0882),
        Pole::new(0.0, -0.0882),
        Pole::new(-0.228, 1.829),
        Pole::new(-0.228, -1.829),
        Pole::new(-0.294, 0.0),
    ];
    want.extend(std::iter::repeat_n(Pole::new(0.0, 0.0), 5));
    let d = match_distance(&ev, &want);
    assert!(
        d < 2e-3,
        "open-loop poles {ev:?} differ from the reference by {d}"
    );
}

#[test]
fn printed_gains_place_the_printed_poles_only_with_positive_b() {
    let ss = appendix2().state_space().unwrap();
    let k = paper_feedback_gain();
    let got = eigenvalues(&(ss.a - ss.b * k)).unwrap();
    let mut want = poles_from_pairs(&PAPER_POLE_PAIRS);
    sort_poles(&mut want);
    for (g, w) in got.iter().zip(&want) {
        // The gains are printed to 4 decimals: the poles come back to about 1e-3.
        assert!((g - w).norm() < 5e-3, "pole {g} vs printed design {w}");
    }
    // With the paper's printed sign B = [0; −M0⁻¹] the same gains are unstable: seven
    // poles in the right half plane (5.06±0.34j, 5.75, 5.93±5.25j, 6.74 and 0.062), not
    // the two REFERENCE §2 mentions (numpy gives the same seven).
    let flipped = eigenvalues(&(ss.a + ss.b * k)).unwrap();
    let unstable: Vec<_> = flipped.iter().filter(|p| p.re > 0.0).collect();
    assert_eq!(unstable.len(), 7, "poles with B = -M0^-1: {flipped:?}");
    assert!(unstable.iter().all(|p| p.re > 0.05));
}

#[test]
fn rne_linearization_at_the_design_point_matches_reference_values() {
    // REFERENCE §3: rtb M(q*) without payload, τ(q*, q̇*, q̈*) and the open-loop poles.
    let model = Model::puma560().with_payload(0.0).unwrap();
    let spec = DesignSpec::paper_point(0.0, LinearSource::Rne, poles_from_pairs(&PAPER_POLE_PAIRS));
    let lin = spec.linear_model(&model).unwrap();
    let diag = [4.8296, 5.0680, 0.9360, 0.1926, 0.1713, 0.1941];
    for (i, d) in diag.iter().enumerate() {
        assert_eq!(round_to(lin.m0[(i, i)], 4), *d, "M({i},{i})");
    }
    assert_eq!(round_to(lin.m0[(0, 1)], 4), 0.0078);
    assert_eq!(round_to(lin.m0[(0, 2)], 4), 0.0719);
    assert_eq!(round_to(lin.m0[(1, 2)], 4), 0.6771);
    let ev = eigenvalues(&lin.state_space().unwrap().a).unwrap();
    let mut want = vec![
        Pole::new(0.0050, 0.491),
        Pole::new(0.0050, -0.491),
        Pole::new(-0.005, 0.366),
        Pole::new(-0.005, -0.366),
        Pole::new(-0.116, 3.45),
        Pole::new(-0.116, -3.45),
        Pole::new(-0.127, 0.0),
        Pole::new(-0.157, 1.29),
        Pole::new(-0.157, -1.29),
    ];
    want.extend(std::iter::repeat_n(Pole::new(0.0, 0.0), 3));
    // The reference prints 2–3 significant digits.
    let d = match_distance(&ev, &want);
    assert!(
        d < 5e-3,
        "open-loop poles {ev:?} differ from the reference by {d}"
    );
    let with = Model::puma560();
    let lin25 = DesignSpec::paper_point(2.5, LinearSource::Rne, spec.poles)
        .linear_model(&with)
        .unwrap();
    assert_eq!(round_to(lin25.m0[(0, 0)], 4), 6.4754);
    assert_eq!(round_to(lin25.m0[(1, 1)], 4), 6.7619);
    assert_eq!(round_to(lin25.m0[(2, 2)], 4), 1.4032);
}

#[test]
fn appendix1_design_places_a_hand_chosen_set_at_the_design_point() {
    let (q, qd, qdd) = (
        Vec6::from_row_slice(&paper::DESIGN_Q),
        Vec6::from_row_slice(&paper::DESIGN_QD),
        Vec6::from_row_slice(&paper::DESIGN_QDD),
    );
    // Real, repeated real and complex poles, written out by hand.
    let poles = [
        Pole::new(-1.0, 0.0),
        Pole::new(-1.5, 0.0),
        Pole::new(-2.0, 1.0),
        Pole::new(-2.0, -1.0),
        Pole::new(-3.0, 1.5),
        Pole::new(-3.0, -1.5),
        Pole::new(-4.0, 0.0),
        Pole::new(-4.0, 0.0),
        Pole::new(-5.0, 2.0),
        Pole::new(-5.0, -2.0),
        Pole::new(-7.0, 0.0),
        Pole::new(-9.0, 0.0),
    ];
    let base = Model::puma560();
    let d = DesignSpec::paper_point(2.5, LinearSource::Appendix1, poles)
        .design(&base)
        .unwrap();

    // The design model is the closed form at (q*, q̇*, q̈*), whatever the payload.
    let closed_form = appendix1(&q, &qd, &qdd);
    assert_eq!(d.linear, closed_form);
    for payload in [0.0, 4.0] {
        let other = DesignSpec::paper_point(payload, LinearSource::Appendix1, poles)
            .design(&base)
            .unwrap();
        assert_eq!(other.gain, d.gain, "Appendix 1 has no payload parameter");
    }

    // (A, B) are [0 I; −M0⁻¹K0 −M0⁻¹C0] and [0; M0⁻¹], rebuilt here with an LU inverse.
    let minv = closed_form.m0.try_inverse().unwrap();
    let (a, b) = (d.state_space.a, d.state_space.b);
    assert_eq!(a.fixed_view::<6, 6>(0, 0), Mat6::zeros());
    assert_eq!(a.fixed_view::<6, 6>(0, 6), Mat6::identity());
    assert_eq!(b.fixed_view::<6, 6>(0, 0), Mat6::zeros());
    let rel = |x: Mat6, y: Mat6| (x - y).amax() / y.amax();
    let errs = [
        rel(
            a.fixed_view::<6, 6>(6, 0).into_owned(),
            -(minv * closed_form.k0),
        ),
        rel(
            a.fixed_view::<6, 6>(6, 6).into_owned(),
            -(minv * closed_form.c0),
        ),
        rel(b.fixed_view::<6, 6>(6, 0).into_owned(), minv),
    ];
    eprintln!(
        "Appendix 1 (A, B) vs closed form: relative errors {:.1e}, {:.1e}, {:.1e}",
        errs[0], errs[1], errs[2]
    );
    assert!(errs.iter().all(|e| *e < 1e-14), "{errs:?}");
    // By hand from Appendix 1: the wrist block of M0 is diag(0.20, 0.18, 0.19) and
    // decoupled from the arm, so B's wrist rows are 1/0.20, 1/0.18, 1/0.19 on the diagonal;
    // rows 4 and 6 of C0 and K0 are zero; K0(5,2) = 0.01 cos(−q5+q2+q3) − 0.01 cos(q5+q2+q3)
    // = −0.017383791806…, K0(5,5) = −0.01 cos(−q5+q2+q3) − 0.01 cos(q5+q2+q3).
    for (row, m) in [(9, 0.20), (10, 0.18), (11, 0.19)] {
        for col in 0..6 {
            let want = if col == row - 6 { 1.0 / m } else { 0.0 };
            assert!((b[(row, col)] - want).abs() < 1e-14, "B({row},{col})");
        }
    }
    for col in 0..12 {
        assert_eq!(a[(9, col)], 0.0, "A(9,{col})");
        assert_eq!(a[(11, col)], 0.0, "A(11,{col})");
    }
    let (x, y) = (q[1] + q[2] - q[4], q[1] + q[2] + q[4]);
    let k52 = 0.01 * x.cos() - 0.01 * y.cos();
    assert!((k52 - -0.017383791806495658).abs() < 1e-15);
    let k55 = -0.01 * x.cos() - 0.01 * y.cos();
    assert!((a[(10, 1)] - -k52 / 0.18).abs() < 1e-15);
    assert!((a[(10, 2)] - -k52 / 0.18).abs() < 1e-15);
    assert!((a[(10, 4)] - -k55 / 0.18).abs() < 1e-15);
    assert_eq!(a.fixed_view::<1, 6>(10, 6), nalgebra::RowVector6::zeros());

    // eig(A − BK) is the requested set, recomputed here and as the design reports it.
    let mut want = poles.to_vec();
    sort_poles(&mut want);
    let got = eigenvalues(&(a - b * d.gain)).unwrap();
    let dist = match_distance(&got, &want).max(match_distance(&d.closed_poles, &want));
    eprintln!("Appendix 1 design: max |achieved − requested| = {dist:.1e}");
    assert!(dist < 1e-8, "{got:?}");
    // The closed form really is a different design model from our RNE linearization.
    let rne = DesignSpec::paper_point(2.5, LinearSource::Rne, poles)
        .design(&base)
        .unwrap();
    assert!((rne.gain - d.gain).amax() > 1.0);
}
