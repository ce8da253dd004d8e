//! MIMO pole placement by robust eigenstructure assignment: a deterministic, continuous
//! function of (A, B, poles).
//!
//! Given (A, B) with B of full column rank m and a self-conjugate set of n poles, it finds
//! K with eig(A − BK) = poles. Each closed-loop eigenvector x_i must lie in the admissible
//! subspace S_i = {x : U1ᵀ(A − λ_i I)x = 0}, where B = [U0 U1][Z; 0]. Among all such bases
//! X = [x_1 … x_n] (unit columns) it looks for a well-conditioned one, which makes the
//! assigned poles insensitive to errors in (A, B) (Kautsky, Nichols & Van Dooren 1985):
//! coordinate ascent on |det X|, the idea of KNV's method 0 and of Tits & Yang's method.
//! A real pole's column becomes the projection onto S_i of the vector orthogonal to the
//! other columns (KNV0's step, the exact maximiser of |det X| over that column); a complex
//! pair (x, x̄) is maximised jointly, in closed form: with z, z̄ the two rows of X⁻¹ that
//! belong to it, |det X| is proportional to |zᴴx|² − |z̄ᴴx|², a Hermitian form of rank 2
//! whose positive eigenvector is written down from a 2 × 2 problem (Tits & Yang's complex
//! step, without their eigen-solver). Then A − BK = XΛX⁻¹ gives K.
//!
//! The ascent ends at a local maximum; on some sets (the tuned preset among them) a start
//! ends at one about twice as ill-conditioned as the best, so [`PlaceOptions::starts`] fixed
//! starts run [`PlaceOptions::trial_sweeps`] sweeps each and the first within 2 % of the best
//! κ goes on (see `best_basis`).
//!
//! **Continuity.** Every step is a smooth function of the current basis and of the poles:
//! orthogonal projections (never a choice of basis inside S_i), rank-one and rank-two
//! updates of X⁻¹, normalisations, a square root of a positive number. The starts are
//! projections of fixed vectors, the sweep order is the order of the poles (pairs adjacent,
//! as given), the choice among the starts has a 2 % margin, and the iteration runs until the
//! basis moves by less than [`PlaceOptions::tolerance`] in a sweep, far below anything a
//! gain notices. So a few ulps in the poles or in (A, B) move K by a few ulps' worth, never
//! to another of the many gains that place a repeated pole.
//!
//! **The second-order form.** For A = [0 I; A21 A22] and B = [0; B2] with B2 invertible
//! (the arm's linearization: B2 = M0⁻¹), S_i = {[y; λ_i y] : y ∈ Cᵐ} whatever the plant: the
//! closed-loop eigenstructure is chosen from the poles alone, and the plant enters only
//! through K = B2⁻¹([A21 A22] − [A_cl,21 A_cl,22]), an affine function of A21, A22 and
//! B2⁻¹. This form takes no SVD, and the same poles give the same closed-loop matrix
//! A − BK on every plant, payload and platform (only basic IEEE operations, no libm).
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
    /// Stop when the unit-column eigenvector basis moves by less than this in a sweep
    /// (Frobenius norm of the change).
    pub tolerance: f64,
    /// Number of fixed starts tried.
    pub starts: usize,
    /// Sweeps of each start before the best one is chosen to go on.
    pub trial_sweeps: usize,
}

impl Default for PlaceOptions {
    fn default() -> Self {
        PlaceOptions {
            // Sets of many real poles converge slowest (coordinate ascent); some still move
            // by ~1e-6 a sweep after 3000 sweeps, with κ within 5 % of scipy's by then.
            max_sweeps: 5000,
            // Round-off alone moves a converged basis by ~1e-14 per sweep.
            tolerance: 1e-12,
            // Four starts bring all 270 sets tested within 5 % of scipy's κ (one start
            // leaves 2.07 × on the tuned preset, 2.6 × on a set with a triple pair); 16
            // trial sweeps already told the good starts from the bad on those sets.
            starts: 4,
            trial_sweeps: 32,
        }
    }
}

/// Which admissible subspaces the placement worked with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Form {
    /// A = [0 I; A21 A22], B = [0; B2]: eigenvectors [y; λy], K through B2⁻¹.
    SecondOrder,
    /// Any (A, B): admissible bases from SVDs, K through the QR factors of B.
    General,
}

