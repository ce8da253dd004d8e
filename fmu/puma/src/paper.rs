//! The paper's own numbers: the closed-form linear model of Appendix 1, the printed matrices
//! of Appendix 2, the design point of §5.3 and the gains of §5.2–5.3, exactly as printed.
//!
//! Reading of Appendix 1 (the typesetting lost the dots): in C0 every printed q̈ is a joint
//! velocity q̇ (C0 = ∂τ/∂q̇ is linear in q̇); in K0 a single q̈ factor is an acceleration
//! (from ∂M/∂q·q̈) and a product of two is a product of velocities (from ∂(Cq̇)/∂q). The
//! index pairs are kept as printed, including the duplicated `q̈2 q̈3` term of K0(1,2).
//! Entries not given are zero; M0 is symmetric. The formulas use the paper's joint-3
//! convention, which is not rtb's: Appendix 2 equals Appendix 1 at q3 = 3.0584, not at the
//! q3 = −2.142 the text names (REFERENCE §2).

use crate::derivatives::LinearModel;
use crate::{Mat6, Vec6};

/// §5.3 design point q*.
pub const DESIGN_Q: [f64; 6] = [1.5, 0.0584, -2.142, 1.5, 1.5, 1.5];
/// §5.3 design point q̇* (the "higher values" of Table 1).
pub const DESIGN_QD: [f64; 6] = [2.6, 2.6, 2.6, 2.6, 4.3, 5.5];
/// §5.3 design point q̈*.
pub const DESIGN_QDD: [f64; 6] = [10.4, 10.4, 10.4, 10.4, 17.3, 22.3];
/// The joint angles at which Appendix 1 reproduces the printed Appendix 2 matrices.
pub const APPENDIX2_Q: [f64; 6] = [1.5, 0.0584, 3.0584, 1.5, 1.5, 1.5];

/// §5.2 PID gains as printed (Kd negative).
pub const PID_KP: [f64; 6] = [450.0, 1200.0, 200.0, 120.0, 120.0, 120.0];
/// §5.2 integral gains as printed.
pub const PID_KI: [f64; 6] = [300.0, 1200.0, 50000.0, 500.0, 500.0, 500.0];
/// §5.2 derivative gains as printed.
pub const PID_KD: [f64; 6] = [-20.0, -200.0, -20.0, -50.0, -50.0, -50.0];

/// §5.3 position feedback gain K_ge (row i = joint i torque), as printed.
pub const K_GE: [[f64; 6]; 6] = [
    [15.0872, 25.4436, -10.4161, -1.0873, 14.3841, 6.1963],
    [-5.5871, -12.4523, 12.8511, 11.1151, -4.3217, 9.0817],
    [-1.9839, -4.9308, 9.4352, 1.5359, -2.3569, -0.2036],
    [-0.0182, 0.5148, 0.0506, 1.6620, -0.0034, -0.1272],
    [0.3280, -0.0577, -0.2513, 0.2969, 1.7653, 0.0344],
    [0.2188, 0.1709, -0.2671, -0.1084, 0.0020, 1.7023],
];
/// §5.3 velocity feedback gain K_ged, as printed.
pub const K_GED: [[f64; 6]; 6] = [
    [20.6373, 11.9515, -1.0261, -4.2327, 4.3033, 0.2580],
    [-13.9627, 19.2503, 8.1597, 1.2187, 3.3442, 2.9022],
    [-2.8805, -1.0248, 5.8981, -0.2449, -0.1335, -1.4641],
    [0.2062, 0.0741, 0.1425, 0.8941, 0.0855, -0.0724],
    [-0.0241, -0.0927, -0.0444, -0.0225, 0.8858, 0.0],
    [-0.0153, -0.0216, 0.1413, 0.0805, 0.0362, 0.8977],
];
/// §5.3 integral gain K_gei (diagonal), as printed.
pub const K_GEI: [f64; 6] = [-43000.0, -3300.0, -5950.0, -3900.0, -4000.0, -700.0];

/// The poles the printed K_ge/K_ged place on the Appendix 2 model with B = [0; +M0⁻¹]
/// ("pole place-1", REFERENCE §2), as (re, im) with one entry per conjugate pair.
pub const PAPER_POLE_PAIRS: [(f64, f64); 6] = [
    (-0.5, 0.1),
    (-1.5, 1.5),
    (-2.0, 2.0),
    (-2.8, 2.26),
    (-3.2, 2.6),
    (-3.6, 3.6),
];

