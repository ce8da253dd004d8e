//! `puma-logger import`: a result CSV (`time,plant.q[1],…,controller.tau[1],…`, as
//! `examples/puma_cosim.py` `Result.to_csv` and the Rust master write it) into the same
//! recording a live run gives.
//!
//! Columns are grouped by their prefix (`plant.` → a PumaPlant producer named `plant`,
//! `controller.` → PumaController `controller`, any other prefix → a producer of that
//! name); units and types come from the FMUs' variable tables.

use std::path::Path;
use std::sync::Arc;

use puma_telemetry::fmu::output_channels;
use puma_telemetry::protocol::{Channel, ChannelType, Hello};
use thiserror::Error;

use crate::record::Recorder;

/// What can be wrong with a CSV file.
#[derive(Debug, Error)]
pub enum ImportError {
    /// The file cannot be read.
    #[error("cannot read {path}")]
    Read {
        /// The path.
        path: String,
        /// Why.
        source: std::io::Error,
    },
    /// The header is not `time,prefix.name,…`.
    #[error("{path}: {why}")]
    Header {
        /// The path.
        path: String,
        /// Why.
        why: String,
    },
    /// A row is malformed.
    #[error("{path}, line {line}: {why}")]
    Row {
        /// The path.
        path: String,
        /// 1-based line number.
        line: usize,
        /// Why.
        why: String,
    },
}

struct Group {
    hello: Hello,
    columns: Vec<usize>,
}

fn known_channels(model: &str) -> Vec<Channel> {
    match model {
        "PumaPlant" => output_channels(puma_plant::variables::VARIABLES),
        "PumaController" => output_channels(puma_controller::variables::VARIABLES),
        _ => Vec::new(),
    }
}

/// What an import recorded.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Imported {
    /// Producers (column prefixes).
    pub producers: usize,
    /// Rows.
    pub rows: usize,
}

/// Records the CSV at `path` into `recorder`; `run` names the run (default: the file stem).
pub fn import_csv(
    path: &Path,
    recorder: &Arc<Recorder>,
    run: Option<&str>,
) -> Result<Imported, ImportError> {
    let p = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| ImportError::Read {
        path: p.clone(),
        source,
    })?;
    let mut lines = text.lines().enumerate();
    let header = lines
        .next()
        .map(|(_, l)| l.trim_start_matches('#').trim())
        .ok_or_else(|| ImportError::Header {
            path: p.clone(),
            why: "the file is empty".into(),
        })?;
    let names: Vec<&str> = header.split(',').map(str::trim).collect();
    if names.first() != Some(&"time") {
        return Err(ImportError::Header {
            path: p.clone(),
            why: format!(
                "the first column must be `time` (a result CSV: time,plant.q[1],…), found {:?}",
                names.first().unwrap_or(&"")
            ),
        });
    }
    let run = run.map(str::to_string).unwrap_or_else(|| {
        path.file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "import".into())
    });
    let mut groups: Vec<Group> = Vec::new();
    for (i, name) in names.iter().enumerate().skip(1) {
        let Some((prefix, var)) = name.split_once('.') else {
            return Err(ImportError::Header {
                path: p.clone(),
                why: format!(
                    "column {} ({name:?}) has no instance prefix such as `plant.`",
                    i + 1
                ),
            });
        };
        let model = match prefix {
            "plant" => "PumaPlant",
            "controller" => "PumaController",
            other => other,
        };
        let g = match groups.iter_mut().position(|g| g.hello.instance == prefix) {
            Some(k) => &mut groups[k],
            None => {
                groups.push(Group {
                    hello: Hello {
                        model: model.to_string(),
                        instance: prefix.to_string(),
                        run: run.clone(),
                        channels: Vec::new(),
                        params: vec![("imported from".into(), p.clone())],
                    },
                    columns: Vec::new(),
                });
                groups.last_mut().expect("pushed")
            }
        };
        let known = known_channels(model);
        let ch = known
            .into_iter()
            .find(|c| c.name == var)
            .unwrap_or(Channel {
                name: var.to_string(),
                unit: String::new(),
                ty: ChannelType::Real,
            });
        g.hello.channels.push(ch);
        g.columns.push(i);
    }
    if groups.is_empty() {
        return Err(ImportError::Header {
            path: p,
            why: "no data columns after `time`".into(),
        });
    }
    let mut rows: Vec<Vec<f64>> = Vec::new();
    for (ln, line) in lines {
        if line.trim().is_empty() {
            continue;
        }
        let row: Result<Vec<f64>, String> = line
            .split(',')
            .map(|x| {
                let x = x.trim();
                x.parse::<f64>()
                    .map_err(|_| format!("{x:?} is not a number"))
            })
            .collect();
        let row = row.map_err(|why| ImportError::Row {
            path: p.clone(),
            line: ln + 1,
            why,
        })?;
        if row.len() != names.len() {
            return Err(ImportError::Row {
                path: p.clone(),
                line: ln + 1,
                why: format!(
                    "{} values, the header has {} columns",
                    row.len(),
                    names.len()
                ),
            });
        }
        if !row[0].is_finite() {
            return Err(ImportError::Row {
                path: p.clone(),
                line: ln + 1,
                why: format!("time {} is not finite", row[0]),
            });
        }
        rows.push(row);
    }
    let mut values = Vec::new();
    for g in &groups {
        let mut s = recorder.session(&format!("file {p}"), g.hello.clone());
        for row in &rows {
            values.clear();
            values.extend(g.columns.iter().map(|&c| row[c]));
            s.frame(row[0], &values);
        }
        s.close(None);
    }
    Ok(Imported {
        producers: groups.len(),
        rows: rows.len(),
    })
}