/// The result of a placement.
#[derive(Debug, Clone, PartialEq)]
pub struct Placement {
    /// The state-feedback gain (m × n), u = −K x.
    pub gain: DMatrix<f64>,
    /// Eigenvalues of A − BK, sorted (see [`crate::eigen::pole_order`]).
    pub achieved: Vec<Pole>,
    /// The closed-loop eigenvectors (unit columns), one per pole in the placement's order:
    /// each complex pair as (x for Im λ > 0, x̄), pairs and real poles as first given.
    pub eigenvectors: DMatrix<C>,
    /// The poles in that order (a pair's two entries averaged into exact conjugates).
    pub poles: Vec<Pole>,
    /// κ(X) = σ_max/σ_min of [`Placement::eigenvectors`], the robustness measure (the
    /// eigenvalue sensitivities are bounded by κ(X)·‖ΔA‖).
    pub condition: f64,
    /// Sweeps performed, over all starts.
    pub sweeps: usize,
    /// The admissible subspaces used.
    pub form: Form,
}

/// Places the 12 poles of the 12-state, 6-input pair (A, B): returns K (6 × 12) such that
/// eig(A − BK) = poles.
pub fn place_poles(a: &Mat12, b: &Mat12x6, poles: &[Pole]) -> Result<SMatrix<f64, 6, 12>> {
    let p = place_poles_12(a, b, poles)?;
    Ok(SMatrix::<f64, 6, 12>::from_column_slice(p.gain.as_slice()))
}

/// [`place`] on the fixed-size pair, default options.
pub fn place_poles_12(a: &Mat12, b: &Mat12x6, poles: &[Pole]) -> Result<Placement> {
    let ad = DMatrix::from_column_slice(12, 12, a.as_slice());
    let bd = DMatrix::from_column_slice(12, 6, b.as_slice());
    place(&ad, &bd, poles, PlaceOptions::default())
}

/// |z| without libm's hypot (whose last bit differs between platforms).
fn modulus(z: C) -> f64 {
    z.norm_sqr().sqrt()
}

fn same(a: C, b: C) -> bool {
    modulus(a - b) <= 1e-12 * 1f64.max(modulus(a))
}

/// Checks the pole set: right count, self-conjugate, multiplicities ≤ rank B. Returns the
/// poles in the order first given, each pair as (λ, λ̄) with Im λ > 0 and its two entries
/// averaged into exact conjugates (so that either entry moves the pair continuously).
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
                let q = poles[j];
                let up = C::new(0.5 * (p.re + q.re), 0.5 * (p.im.abs() + q.im.abs()));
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

/// The admissible eigenvector subspaces, one per pole, by their orthogonal projectors
/// (which, unlike a basis, are unique and smooth in the data).
enum Subspaces {
    /// S_i = {[y; λ_i y]}: P_i z = [w; λ_i w] with w = (z_top + λ̄_i z_bot)/(1 + |λ_i|²).
    SecondOrder { m: usize },
    /// An orthonormal basis K_i (n × m) of each S_i: P_i z = K_i K_iᴴ z.
    Basis(Vec<DMatrix<C>>),
}

impl Subspaces {
    /// Writes the projection of z onto S_i (pole λ) into `out`.
    fn project(&self, i: usize, lam: C, z: &DVector<C>, out: &mut DVector<C>) {
        match self {
            Subspaces::SecondOrder { m } => {
                let m = *m;
                let scale = 1.0 / (1.0 + lam.norm_sqr());
                for r in 0..m {
                    let w = (z[r] + lam.conj() * z[m + r]) * scale;
                    out[r] = w;
                    out[m + r] = lam * w;
                }
            }
            Subspaces::Basis(k) => out.copy_from(&(&k[i] * (k[i].adjoint() * z))),
        }
    }
}

/// Whether (A, B) is [0 I; A21 A22], [0; B2] exactly (n = 2m).
fn is_second_order(a: &DMatrix<f64>, b: &DMatrix<f64>) -> bool {
    let (n, m) = (a.nrows(), b.ncols());
    if n != 2 * m {
        return false;
    }
    for r in 0..m {
        for c in 0..n {
            let want = if c == m + r { 1.0 } else { 0.0 };
            if a[(r, c)] != want {
                return false;
            }
        }
        for c in 0..m {
            if b[(r, c)] != 0.0 {
                return false;
            }
        }
    }
    true
}

