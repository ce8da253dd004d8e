//! Eigenvalues (poles) of real square matrices, in a stable order, without allocation.
//!
//! Balancing, reduction to upper Hessenberg form by stabilised elementary similarity
//! transforms, then the Francis double-shift QR iteration with exceptional shifts (the
//! EISPACK `balanc`/`elmhes`/`hqr` sequence). nalgebra's Schur decomposition is not used:
//! it has no exceptional shifts and never returns on some closed-loop matrices with
//! repeated eigenvalues (a 6-fold pole, for instance), which pole placement produces on
//! purpose.

use core::cmp::Ordering;

use nalgebra::Complex;

use crate::Mat12;

/// A complex number, re + j·im.
pub type Pole = Complex<f64>;

/// Orders poles by real part (most negative first), then by imaginary part (negative
/// first), so a conjugate pair is adjacent as (a − bj, a + bj). Real parts within a
/// relative 1e-9 count as equal, so that round-off does not reorder a plot from one refresh
/// to the next.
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
    poles.sort_unstable_by(pole_order);
}

/// Eigenvalues of a real 12×12 matrix, sorted with [`pole_order`]; complex ones come in
/// exact conjugate pairs. `None` if the input is not finite or the QR iteration does not
/// converge (never seen; reported rather than looping).
pub fn eigenvalues(m: &Mat12) -> Option<[Pole; 12]> {
    let mut a = [0.0f64; 144];
    for i in 0..12 {
        for j in 0..12 {
            a[i * 12 + j] = m[(i, j)];
        }
    }
    let mut out = [Pole::new(0.0, 0.0); 12];
    eigenvalues_in_place(&mut a, 12, &mut out)?;
    sort_poles(&mut out);
    Some(out)
}

/// Eigenvalues of the n×n row-major matrix in `a` (destroyed), written to `out` (length n),
/// unsorted. `None` if not finite or not converged.
pub fn eigenvalues_in_place(a: &mut [f64], n: usize, out: &mut [Pole]) -> Option<()> {
    assert_eq!(a.len(), n * n);
    assert_eq!(out.len(), n);
    if a.iter().any(|x| !x.is_finite()) {
        return None;
    }
    balance(a, n);
    hessenberg(a, n);
    hqr(a, n, out)
}

#[inline(always)]
fn at(a: &[f64], n: usize, i: usize, j: usize) -> f64 {
    a[i * n + j]
}

/// Diagonal similarity scaling by powers of 2 so that rows and columns have similar norms.
fn balance(a: &mut [f64], n: usize) {
    const RADIX: f64 = 2.0;
    let sqrdx = RADIX * RADIX;
    let mut done = false;
    while !done {
        done = true;
        for i in 0..n {
            let (mut r, mut c) = (0.0, 0.0);
            for j in 0..n {
                if j != i {
                    c += at(a, n, j, i).abs();
                    r += at(a, n, i, j).abs();
                }
            }
            if c != 0.0 && r != 0.0 {
                let mut g = r / RADIX;
                let mut f = 1.0;
                let s = c + r;
                while c < g {
                    f *= RADIX;
                    c *= sqrdx;
                }
                g = r * RADIX;
                while c > g {
                    f /= RADIX;
                    c /= sqrdx;
                }
                if (c + r) / f < 0.95 * s {
                    done = false;
                    let g = 1.0 / f;
                    for j in 0..n {
                        a[i * n + j] *= g;
                    }
                    for j in 0..n {
                        a[j * n + i] *= f;
                    }
                }
            }
        }
    }
}