/// Appendix 2 M0 as printed.
pub const APPENDIX2_M0: [[f64; 6]; 6] = [
    [4.3280, 0.1902, 0.1300, 0.0, 0.0, 0.0],
    [0.1902, 4.4814, 0.3707, 0.0, 0.0, 0.0],
    [0.1300, 0.3707, 1.1600, 0.0, 0.0, 0.0],
    [0.0, 0.0, 0.0, 0.2000, 0.0, 0.0],
    [0.0, 0.0, 0.0, 0.0, 0.1800, 0.0],
    [0.0, 0.0, 0.0, 0.0, 0.0, 0.1900],
];
/// Appendix 2 C0 as printed.
pub const APPENDIX2_C0: [[f64; 6]; 6] = [
    [-2.6770, 1.0832, -1.9746, 0.0, 0.0, 0.0],
    [2.5259, -1.9130, -3.8261, 0.0, 0.0, 0.0],
    [2.0094, 1.9130, 0.0, 0.0, 0.0, 0.0],
    [0.0; 6],
    [0.0; 6],
    [0.0; 6],
];
/// Appendix 2 K0 as printed (its 6th row is missing in the paper; zeros).
pub const APPENDIX2_K0: [[f64; 6]; 6] = [
    [0.0, -20.1559, -3.7029, 0.0, 0.0, 0.0],
    [0.0, 27.5016, -5.7046, 0.0, 0.0005, 0.0],
    [0.0, 6.6769, 3.1350, 0.0, 0.0005, 0.0],
    [0.0; 6],
    [0.0, 0.0005, 0.0005, 0.0, 0.0014, 0.0],
    [0.0; 6],
];

/// A 6×6 matrix from printed rows.
pub fn mat(rows: &[[f64; 6]; 6]) -> Mat6 {
    Mat6::from_fn(|i, j| rows[i][j])
}

/// The printed Appendix 2 linear model.
pub fn appendix2() -> LinearModel {
    LinearModel {
        m0: mat(&APPENDIX2_M0),
        c0: mat(&APPENDIX2_C0),
        k0: mat(&APPENDIX2_K0),
    }
}

/// The printed pole-placement gain Kg = [K_ge K_ged] (6 × 12).
pub fn paper_feedback_gain() -> nalgebra::SMatrix<f64, 6, 12> {
    nalgebra::SMatrix::<f64, 6, 12>::from_fn(
        |i, j| if j < 6 { K_GE[i][j] } else { K_GED[i][j - 6] },
    )
}

/// Appendix 1 inertia matrix M0(q) (depends on q2, q3 only).
pub fn appendix1_mass(q: &Vec6) -> Mat6 {
    let (q2, q3) = (q[1], q[2]);
    let mut m = Mat6::zeros();
    m[(0, 0)] = 3.64 + 0.8 * (2.0 * q2).cos()
        - 0.1 * (2.0 * q3 + 2.0 * q2).sin()
        - 0.01 * (q3 + 2.0 * q2).cos()
        + 0.37 * (q3 + 2.0 * q2).sin()
        - 0.15 * (2.0 * q3 + 2.0 * q2).cos()
        + 0.37 * q3.sin()
        - 0.01 * q3.cos();
    m[(0, 1)] = 0.69 * q2.sin() - 0.13 * (q3 + q2).cos() + 0.02 * q2.cos();
    m[(0, 2)] = -0.13 * (q3 + q2).cos();
    m[(1, 1)] = 4.4 - 0.02 * q3.cos() + 0.74 * q3.sin();
    m[(1, 2)] = 0.33 - 0.01 * q3.cos() + 0.37 * q3.sin();
    m[(2, 2)] = 1.16;
    m[(3, 3)] = 0.20;
    m[(4, 4)] = 0.18;
    m[(5, 5)] = 0.19;
    for i in 0..6 {
        for j in 0..i {
            m[(i, j)] = m[(j, i)];
        }
    }
    m
}