/// The fixed pseudo-random numbers of the start: splitmix64 (integer arithmetic, so the
/// same on every platform), mapped to [−1, 1).
struct StartNumbers(u64);

impl StartNumbers {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 * (2.0 / (1u64 << 53) as f64) - 1.0
    }
}

/// X⁻¹, or None if X is singular.
fn inverse(x: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    x.clone().lu().try_inverse()
}

// The ascent keeps X in real form Xr: a pair's columns x, x̄ as (Re x, Im x), a real pole's
// as x. Then X = Xr·M with M = [[1, 1], [i, −i]] on each pair, so row i of X⁻¹ (the dual
// of x) is (ρ_re − iρ_im)/2 from the rows ρ_re, ρ_im of Xr⁻¹, a pair's update is one real
// rank-2 update of Xr⁻¹, and κ(X) = κ(Xr·S), S = √2 on the pairs' columns (M/√2 is unitary).

/// X (complex, unit columns) from its real form.
fn complex_form(xr: &DMatrix<f64>, poles: &[C]) -> DMatrix<C> {
    let n = poles.len();
    let mut x = DMatrix::<C>::zeros(n, n);
    let mut c = 0;
    while c < n {
        if poles[c].im == 0.0 {
            for r in 0..n {
                x[(r, c)] = C::new(xr[(r, c)], 0.0);
            }
            c += 1;
        } else {
            for r in 0..n {
                x[(r, c)] = C::new(xr[(r, c)], xr[(r, c + 1)]);
                x[(r, c + 1)] = C::new(xr[(r, c)], -xr[(r, c + 1)]);
            }
            c += 2;
        }
    }
    x
}

/// σ_max/σ_min of X from its real form (∞ if singular or the SVD fails).
fn condition_of_real_form(xr: &DMatrix<f64>, poles: &[C]) -> f64 {
    let mut scaled = xr.clone();
    for c in 0..poles.len() {
        if poles[c].im != 0.0 {
            scaled.column_mut(c).scale_mut(core::f64::consts::SQRT_2);
        }
    }
    match scaled.try_svd(false, false, f64::EPSILON, SVD_ITERATIONS) {
        Some(svd) => {
            let sv = &svd.singular_values;
            let (lo, hi) = sv.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), v| {
                (lo.min(*v), hi.max(*v))
            });
            if lo > 0.0 { hi / lo } else { f64::INFINITY }
        }
        None => f64::INFINITY,
    }
}

/// Scratch vectors of the ascent (allocated once).
struct Scratch {
    z: DVector<C>,
    zb: DVector<C>,
    p: DVector<C>,
    q: DVector<C>,
    col: DVector<C>,
    new: [DVector<f64>; 2],
    w: [DVector<f64>; 2],
    g: [DVector<f64>; 2],
}

impl Scratch {
    fn new(n: usize) -> Scratch {
        let v = || DVector::<C>::zeros(n);
        let r = || [DVector::<f64>::zeros(n), DVector::<f64>::zeros(n)];
        Scratch {
            z: v(),
            zb: v(),
            p: v(),
            q: v(),
            col: v(),
            new: r(),
            w: r(),
            g: r(),
        }
    }
}

