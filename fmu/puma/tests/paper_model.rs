//! The paper's own linear model (Appendix 1/2) and printed gains.

use puma::control::{DesignSpec, LinearSource, poles_from_pairs};
use puma::eigen::{Pole, eigenvalues, sort_poles};
use puma::paper::{
    self, APPENDIX2_Q, PAPER_POLE_PAIRS, appendix1, appendix1_mass, appendix2, paper_feedback_gain,
};
use puma::{Model, Vec6};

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
    // REFERENCE §2: these entries agree; the rest of the printed C0/K0 do not (see README).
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
