//! MIMO pole placement by the method of Kautsky, Nichols & Van Dooren (1985, "method 0"),
//! the robust eigenstructure assignment behind `scipy.signal.place_poles(method="KNV0")`.
//!
//! Given (A, B) with B of full column rank m and a self-conjugate set of n poles, it finds
//! K with eig(A − BK) = poles. Each closed-loop eigenvector x_i must lie in the admissible
//! subspace S_i = null(U1ᵀ(A − λ_i I)), where B = [U0 U1][Z; 0]; the iteration picks, one
//! at a time, the x_i in S_i most orthogonal to all the others, which maximises |det X| and
//! with it the robustness of the assigned eigenvalues. Then A − BK = XΛX⁻¹ gives
//! K = Z⁻¹U0ᵀ(A − XΛX⁻¹). Complex pairs are handled with complex eigenvectors x, x̄ and
//! converted to the real block form at the end. A pole may repeat up to m times.
//!
//! This is offline design code (run once, at initialisation), so it works on dynamic
//! matrices; the fixed-size entry point is [`place_poles`].

use nalgebra::{Complex, DMatrix, DVector, SMatrix};

use crate::eigen::{Pole, eigenvalues};
use crate::error::{PumaError, Result};
use crate::{Mat12, Mat12x6};

type C = Complex<f64>;

/// Iteration cap of the SVDs (nalgebra's default is unbounded).
const SVD_ITERATIONS: usize = 10_000;
const NO_SVD: PumaError = PumaError::Singular {
    what: "SVD did not converge on the placement subproblem",
    rcond: 0.0,
};

/// Options of the iteration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlaceOptions {
    /// Maximum number of sweeps over the eigenvectors.
    pub max_sweeps: usize,
    /// Stop when |det X| grows by less than this fraction in a sweep.
    pub rtol: f64,
}

impl Default for PlaceOptions {
    fn default() -> Self {
        PlaceOptions {
            max_sweeps: 60,
            rtol: 1e-6,
        }
    }
}

/// The result of a placement.
#[derive(Debug, Clone, PartialEq)]
pub struct Placement {
    /// The state-feedback gain (m × n), u = −K x.
    pub gain: DMatrix<f64>,
    /// Eigenvalues of A − BK, sorted (see [`crate::eigen::pole_order`]).
    pub achieved: Vec<Pole>,
    /// Sweeps performed.
    pub sweeps: usize,
}

/// Places the 12 poles of the 12-state, 6-input pair (A, B): returns K (6 × 12) such that
/// eig(A − BK) = poles.
pub fn place_poles(a: &Mat12, b: &Mat12x6, poles: &[Pole]) -> Result<SMatrix<f64, 6, 12>> {
    let ad = DMatrix::from_column_slice(12, 12, a.as_slice());
    let bd = DMatrix::from_column_slice(12, 6, b.as_slice());
    let p = place(&ad, &bd, poles, PlaceOptions::default())?;
    Ok(SMatrix::<f64, 6, 12>::from_column_slice(p.gain.as_slice()))
}

fn same(a: C, b: C) -> bool {
    (a - b).norm() <= 1e-12 * 1f64.max(a.norm())
}

/// Checks the pole set: right count, self-conjugate, multiplicities ≤ rank B. Returns the
/// poles with conjugates made exact and each pair ordered (λ, λ̄) with Im λ > 0.
fn normalise_poles(poles: &[Pole], n: usize, rank: usize) -> Result<Vec<C>> {
    if poles.len() != n {
        return Err(PumaError::PoleCount {
            expected: n,
            got: poles.len(),
        });
    }
    for p in poles {
        if !p.re.is_finite() || !p.im.is_finite() {
            let bad = if p.re.is_finite() { p.im } else { p.re };
            return Err(PumaError::NotFinite {
                name: "pole",
                value: bad,
            });
        }
    }
    let mut used = vec![false; n];
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        if used[i] {
            continue;
        }
        used[i] = true;
        let p = poles[i];
        if p.im == 0.0 {
            out.push(C::new(p.re, 0.0));
            continue;
        }
        let partner = (0..n).find(|&j| !used[j] && same(poles[j], p.conj()));
        match partner {
            Some(j) => {
                used[j] = true;
                let up = C::new(p.re, p.im.abs());
                out.push(up);
                out.push(up.conj());
            }
            None => return Err(PumaError::NotSelfConjugate { re: p.re, im: p.im }),
        }
    }
    for p in &out {
        let multiplicity = out.iter().filter(|q| same(**q, *p)).count();
        if multiplicity > rank {
            return Err(PumaError::Multiplicity {
                re: p.re,
                im: p.im,
                multiplicity,
                rank,
            });
        }
    }
    Ok(out)
}