/// Replaces columns i … i + k − 1 (k = 1 or 2) of Xr by `new` and updates Xr⁻¹ by the
/// Sherman–Morrison–Woodbury formula: with U the change of the columns and W = Xr⁻¹U,
/// (Xr + U Eᵀ)⁻¹ = Xr⁻¹ − W (I + EᵀW)⁻¹ Eᵀ Xr⁻¹. Returns false (changing nothing) if the
/// new Xr would be singular.
fn replace_columns(
    xr: &mut DMatrix<f64>,
    xrinv: &mut DMatrix<f64>,
    i: usize,
    k: usize,
    s: &mut Scratch,
) -> bool {
    let n = xr.nrows();
    {
        let inv = xrinv.as_slice();
        let x = xr.as_slice();
        for j in 0..k {
            let w = s.w[j].as_mut_slice();
            let new = s.new[j].as_slice();
            let old = &x[(i + j) * n..(i + j + 1) * n];
            w.fill(0.0);
            for c in 0..n {
                let uc = new[c] - old[c];
                let col = &inv[c * n..(c + 1) * n];
                for (wr, ir) in w.iter_mut().zip(col) {
                    *wr += ir * uc;
                }
            }
        }
    }
    // (I + EᵀW)⁻¹ Eᵀ Xr⁻¹, a 1 × 1 or 2 × 2 system.
    if k == 1 {
        let d = 1.0 + s.w[0][i];
        if d.abs() < 1e-14 {
            return false;
        }
        for c in 0..n {
            s.g[0][c] = xrinv[(i, c)] / d;
        }
    } else {
        let (s00, s01) = (1.0 + s.w[0][i], s.w[1][i]);
        let (s10, s11) = (s.w[0][i + 1], 1.0 + s.w[1][i + 1]);
        let det = s00 * s11 - s01 * s10;
        if det.abs() < 1e-14 {
            return false;
        }
        for c in 0..n {
            let (r0, r1) = (xrinv[(i, c)], xrinv[(i + 1, c)]);
            s.g[0][c] = (s11 * r0 - s01 * r1) / det;
            s.g[1][c] = (s00 * r1 - s10 * r0) / det;
        }
    }
    let inv = xrinv.as_mut_slice();
    for c in 0..n {
        let col = &mut inv[c * n..(c + 1) * n];
        for j in 0..k {
            let gc = s.g[j][c];
            for (ir, wr) in col.iter_mut().zip(s.w[j].as_slice()) {
                *ir -= wr * gc;
            }
        }
    }
    for j in 0..k {
        xr.set_column(i + j, &s.new[j]);
    }
    true
}

fn unit(mut v: DVector<C>) -> Option<DVector<C>> {
    let norm = v.norm();
    (norm > 1e-300).then(|| {
        v /= C::new(norm, 0.0);
        v
    })
}

fn real_part(v: &DVector<C>) -> DVector<C> {
    v.map(|c| C::new(c.re, 0.0))
}

/// The start, in real form: column c is the projection onto S_c of a fixed pseudo-random
/// vector f_c (complex, or its real part for a real pole; `attempt` picks another draw),
/// normalised. Structured starts (the columns of a DFT matrix, say) can sit on a symmetric
/// manifold the ascent never leaves, ending at a poor local maximum.
fn start(spaces: &Subspaces, poles: &[C], attempt: u64) -> Option<DMatrix<f64>> {
    let n = poles.len();
    let mut numbers = StartNumbers(0x5EED_0000 + attempt);
    let mut xr = DMatrix::<f64>::zeros(n, n);
    let mut col = DVector::<C>::zeros(n);
    let mut f = DVector::<C>::zeros(n);
    let mut c = 0;
    while c < n {
        for r in 0..n {
            f[r] = C::new(numbers.next(), numbers.next());
        }
        let lam = poles[c];
        if lam.im == 0.0 {
            spaces.project(c, lam, &real_part(&f), &mut col);
            let x = unit(real_part(&col))?;
            xr.set_column(c, &x.map(|v| v.re));
            c += 1;
        } else {
            spaces.project(c, lam, &f, &mut col);
            let x = unit(col.clone())?;
            xr.set_column(c, &x.map(|v| v.re));
            xr.set_column(c + 1, &x.map(|v| v.im));
            c += 2;
        }
    }
    Some(xr)
}