/// Appendix 1 linear model (M0, C0, K0) at (q, q̇, q̈), read as documented in the module.
pub fn appendix1(q: &Vec6, qd: &Vec6, qdd: &Vec6) -> LinearModel {
    let (q2, q3, q5) = (q[1], q[2], q[4]);
    let (d1, d2, d3) = (qd[0], qd[1], qd[2]);
    let (a1, a2, a3) = (qdd[0], qdd[1], qdd[2]);
    let s = f64::sin;
    let c = f64::cos;
    let s2 = s(2.0 * q2);
    let c2 = c(2.0 * q2);
    let s32 = s(q3 + 2.0 * q2);
    let c32 = c(q3 + 2.0 * q2);
    let s3322 = s(2.0 * q3 + 2.0 * q2);
    let c3322 = c(2.0 * q3 + 2.0 * q2);
    let s23 = s(q3 + q2);
    let c23 = c(q3 + q2);
    let wrist = -0.01 * c(-q5 + q3 + q2) - 0.01 * c(q5 + q3 + q2);
    let wrist_odd = 0.01 * c(-q5 + q3 + q2) - 0.01 * c(q5 + q3 + q2);

    let mut cm = Mat6::zeros();
    cm[(0, 0)] = (-1.6 * s2 + 0.3 * s3322 + 0.74 * s32 - 0.02 * c3322 + 0.02 * s32 - 0.01 * c2)
        * d2
        + (0.37 * c(q3) + 0.37 * c32 + 0.3 * s3322 - 0.02 * c3322 + 0.01 * s(q3) + 0.01 * s32) * d3;
    cm[(0, 1)] = (-1.6 * s2 + 0.3 * s3322 + 0.74 * c32 - 0.02 * c3322 + 0.02 * s32 - 0.01 * c2)
        * d1
        + (1.38 * c(q2) + 0.27 * s23 - 0.05 * s(q2)) * d2
        + 0.27 * s23 * d3;
    cm[(0, 2)] =
        (0.37 * c(q3) + 0.37 * c32 + 0.3 * s3322 - 0.02 * c3322 + 0.01 * s(q3) + 0.01 * s32) * d1
            + 0.27 * s23 * d2
            + 0.27 * s23 * d3;
    cm[(1, 0)] =
        (1.6 * s2 - 0.3 * s3322 - 0.74 * c3322 + 0.02 * c3322 - 0.02 * s32 + 0.01 * c2) * d1;
    cm[(1, 1)] = (0.74 * c(q3) + 0.02 * s(q3)) * d3;
    cm[(1, 2)] = (0.74 * c(q3) + 0.02 * s(q3)) * d3 + (0.74 * c(q3) + 0.02 * s(q3)) * d2;
    cm[(2, 0)] =
        (-0.37 * c(q3) - 0.37 * c32 - 0.3 * s3322 + 0.02 * c3322 - 0.01 * s(q3) - 0.01 * s32) * d1;
    cm[(2, 1)] = (-0.74 * c(q3) - 0.02 * s(q3)) * d2;

    let mut k = Mat6::zeros();
    k[(0, 1)] = (-1.6 * s2 + 0.74 * c32 + 0.3 * s3322 - 0.02 * c3322 + 0.02 * s32 - 0.01 * c2) * a1
        + (0.69 * c(q2) + 0.13 * s23 - 0.02 * s(q2)) * a2
        + 0.13 * s23 * a3
        + (-3.2 * c2 - 1.5 * s32 + 0.6 * c3322 + 0.04 * c32 + 0.04 * s3322 + 0.03 * s2) * d1 * d2
        + (-0.74 * s32 + 0.6 * c3322 + 0.04 * s3322 + 0.02 * c32) * d1 * d3
        + 0.27 * c23 * d2 * d3
        + (-0.69 * s(q2) + 0.13 * c23 - 0.02 * c(q2)) * d2 * d3
        + 0.13 * c23 * d3 * d3;
    k[(0, 2)] =
        (0.370 * c(q3) + 0.37 * c32 + 0.3 * s3322 - 0.02 * c3322 + 0.01 * s32 + 0.01 * s(q3)) * a1
            + 0.13 * s23 * (a2 + a3)
            + (-0.74 * s32 + 0.6 * c3322 + 0.04 * s3322 + 0.02 * c32) * d1 * d2
            + (0.6 * c3322 - 0.37 * s(q3) - 0.37 * s32 + 0.04 * s3322) * d1 * d3
            + 0.27 * c23 * d2 * d3
            + 0.13 * c23 * (d2 * d2 + d3 * d3);
    k[(1, 1)] = 37.23 * s(q2) - 8.45 * c23 + 1.02 * c(q2) - 0.25 * s23
        + wrist
        + (0.69 * c(q2) + 0.13 * s23 - 0.02 * s(q2)) * a1
        + (1.6 * c2 + 0.74 * s32 - 0.3 * c3322 - 0.02 * s3322 - 0.02 * c32 - 0.01 * s2) * d1 * d2;
    k[(1, 2)] = -8.54 * c23 - 0.25 * s23
        + wrist
        + 0.13 * s(q3) * a1
        + (0.74 * c(q3) + 0.02 * s(q3)) * a2
        + (0.37 * c(q3) + 0.01 * s(q3)) * a3
        + (-0.74 * s(q3) + 0.02 * c(q3)) * d2 * d3
        + (-0.37 * s(q3) + 0.01 * c(q3)) * d1 * d3
        + (0.37 * s32 - 0.3 * c3322 - 0.02 * s(2.0 * q3 + q2) - 0.01 * c32) * d1 * d2;
    k[(1, 4)] = wrist_odd;
    k[(2, 1)] = -8.54 * c23 - 0.25 * s23
        + wrist
        + 0.13 * s23 * a1
        + (0.37 * s23 - 0.3 * c3322 - 0.02 * s3322 - 0.01 * c23) * d1 * d2;
    k[(2, 2)] = -8.54 * c23 - 0.25 * s23
        + wrist
        + 0.13 * s23 * a1
        + (0.37 * c(q3) + 0.01 * s(q3)) * a2
        + (0.37 * s(q3) - 0.01 * c(q3)) * d2 * d3
        + (0.19 * s23 + 0.19 * s(q3) - 0.30 * c3322 - 0.02 * s3322) * d1 * d3;
    k[(2, 4)] = wrist_odd;
    k[(4, 1)] = wrist_odd;
    k[(4, 2)] = wrist_odd;
    k[(4, 4)] = wrist;
    LinearModel {
        m0: appendix1_mass(q),
        c0: cm,
        k0: k,
    }
}
