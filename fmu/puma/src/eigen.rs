//! Eigenvalues (poles) of 12×12 real matrices, in a stable order.

use core::cmp::Ordering;

use nalgebra::{Complex, Schur};

use crate::Mat12;

/// A complex number, re + j·im.
pub type Pole = Complex<f64>;

/// Orders poles by real part (most negative first), then by imaginary part (negative
/// first), so a conjugate pair is adjacent as (a − bj, a + bj). Ties within a relative
/// 1e-9 count as equal real parts, so that round-off does not reorder a plot from one
/// refresh to the next.
pub fn pole_order(a: &Pole, b: &Pole) -> Ordering {
    let scale = 1.0f64.max(a.norm()).max(b.norm());
    if (a.re - b.re).abs() > 1e-9 * scale {
        a.re.total_cmp(&b.re)
    } else {
        a.im.total_cmp(&b.im)
    }
}

/// Sorts poles in place with [`pole_order`].
pub fn sort_poles(poles: &mut [Pole]) {
    poles.sort_by(pole_order);
}

/// Eigenvalues of a real 12×12 matrix by the real Schur decomposition (Francis QR),
/// sorted with [`pole_order`]. Complex eigenvalues come in exact conjugate pairs.
/// Returns `None` only if the QR iteration fails to converge or the input is not finite.
pub fn eigenvalues(m: &Mat12) -> Option<[Pole; 12]> {
    if m.iter().any(|x| !x.is_finite()) {
        return None;
    }
    let schur = Schur::try_new(*m, f64::EPSILON, 10_000)?;
    let ev = schur.complex_eigenvalues();
    let mut out = [Pole::new(0.0, 0.0); 12];
    for (o, e) in out.iter_mut().zip(ev.iter()) {
        *o = *e;
    }
    // The 2×2 blocks give exact conjugates; make that explicit for exactly-real ones too.
    for o in out.iter_mut() {
        if o.im == 0.0 {
            o.im = 0.0; // normalise −0.0
        }
    }
    sort_poles(&mut out);
    Some(out)
}