/// Coordinate ascent on |det X| over the admissible subspaces (see the module docs), on
/// the real form Xr and its inverse.
fn ascend(
    spaces: &Subspaces,
    poles: &[C],
    opts: PlaceOptions,
    mut xr: DMatrix<f64>,
    mut xrinv: DMatrix<f64>,
) -> Result<(DMatrix<f64>, DMatrix<f64>, usize)> {
    let n = poles.len();
    let mut sweeps = 0;
    let mut s = Scratch::new(n);
    let mut before = xr.clone();
    while sweeps < opts.max_sweeps {
        sweeps += 1;
        before.copy_from(&xr);
        let mut i = 0;
        while i < n {
            let lam = poles[i];
            if lam.im == 0.0 {
                // KNV0: the column in S_i most orthogonal to the others (row i of Xr⁻¹).
                for c in 0..n {
                    s.z[c] = C::new(xrinv[(i, c)], 0.0);
                }
                spaces.project(i, lam, &s.z, &mut s.col);
                let norm = s.col.iter().map(|v| v.re * v.re).sum::<f64>().sqrt();
                if norm > 1e-300 {
                    for r in 0..n {
                        s.new[0][r] = s.col[r].re / norm;
                    }
                    replace_columns(&mut xr, &mut xrinv, i, 1, &mut s);
                }
                i += 1;
                continue;
            }
            // The pair: maximise |zᴴx|² − |z̄ᴴx|² over unit x ∈ S_i, with z the dual of x
            // and z̄ that of x̄. In the span of p = P_i z, q = P_i z̄ this is the 2 × 2
            // problem [[P, c], [−c̄, −Q]] with P = |p|², Q = |q|², c = pᴴq, whose
            // eigenvalues are real with opposite signs; the current x has the value 1 > 0,
            // so the positive one continues it: ν = ((P − Q) + √((P − Q)² + 4(PQ − |c|²)))/2,
            // eigenvector (Q + ν, −c̄).
            for c in 0..n {
                // conj((ρ_re − iρ_im)/2), without the factor ½ (a scale changes nothing).
                s.z[c] = C::new(xrinv[(i, c)], xrinv[(i + 1, c)]);
                s.zb[c] = s.z[c].conj();
            }
            spaces.project(i, lam, &s.z, &mut s.p);
            spaces.project(i, lam, &s.zb, &mut s.q);
            let (pp, qq) = (s.p.norm_squared(), s.q.norm_squared());
            let c = s.p.dotc(&s.q);
            let disc = ((pp - qq) * (pp - qq) + 4.0 * (pp * qq - c.norm_sqr())).max(0.0);
            let nu = 0.5 * ((pp - qq) + disc.sqrt());
            let (alpha, beta) = (C::new(qq + nu, 0.0), -c.conj());
            for r in 0..n {
                s.col[r] = s.p[r] * alpha + s.q[r] * beta;
            }
            let norm = s.col.norm();
            if norm > 1e-300 {
                for r in 0..n {
                    s.new[0][r] = s.col[r].re / norm;
                    s.new[1][r] = s.col[r].im / norm;
                }
                replace_columns(&mut xr, &mut xrinv, i, 2, &mut s);
            }
            i += 2;
        }
        // The change of X itself: a pair's two columns x, x̄ each move by |Δ Re| + i|Δ Im|.
        let mut moved = 0.0f64;
        let (now, then) = (xr.as_slice(), before.as_slice());
        for c in 0..n {
            let d: f64 = (c * n..(c + 1) * n)
                .map(|k| (now[k] - then[k]) * (now[k] - then[k]))
                .sum();
            let pair = poles[c].im != 0.0;
            moved += if pair { 2.0 * d } else { d };
        }
        let moved = moved.sqrt();
        // A fresh inverse now and then keeps the rank-one updates from drifting.
        if sweeps % 8 == 0 || moved <= opts.tolerance || sweeps == opts.max_sweeps {
            xrinv = inverse(&xr).ok_or(PumaError::Singular {
                what: "eigenvector basis X",
                rcond: 0.0,
            })?;
        }
        if moved <= opts.tolerance {
            break;
        }
    }
    Ok((xr, xrinv, sweeps))
}