fn to_complex(m: &DMatrix<f64>) -> DMatrix<C> {
    m.map(|x| C::new(x, 0.0))
}

/// Orthonormal basis (n × k) of the null space of an r × n matrix, k = n − rank.
fn null_space(m: &DMatrix<C>, expected: usize) -> Option<DMatrix<C>> {
    let n = m.ncols();
    // Pad to square so that the SVD returns a full set of right singular vectors.
    let mut sq = DMatrix::<C>::zeros(n, n);
    sq.view_mut((0, 0), (m.nrows(), n)).copy_from(m);
    let svd = sq.try_svd(false, true, f64::EPSILON, SVD_ITERATIONS)?;
    let vt = svd.v_t?;
    let mut idx: Vec<usize> = (0..n).collect();
    idx.sort_by(|&i, &j| svd.singular_values[i].total_cmp(&svd.singular_values[j]));
    let mut basis = DMatrix::<C>::zeros(n, expected);
    for (c, &i) in idx.iter().take(expected).enumerate() {
        for r in 0..n {
            basis[(r, c)] = vt[(i, r)].conj();
        }
    }
    Some(basis)
}

/// Real counterpart of [`null_space`].
fn real_null_space(m: &DMatrix<f64>, expected: usize) -> Option<DMatrix<f64>> {
    let n = m.ncols();
    let mut sq = DMatrix::<f64>::zeros(n, n);
    sq.view_mut((0, 0), (m.nrows(), n)).copy_from(m);
    let svd = sq.try_svd(false, true, f64::EPSILON, SVD_ITERATIONS)?;
    let vt = svd.v_t?;
    let mut idx: Vec<usize> = (0..n).collect();
    idx.sort_by(|&i, &j| svd.singular_values[i].total_cmp(&svd.singular_values[j]));
    let mut basis = DMatrix::<f64>::zeros(n, expected);
    for (c, &i) in idx.iter().take(expected).enumerate() {
        for r in 0..n {
            basis[(r, c)] = vt[(i, r)];
        }
    }
    Some(basis)
}

