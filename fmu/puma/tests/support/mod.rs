//! Shared helpers of the integration tests: the reference-data reader and tolerances.
#![allow(dead_code)]

use std::path::PathBuf;

/// A 2-D float64 array read from a `.npy` file written by numpy.
pub struct Table {
    pub rows: usize,
    pub cols: usize,
    pub data: Vec<f64>,
}

impl Table {
    pub fn row(&self, i: usize) -> &[f64] {
        &self.data[i * self.cols..(i + 1) * self.cols]
    }
}

/// `tests/data/<name>` at the workspace root.
pub fn data_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/data")
        .join(name)
}

/// Reads a C-ordered little-endian float64 2-D `.npy` (format 1.0/2.0).
pub fn read_npy(name: &str) -> Table {
    let path = data_path(name);
    let bytes = std::fs::read(&path).unwrap_or_else(|e| {
        panic!(
            "{}: {e}; regenerate with `python tests/reference/make_core_reference.py`",
            path.display()
        )
    });
    assert_eq!(
        &bytes[..6],
        b"\x93NUMPY",
        "{} is not a .npy file",
        path.display()
    );
    let (header_len, start) = match bytes[6] {
        1 => (u16::from_le_bytes([bytes[8], bytes[9]]) as usize, 10),
        _ => (
            u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]) as usize,
            12,
        ),
    };
    let header = std::str::from_utf8(&bytes[start..start + header_len]).unwrap();
    assert!(
        header.contains("'descr': '<f8'"),
        "expected float64: {header}"
    );
    assert!(
        header.contains("'fortran_order': False"),
        "expected C order: {header}"
    );
    let shape = header
        .split("'shape': (")
        .nth(1)
        .unwrap()
        .split(')')
        .next()
        .unwrap();
    let dims: Vec<usize> = shape
        .split(',')
        .filter(|s| !s.trim().is_empty())
        .map(|s| s.trim().parse().unwrap())
        .collect();
    let (rows, cols) = (dims[0], if dims.len() > 1 { dims[1] } else { 1 });
    let body = &bytes[start + header_len..];
    assert_eq!(body.len(), rows * cols * 8, "truncated {}", path.display());
    let data = body
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
        .collect();
    Table { rows, cols, data }
}

/// Cuts a row into named consecutive fields.
pub struct Fields<'a> {
    row: &'a [f64],
    at: usize,
}

impl<'a> Fields<'a> {
    pub fn new(row: &'a [f64]) -> Self {
        Fields { row, at: 0 }
    }
    pub fn take(&mut self, n: usize) -> &'a [f64] {
        let s = &self.row[self.at..self.at + n];
        self.at += n;
        s
    }
    pub fn vec6(&mut self) -> puma::Vec6 {
        puma::Vec6::from_column_slice(self.take(6))
    }
    pub fn mat6(&mut self) -> puma::Mat6 {
        puma::Mat6::from_column_slice(self.take(36))
    }
}

/// max |x − y| / max(max |y|, floor).
pub fn rel_err(x: &[f64], y: &[f64], floor: f64) -> f64 {
    let num = x
        .iter()
        .zip(y)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    let den = y.iter().map(|b| b.abs()).fold(floor, f64::max);
    num / den
}

/// Runs `check` on every case with one model and workspace per payload (the cases come
/// grouped by payload: 0, 2.5 and 4 kg) and returns (payload, worst error) per payload.
pub fn worst_per_payload<C>(
    cases: &[C],
    payload: impl Fn(&C) -> f64,
    model: impl Fn(f64) -> puma::Model,
    mut check: impl FnMut(&puma::Model, &mut puma::Data, &C) -> f64,
) -> Vec<(f64, f64)> {
    let mut out: Vec<(f64, f64)> = Vec::new();
    let mut current: Option<(f64, puma::Model, puma::Data)> = None;
    for c in cases {
        let p = payload(c);
        if current.as_ref().map(|(q, _, _)| *q) != Some(p) {
            let m = model(p);
            let d = puma::Data::new(&m);
            current = Some((p, m, d));
            out.push((p, 0.0));
        }
        let (_, m, d) = current.as_mut().unwrap();
        let e = check(m, d, c);
        let last = out.last_mut().unwrap();
        last.1 = last.1.max(e);
    }
    assert_eq!(
        out.iter().map(|x| x.0).collect::<Vec<_>>(),
        vec![0.0, 2.5, 4.0]
    );
    out
}

/// Prints the worst error per payload and asserts each is at most `tol`.
pub fn assert_below(what: &str, errs: &[(f64, f64)], tol: f64) {
    for (p, e) in errs {
        eprintln!("{what:<44} payload {p:>3} kg: max relative error {e:.2e}");
        assert!(
            *e <= tol,
            "{what} at payload {p} kg: relative error {e:.3e} > {tol:.0e}"
        );
    }
}