/// The best-conditioned basis the ascent reaches from [`PlaceOptions::starts`] fixed starts.
/// The coordinate ascent ends at a local maximum of |det X|, and on some sets (the tuned
/// preset among them) some starts end at one twice as ill-conditioned. Every start runs
/// [`PlaceOptions::trial_sweeps`] sweeps; the first within 2 % of the best κ goes on to
/// convergence. The margin keeps starts that head for the same optimum (in other
/// coordinates of the joints: another gain) from trading places by round-off; a start
/// bound for a worse maximum is already far behind. Returns Xr, Xr⁻¹, κ(X) and the sweeps
/// of all starts.
fn best_basis(
    spaces: &Subspaces,
    poles: &[C],
    opts: PlaceOptions,
) -> Result<(DMatrix<f64>, DMatrix<f64>, f64, usize)> {
    let trial = PlaceOptions {
        max_sweeps: opts.trial_sweeps.min(opts.max_sweeps),
        ..opts
    };
    let mut trials = Vec::with_capacity(opts.starts);
    let mut sweeps = 0;
    let mut attempt = 0u64;
    // A start whose projections are dependent (not seen on any pole set) is replaced by the
    // next draw.
    while trials.len() < opts.starts.max(1) && attempt < 4 * opts.starts.max(1) as u64 {
        let x0 = start(spaces, poles, attempt);
        attempt += 1;
        let Some((x0, xinv0)) = x0.and_then(|x| inverse(&x).map(|i| (x, i))) else {
            continue;
        };
        let (xr, xrinv, k) = ascend(spaces, poles, trial, x0, xinv0)?;
        sweeps += k;
        let kappa = condition_of_real_form(&xr, poles);
        trials.push((xr, xrinv, kappa, k < trial.max_sweeps));
    }
    let best = trials.iter().map(|r| r.2).fold(f64::INFINITY, f64::min);
    let (xr, xrinv, kappa, converged) =
        trials
            .into_iter()
            .find(|r| r.2 <= best * 1.02)
            .ok_or(PumaError::Singular {
                what: "start eigenvector basis X",
                rcond: 0.0,
            })?;
    if converged {
        return Ok((xr, xrinv, kappa, sweeps));
    }
    let rest = PlaceOptions {
        max_sweeps: opts.max_sweeps - trial.max_sweeps,
        ..opts
    };
    let (xr, xrinv, k) = ascend(spaces, poles, rest, xr, xrinv)?;
    let kappa = condition_of_real_form(&xr, poles);
    Ok((xr, xrinv, kappa, sweeps + k))
}

/// σ_max/σ_min of a complex matrix (∞ if singular or the SVD fails).
fn condition_number(x: &DMatrix<C>) -> f64 {
    match x
        .clone()
        .try_svd(false, false, f64::EPSILON, SVD_ITERATIONS)
    {
        Some(svd) => {
            let s = &svd.singular_values;
            let (lo, hi) = s.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), v| {
                (lo.min(*v), hi.max(*v))
            });
            if lo > 0.0 { hi / lo } else { f64::INFINITY }
        }
        None => f64::INFINITY,
    }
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
    let bnorm = b.norm().max(f64::MIN_POSITIVE);
    let rank = (0..m).filter(|&i| z[(i, i)].abs() > 1e-12 * bnorm).count();
    if rank < m {
        return Err(PumaError::RankDeficientInput { rank, columns: m });
    }
    let poles = normalise_poles(poles, n, m)?;
    let form = if is_second_order(a, b) {
        Form::SecondOrder
    } else {
        Form::General
    };
    let (spaces, u0) = match form {
        // B2 is invertible (B has full column rank), so (A, B) is controllable.
        Form::SecondOrder => (Subspaces::SecondOrder { m }, None),
        Form::General => {
            check_controllable(a, b)?;
            let u = full_q(b, &qr.q());
            let u0 = u.columns(0, m).into_owned();
            let u1t = to_complex(&u.columns(m, n - m).transpose());
            let ac = to_complex(a);
            let mut bases: Vec<DMatrix<C>> = Vec::with_capacity(n);
            for p in &poles {
                let mut shifted = ac.clone();
                for i in 0..n {
                    shifted[(i, i)] -= *p;
                }
                let constraint = &u1t * shifted;
                let basis = if p.im == 0.0 {
                    // A real pole has a real admissible subspace; a real basis keeps X real.
                    real_null_space(&constraint.map(|c| c.re), m).map(|s| to_complex(&s))
                } else {
                    null_space(&constraint, m)
                };
                bases.push(basis.ok_or(NO_SVD)?);
            }
            (Subspaces::Basis(bases), Some(u0))
        }
    };
    let (xr, xrinv, condition, sweeps) = best_basis(&spaces, &poles, opts)?;
    // A − BK = X Λ X⁻¹ = Xr Λr Xr⁻¹, Λr with [[α, β], [−β, α]] for each pair α ± iβ.
    let mut xl = xr.clone();
    let mut c = 0;
    while c < n {
        let p = poles[c];
        if p.im == 0.0 {
            xl.column_mut(c).scale_mut(p.re);
            c += 1;
        } else {
            let (re, im) = (xr.column(c), xr.column(c + 1));
            let first = re * p.re - im * p.im;
            let second = re * p.im + im * p.re;
            xl.set_column(c, &first);
            xl.set_column(c + 1, &second);
            c += 2;
        }
    }
    let acl = xl * xrinv;
    let gain =
        match u0 {
            None => {
                let lu = b.view((m, 0), (m, m)).into_owned().lu();
                let rhs = a.rows(m, m) - acl.rows(m, m);
                lu.solve(&rhs).ok_or(PumaError::Singular {
                    what: "lower block B2 of B",
                    rcond: 0.0,
                })?
            }
            Some(u0) => {
                let zinv = z.view((0, 0), (m, m)).into_owned().try_inverse().ok_or(
                    PumaError::Singular {
                        what: "R factor of B",
                        rcond: 0.0,
                    },
                )?;
                zinv * u0.transpose() * (a - &acl)
            }
        };
    let closed = a - b * &gain;
    let achieved = achieved_poles(&closed)?;
    let mut requested: Vec<Pole> = poles.clone();
    crate::eigen::sort_poles(&mut requested);
    for (got, want) in achieved.iter().zip(&requested) {
        if modulus(got - want) > 1e-6 * 1f64.max(modulus(*want)) {
            return Err(PumaError::PlacementFailed {
                achieved: *got,
                requested: *want,
            });
        }
    }
    Ok(Placement {
        gain,
        achieved,
        eigenvectors: complex_form(&xr, &poles),
        poles,
        condition,
        sweeps,
        form,
    })
}