/// Places the poles of (A, B), general sizes (n states, m inputs, m ≤ n).
pub fn place(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    poles: &[Pole],
    opts: PlaceOptions,
) -> Result<Placement> {
    let n = a.nrows();
    let m = b.ncols();
    assert!(a.is_square() && b.nrows() == n, "A must be n×n and B n×m");
    for x in a.iter().chain(b.iter()) {
        if !x.is_finite() {
            return Err(PumaError::NotFinite {
                name: "A or B entry",
                value: *x,
            });
        }
    }
    // Full QR of B: B = U [Z; 0].
    let qr = b.clone().qr();
    let z = qr.r();
    let u = full_q(b, &qr.q());
    let bnorm = b.norm().max(f64::MIN_POSITIVE);
    let rank = (0..m).filter(|&i| z[(i, i)].abs() > 1e-12 * bnorm).count();
    if rank < m {
        return Err(PumaError::RankDeficientInput { rank, columns: m });
    }
    let poles = normalise_poles(poles, n, m)?;
    check_controllable(a, b)?;
    let u0 = u.columns(0, m).into_owned();
    let u1 = u.columns(m, n - m).into_owned();
    let u1t = to_complex(&u1.transpose());
    let ac = to_complex(a);

    // Admissible eigenvector subspaces, one per pole.
    let mut spaces: Vec<DMatrix<C>> = Vec::with_capacity(n);
    for p in &poles {
        let mut shifted = ac.clone();
        for i in 0..n {
            shifted[(i, i)] -= *p;
        }
        let constraint = &u1t * shifted;
        let space = if p.im == 0.0 {
            // A real pole has a real admissible subspace; a real basis keeps X real there.
            real_null_space(&constraint.map(|c| c.re), m).map(|s| to_complex(&s))
        } else {
            null_space(&constraint, m)
        };
        let space = space.ok_or(NO_SVD)?;
        spaces.push(space);
    }
    // Initial eigenvectors: for repeated poles take different basis vectors.
    let mut x = DMatrix::<C>::zeros(n, n);
    for i in 0..n {
        let occurrence = (0..i).filter(|&j| same(poles[j], poles[i])).count();
        let col = spaces[i].column(occurrence % m).into_owned();
        x.set_column(i, &col);
    }
    enforce_conjugates(&mut x, &poles);
    let mut det_prev = x.determinant().norm();
    let mut sweeps = 0;
    for sweep in 0..opts.max_sweeps {
        sweeps = sweep + 1;
        let mut i = 0;
        while i < n {
            let pair = poles[i].im != 0.0;
            if let Some(inv) = x.clone().try_inverse() {
                // Row i of X⁻¹ (conjugated) is orthogonal to every other column of X.
                let y: DVector<C> = inv.row(i).transpose().map(|c| c.conj());
                let s = &spaces[i];
                let proj = s * (s.adjoint() * &y);
                let norm = proj.norm();
                if norm > 1e-14 {
                    x.set_column(i, &(proj / C::new(norm, 0.0)));
                }
            } else {
                // Singular basis: restart this column from another admissible vector.
                let col = spaces[i].column((sweep + 1) % m).into_owned();
                x.set_column(i, &col);
            }
            if pair {
                let conj = x.column(i).map(|c| c.conj());
                x.set_column(i + 1, &conj);
                i += 2;
            } else {
                let real = x.column(i).map(|c| C::new(c.re, 0.0));
                let nr = real.norm();
                if nr > 0.0 {
                    x.set_column(i, &(real / C::new(nr, 0.0)));
                }
                i += 1;
            }
        }
        let det = x.determinant().norm();
        if det > 0.0 && (det - det_prev).abs() <= opts.rtol * det {
            break;
        }
        det_prev = det;
    }
    // Real form: columns (Re x, Im x) and 2×2 blocks [[a, b], [−b, a]] for pairs.
    let mut xr = DMatrix::<f64>::zeros(n, n);
    let mut lam = DMatrix::<f64>::zeros(n, n);
    let mut i = 0;
    while i < n {
        let p = poles[i];
        if p.im != 0.0 {
            let col = x.column(i);
            xr.set_column(i, &col.map(|c| c.re));
            xr.set_column(i + 1, &col.map(|c| c.im));
            lam[(i, i)] = p.re;
            lam[(i, i + 1)] = p.im;
            lam[(i + 1, i)] = -p.im;
            lam[(i + 1, i + 1)] = p.re;
            i += 2;
        } else {
            xr.set_column(i, &x.column(i).map(|c| c.re));
            lam[(i, i)] = p.re;
            i += 1;
        }
    }
    let lu = xr.clone().lu();
    let xr_inv = lu.try_inverse().ok_or(PumaError::Singular {
        what: "eigenvector basis X",
        rcond: 0.0,
    })?;
    let acl = &xr * &lam * &xr_inv;
    let zinv = z
        .view((0, 0), (m, m))
        .into_owned()
        .try_inverse()
        .ok_or(PumaError::Singular {
            what: "R factor of B",
            rcond: 0.0,
        })?;
    let gain = zinv * u0.transpose() * (a - acl);
    let closed = a - b * &gain;
    let achieved = achieved_poles(&closed)?;
    let mut requested: Vec<Pole> = poles.clone();
    crate::eigen::sort_poles(&mut requested);
    for (got, want) in achieved.iter().zip(&requested) {
        if (got - want).norm() > 1e-6 * 1f64.max(want.norm()) {
            return Err(PumaError::PlacementFailed {
                achieved: *got,
                requested: *want,
            });
        }
    }
    Ok(Placement {
        gain,
        achieved,
        sweeps,
    })
}