/// Reduction to upper Hessenberg form by elimination with partial pivoting.
fn hessenberg(a: &mut [f64], n: usize) {
    for m in 1..n.saturating_sub(1) {
        let mut x = 0.0f64;
        let mut piv = m;
        for j in m..n {
            if at(a, n, j, m - 1).abs() > x.abs() {
                x = at(a, n, j, m - 1);
                piv = j;
            }
        }
        if piv != m {
            for j in (m - 1)..n {
                a.swap(piv * n + j, m * n + j);
            }
            for j in 0..n {
                a.swap(j * n + piv, j * n + m);
            }
        }
        if x != 0.0 {
            for i in (m + 1)..n {
                let mut y = at(a, n, i, m - 1);
                if y != 0.0 {
                    y /= x;
                    a[i * n + m - 1] = 0.0;
                    for j in m..n {
                        a[i * n + j] -= y * at(a, n, m, j);
                    }
                    for j in 0..n {
                        a[j * n + m] += y * at(a, n, j, i);
                    }
                }
            }
        }
    }
}

/// Francis double-shift QR on an upper Hessenberg matrix.
fn hqr(a: &mut [f64], n: usize, wri: &mut [Pole]) -> Option<()> {
    let idx = |i: isize, j: isize| (i as usize) * n + j as usize;
    let eps = f64::EPSILON;
    let mut anorm = 0.0;
    for i in 0..n {
        for j in i.saturating_sub(1)..n {
            anorm += at(a, n, i, j).abs();
        }
    }
    let mut nn = n as isize - 1;
    let mut t = 0.0;
    while nn >= 0 {
        let mut its = 0;
        loop {
            let mut l = nn;
            while l > 0 {
                let mut s = a[idx(l - 1, l - 1)].abs() + a[idx(l, l)].abs();
                if s == 0.0 {
                    s = anorm;
                }
                if a[idx(l, l - 1)].abs() <= eps * s {
                    a[idx(l, l - 1)] = 0.0;
                    break;
                }
                l -= 1;
            }
            let mut x = a[idx(nn, nn)];
            if l == nn {
                wri[nn as usize] = Pole::new(x + t, 0.0);
                nn -= 1;
                break;
            }
            let mut y = a[idx(nn - 1, nn - 1)];
            let mut w = a[idx(nn, nn - 1)] * a[idx(nn - 1, nn)];
            if l == nn - 1 {
                let p = 0.5 * (y - x);
                let q = p * p + w;
                let mut z = q.abs().sqrt();
                x += t;
                if q >= 0.0 {
                    z = p + z.copysign(p);
                    let hi = x + z;
                    let lo = if z != 0.0 { x - w / z } else { hi };
                    wri[(nn - 1) as usize] = Pole::new(hi, 0.0);
                    wri[nn as usize] = Pole::new(lo, 0.0);
                } else {
                    wri[nn as usize] = Pole::new(x + p, -z);
                    wri[(nn - 1) as usize] = Pole::new(x + p, z);
                }
                nn -= 2;
                break;
            }
            if its == 60 {
                return None;
            }
            if its % 10 == 0 && its > 0 {
                // Exceptional shift: breaks the cycles of the standard Francis shift.
                t += x;
                for i in 0..=nn {
                    a[idx(i, i)] -= x;
                }
                let s = a[idx(nn, nn - 1)].abs() + a[idx(nn - 1, nn - 2)].abs();
                x = 0.75 * s;
                y = x;
                w = -0.4375 * s * s;
            }
            its += 1;
            let (mut p, mut q, mut r);
            let mut m = nn - 2;
            loop {
                let z = a[idx(m, m)];
                let rr = x - z;
                let ss = y - z;
                p = (rr * ss - w) / a[idx(m + 1, m)] + a[idx(m, m + 1)];
                q = a[idx(m + 1, m + 1)] - z - rr - ss;
                r = a[idx(m + 2, m + 1)];
                let s = p.abs() + q.abs() + r.abs();
                p /= s;
                q /= s;
                r /= s;
                if m == l {
                    break;
                }
                let u = a[idx(m, m - 1)].abs() * (q.abs() + r.abs());
                let v =
                    p.abs() * (a[idx(m - 1, m - 1)].abs() + z.abs() + a[idx(m + 1, m + 1)].abs());
                if u <= eps * v {
                    break;
                }
                m -= 1;
            }
            for i in m..(nn - 1) {
                a[idx(i + 2, i)] = 0.0;
                if i != m {
                    a[idx(i + 2, i - 1)] = 0.0;
                }
            }
            let mut k = m;
            while k < nn {
                if k != m {
                    p = a[idx(k, k - 1)];
                    q = a[idx(k + 1, k - 1)];
                    r = if k + 1 != nn {
                        a[idx(k + 2, k - 1)]
                    } else {
                        0.0
                    };
                    x = p.abs() + q.abs() + r.abs();
                    if x != 0.0 {
                        p /= x;
                        q /= x;
                        r /= x;
                    }
                }
                let s = (p * p + q * q + r * r).sqrt().copysign(p);
                if s != 0.0 {
                    if k == m {
                        if l != m {
                            a[idx(k, k - 1)] = -a[idx(k, k - 1)];
                        }
                    } else {
                        a[idx(k, k - 1)] = -s * x;
                    }
                    p += s;
                    x = p / s;
                    y = q / s;
                    let z = r / s;
                    q /= p;
                    r /= p;
                    for j in k..=nn {
                        let mut pp = a[idx(k, j)] + q * a[idx(k + 1, j)];
                        if k + 1 != nn {
                            pp += r * a[idx(k + 2, j)];
                            a[idx(k + 2, j)] -= pp * z;
                        }
                        a[idx(k + 1, j)] -= pp * y;
                        a[idx(k, j)] -= pp * x;
                    }
                    let mmin = if nn < k + 3 { nn } else { k + 3 };
                    for i in l..=mmin {
                        let mut pp = x * a[idx(i, k)] + y * a[idx(i, k + 1)];
                        if k + 1 != nn {
                            pp += z * a[idx(i, k + 2)];
                            a[idx(i, k + 2)] -= pp * r;
                        }
                        a[idx(i, k + 1)] -= pp * q;
                        a[idx(i, k)] -= pp;
                    }
                }
                k += 1;
            }
            if l + 1 >= nn {
                break;
            }
        }
    }
    Some(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn companion_matrix_roots() {
        // (s+1)(s+2)(s²+2s+5) = s⁴ + 5s³ + 13s² + 19s + 10: roots −1, −2, −1 ± 2j.
        let mut a = [
            0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, -10.0, -19.0, -13.0, -5.0,
        ];
        let mut out = [Pole::new(0.0, 0.0); 4];
        eigenvalues_in_place(&mut a, 4, &mut out).unwrap();
        sort_poles(&mut out);
        let want = [
            Pole::new(-2.0, 0.0),
            Pole::new(-1.0, -2.0),
            Pole::new(-1.0, 0.0),
            Pole::new(-1.0, 2.0),
        ];
        for (g, w) in out.iter().zip(&want) {
            assert!((g - w).norm() < 1e-12, "{g} vs {w}");
        }
    }

    #[test]
    fn repeated_eigenvalues_converge() {
        // A similarity transform of diag(−2 ×6, −5 ×6): nalgebra's Schur never returns here.
        let d = Mat12::from_diagonal(&nalgebra::SVector::<f64, 12>::from_fn(|i, _| {
            if i < 6 { -2.0 } else { -5.0 }
        }));
        let t = Mat12::from_fn(|i, j| {
            if i == j {
                2.0
            } else {
                1.0 / (1.0 + (i + 2 * j) as f64)
            }
        });
        let m = t * d * t.try_inverse().unwrap();
        let ev = eigenvalues(&m).unwrap();
        for (k, e) in ev.iter().enumerate() {
            let want = if k < 6 { -5.0 } else { -2.0 };
            assert!((e - Pole::new(want, 0.0)).norm() < 1e-6, "{ev:?}");
        }
    }
}