/// κ of the eigenvectors of a real square matrix (unit columns; for an eigenvalue of
/// multiplicity k, an orthonormal basis of its k-dimensional eigenspace). ∞ if a repeated
/// eigenvalue has fewer than k independent eigenvectors (a Jordan block), `None` if the
/// eigenvalues cannot be computed. For gains that were not placed here (the paper's
/// printed ones); a placement reports the κ of its own basis, [`Placement::condition`].
pub fn eigenvector_condition(m: &DMatrix<f64>) -> Option<f64> {
    let n = m.nrows();
    let eig = achieved_poles(m).ok()?;
    let scale = m.norm().max(f64::MIN_POSITIVE);
    let mc = to_complex(m);
    let mut x = DMatrix::<C>::zeros(n, n);
    let mut col = 0;
    let mut i = 0;
    while i < n {
        // Eigenvalues within 1e-8 (relative) are one cluster, of multiplicity k.
        let lam = eig[i];
        let k = eig[i..]
            .iter()
            .take_while(|p| modulus(**p - lam) <= 1e-8 * 1f64.max(modulus(lam)))
            .count();
        let mut shifted = mc.clone();
        for r in 0..n {
            shifted[(r, r)] -= lam;
        }
        let svd = shifted.try_svd(false, true, f64::EPSILON, SVD_ITERATIONS)?;
        let vt = svd.v_t?;
        let mut idx: Vec<usize> = (0..n).collect();
        idx.sort_by(|&a, &b| svd.singular_values[a].total_cmp(&svd.singular_values[b]));
        if svd.singular_values[idx[k - 1]] > 1e-7 * scale {
            return Some(f64::INFINITY);
        }
        for &j in idx.iter().take(k) {
            for r in 0..n {
                x[(r, col)] = vt[(j, r)].conj();
            }
            col += 1;
        }
        i += k;
    }
    Some(condition_number(&x))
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

/// Eigenvalues of A − BK for a 12-state system, sorted.
pub fn closed_loop_poles(a: &Mat12, b: &Mat12x6, k: &SMatrix<f64, 6, 12>) -> Option<[Pole; 12]> {
    eigenvalues(&(a - b * k))
}

/// κ of the eigenvectors of A − BK for a 12-state system (see [`eigenvector_condition`]).
pub fn closed_loop_condition(a: &Mat12, b: &Mat12x6, k: &SMatrix<f64, 6, 12>) -> Option<f64> {
    eigenvector_condition(&DMatrix::from_column_slice(12, 12, (a - b * k).as_slice()))
}
