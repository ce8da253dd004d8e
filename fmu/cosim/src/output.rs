//! Rows of a run: the columns, a CSV writer and an in-memory recorder.
//!
//! A row is a slice of f64, one per [`Column`]: column 0 is `time`, then the outputs.
//! Booleans are 0/1 and Integers whole numbers; Reals are printed with Rust's `{:?}`, the
//! shortest text that reads back to the same f64.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};

/// How a column's values are printed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ColumnKind {
    /// A Real (full round-trip precision).
    Real,
    /// An Integer or enumeration value.
    Integer,
    /// A Boolean, as 0 or 1.
    Boolean,
}

/// One CSV column.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Column {
    /// Header: `time`, `plant.q[1]`, `controller.tau[3]` …
    pub name: String,
    /// How its values are printed.
    pub kind: ColumnKind,
}

impl Column {
    /// The `time` column.
    pub fn time() -> Column {
        Column {
            name: "time".into(),
            kind: ColumnKind::Real,
        }
    }
}

/// Writes a header line and one line per row.
pub struct CsvWriter {
    out: Box<dyn Write>,
    kinds: Vec<ColumnKind>,
    line: String,
    path: PathBuf,
    rows: usize,
}

impl CsvWriter {
    /// Creates `path` (`-`: standard output) and writes the header.
    pub fn create(path: &Path, columns: &[Column]) -> Result<CsvWriter> {
        let out: Box<dyn Write> = if path.as_os_str() == "-" {
            Box::new(BufWriter::new(std::io::stdout()))
        } else {
            if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
                std::fs::create_dir_all(dir).with_context(|| {
                    format!("creating the folder {} for the CSV", dir.display())
                })?;
            }
            let f = File::create(path)
                .with_context(|| format!("creating the CSV file {}", path.display()))?;
            Box::new(BufWriter::with_capacity(1 << 20, f))
        };
        let mut w = CsvWriter {
            out,
            kinds: columns.iter().map(|c| c.kind).collect(),
            line: String::new(),
            path: path.to_path_buf(),
            rows: 0,
        };
        let header: Vec<&str> = columns.iter().map(|c| c.name.as_str()).collect();
        w.line.push_str(&header.join(","));
        w.line.push('\n');
        w.flush_line()?;
        Ok(w)
    }

    fn flush_line(&mut self) -> Result<()> {
        self.out
            .write_all(self.line.as_bytes())
            .with_context(|| format!("writing {}", self.path.display()))?;
        self.line.clear();
        Ok(())
    }

    /// Writes one row (as many values as columns).
    pub fn write(&mut self, row: &[f64]) -> Result<()> {
        use std::fmt::Write as _;
        debug_assert_eq!(row.len(), self.kinds.len());
        for (i, (v, k)) in row.iter().zip(&self.kinds).enumerate() {
            if i > 0 {
                self.line.push(',');
            }
            let _ = match k {
                ColumnKind::Real => write!(self.line, "{v:?}"),
                ColumnKind::Integer | ColumnKind::Boolean => write!(self.line, "{}", *v as i64),
            };
        }
        self.line.push('\n');
        self.rows += 1;
        self.flush_line()
    }

    /// Rows written so far.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Flushes the file.
    pub fn finish(mut self) -> Result<usize> {
        self.out
            .flush()
            .with_context(|| format!("writing {}", self.path.display()))?;
        Ok(self.rows)
    }
}

/// Keeps every row in memory (for tests and benchmarks).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Recorder {
    /// The rows, in time order.
    pub rows: Vec<Vec<f64>>,
}

impl Recorder {
    /// Appends a copy of a row.
    pub fn push(&mut self, row: &[f64]) {
        self.rows.push(row.to_vec());
    }
}

/// Running figures for the summary a run prints: the largest |e| per joint and the last
/// row's q and e.
#[derive(Debug, Clone)]
pub struct Summary {
    q: Vec<usize>,
    e: Vec<usize>,
    /// Largest |e_i| seen over the run.
    pub max_abs_e: Vec<f64>,
    /// The last row.
    pub last: Vec<f64>,
    /// Rows seen.
    pub rows: usize,
}

impl Summary {
    /// Watches the columns `plant.q[i]` and `controller.e[i]` of `columns`.
    pub fn new(columns: &[Column]) -> Summary {
        let find = |prefix: &str| -> Vec<usize> {
            (1..=6)
                .filter_map(|i| {
                    let name = format!("{prefix}[{i}]");
                    columns.iter().position(|c| c.name == name)
                })
                .collect()
        };
        let e = find("controller.e");
        Summary {
            q: find("plant.q"),
            max_abs_e: vec![0.0; e.len()],
            e,
            last: Vec::new(),
            rows: 0,
        }
    }

    /// Takes one row into account.
    pub fn push(&mut self, row: &[f64]) {
        for (m, &i) in self.max_abs_e.iter_mut().zip(&self.e) {
            // NaN-propagating maximum: a NaN shows.
            let a = row[i].abs();
            if a > *m || a.is_nan() {
                *m = a;
            }
        }
        self.last.clear();
        self.last.extend_from_slice(row);
        self.rows += 1;
    }

    /// Lines for the terminal.
    pub fn report(&self) -> String {
        let fmt = |v: &[f64]| {
            v.iter()
                .map(|x| format!("{x:.6}"))
                .collect::<Vec<_>>()
                .join(" ")
        };
        let pick = |idx: &[usize]| idx.iter().map(|&i| self.last[i]).collect::<Vec<_>>();
        if self.last.is_empty() {
            return "no rows".into();
        }
        let e_end: Vec<f64> = pick(&self.e).iter().map(|x| x.abs()).collect();
        format!(
            "t = {} s after {} rows\nq(t_end)     (rad): {}\n|e(t_end)|   (rad): {}\nmax |e| joint (rad): {}",
            self.last[0],
            self.rows,
            fmt(&pick(&self.q)),
            fmt(&e_end),
            fmt(&self.max_abs_e)
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_round_trips() {
        let dir = std::env::temp_dir().join(format!("puma-cosim-csv-{}", std::process::id()));
        let path = dir.join("x.csv");
        let cols = vec![
            Column::time(),
            Column {
                name: "plant.fault_active".into(),
                kind: ColumnKind::Boolean,
            },
            Column {
                name: "plant.q[1]".into(),
                kind: ColumnKind::Real,
            },
        ];
        let mut w = CsvWriter::create(&path, &cols).unwrap();
        let x = 0.1 + 0.2;
        w.write(&[0.001, 1.0, x]).unwrap();
        w.write(&[1e-300, 0.0, -1.0 / 3.0]).unwrap();
        assert_eq!(w.finish().unwrap(), 2);
        let text = std::fs::read_to_string(&path).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], "time,plant.fault_active,plant.q[1]");
        let v: Vec<&str> = lines[1].split(',').collect();
        assert_eq!(v[1], "1");
        assert_eq!(v[2].parse::<f64>().unwrap(), x);
        let v: Vec<f64> = lines[2].split(',').map(|s| s.parse().unwrap()).collect();
        assert_eq!(v, vec![1e-300, 0.0, -1.0 / 3.0]);
        std::fs::remove_dir_all(dir).unwrap();
    }
}