/// Completes the thin Q of a QR factorisation of B (n × m) to a full orthogonal n × n matrix.
fn full_q(b: &DMatrix<f64>, q_thin: &DMatrix<f64>) -> DMatrix<f64> {
    let n = b.nrows();
    let m = q_thin.ncols();
    let mut aug = DMatrix::<f64>::zeros(n, n);
    aug.view_mut((0, 0), (n, m)).copy_from(q_thin);
    // Complete with the identity columns least aligned with the existing span.
    let mut candidates: Vec<usize> = (0..n).collect();
    let proj = q_thin * q_thin.transpose();
    candidates.sort_by(|&i, &j| proj[(i, i)].total_cmp(&proj[(j, j)]));
    for (col, &e) in (m..n).zip(candidates.iter()) {
        aug[(e, col)] = 1.0;
    }
    let q = aug.qr().q();
    // Keep the original first m columns' orientation (QR may flip signs).
    let mut out = q;
    for c in 0..m {
        let d: f64 = out.column(c).dot(&q_thin.column(c));
        if d < 0.0 {
            let neg = -out.column(c);
            out.set_column(c, &neg);
        }
    }
    out
}

/// PBH test: every eigenvalue μ of A must satisfy rank [A − μI, B] = n.
fn check_controllable(a: &DMatrix<f64>, b: &DMatrix<f64>) -> Result<()> {
    let n = a.nrows();
    let m = b.ncols();
    let scale = (a.norm() + b.norm()).max(f64::MIN_POSITIVE);
    let eig = dyn_eigenvalues(a).ok_or(PumaError::NotFinite {
        name: "eigenvalues of A",
        value: f64::NAN,
    })?;
    for mu in eig.iter() {
        let mut pbh = DMatrix::<C>::zeros(n, n + m);
        for i in 0..n {
            for j in 0..n {
                pbh[(i, j)] = C::new(a[(i, j)], 0.0);
            }
            pbh[(i, i)] -= *mu;
            for j in 0..m {
                pbh[(i, n + j)] = C::new(b[(i, j)], 0.0);
            }
        }
        let sv = pbh
            .try_svd(false, false, f64::EPSILON, SVD_ITERATIONS)
            .ok_or(NO_SVD)?
            .singular_values;
        let smin = sv.iter().cloned().fold(f64::INFINITY, f64::min);
        let margin = smin / scale;
        if margin < 1e-10 {
            return Err(PumaError::Uncontrollable {
                re: mu.re,
                im: mu.im,
                margin,
            });
        }
    }
    Ok(())
}

/// Eigenvalues of a dynamic square matrix (unsorted).
fn dyn_eigenvalues(m: &DMatrix<f64>) -> Option<Vec<Pole>> {
    let n = m.nrows();
    let mut rows: Vec<f64> = m.transpose().as_slice().to_vec();
    let mut out = vec![Pole::new(0.0, 0.0); n];
    crate::eigen::eigenvalues_in_place(&mut rows, n, &mut out)?;
    Some(out)
}

fn achieved_poles(m: &DMatrix<f64>) -> Result<Vec<Pole>> {
    let mut ev = dyn_eigenvalues(m).ok_or(PumaError::NotFinite {
        name: "eigenvalues of A - BK",
        value: f64::NAN,
    })?;
    crate::eigen::sort_poles(&mut ev);
    Ok(ev)
}

fn enforce_conjugates(x: &mut DMatrix<C>, poles: &[C]) {
    let n = poles.len();
    let mut i = 0;
    while i < n {
        if poles[i].im != 0.0 {
            let conj = x.column(i).map(|c| c.conj());
            x.set_column(i + 1, &conj);
            i += 2;
        } else {
            let real = x.column(i).map(|c| C::new(c.re, 0.0));
            x.set_column(i, &real);
            i += 1;
        }
    }
}

/// Eigenvalues of A − BK for a 12-state system, sorted.
pub fn closed_loop_poles(a: &Mat12, b: &Mat12x6, k: &SMatrix<f64, 6, 12>) -> Option<[Pole; 12]> {
    eigenvalues(&(a - b * k))
}
