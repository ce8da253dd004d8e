//! `puma-logger import`: a result CSV into the same recording a live run gives.
//!
//! Two kinds of file: a result of both FMUs (`time,plant.q[1],…,controller.tau[1],…`, as
//! `pumaftc.masters.cosim` `Result.to_csv` and the Rust master write it) and a result of
//! one FMU with plain variable names, as fmpy writes it (`fmpy simulate PumaPlant.fmu
//! --output-file x.csv`: `"time","q[1]",…`, Booleans as `True`/`False`).
//!
//! Columns are grouped into producers: `plant.` → PumaPlant `plant`, `controller.` →
//! PumaController `controller`; an unprefixed column goes to the FMU that has it as an
//! output (the two FMUs' outputs are disjoint), or to the FMU given as `model` (`--model`);
//! any other prefix → a producer of that name. Units and types come from the FMUs'
//! variable tables.

use std::path::Path;
use std::sync::Arc;

use fmi2_export::{Group as VarGroup, VarType};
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

/// The FMU models whose variable names an import knows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Model {
    /// PumaPlant.fmu (instance `plant`).
    Plant,
    /// PumaController.fmu (instance `controller`).
    Controller,
}

impl Model {
    /// The model name (`PumaPlant`, `PumaController`).
    pub fn name(self) -> &'static str {
        match self {
            Model::Plant => "PumaPlant",
            Model::Controller => "PumaController",
        }
    }

    /// The instance name an import gives it (`plant`, `controller`), as in a result CSV's
    /// column prefixes.
    pub fn instance(self) -> &'static str {
        match self {
            Model::Plant => "plant",
            Model::Controller => "controller",
        }
    }

    fn of_prefix(prefix: &str) -> Option<Model> {
        match prefix {
            "plant" => Some(Model::Plant),
            "controller" => Some(Model::Controller),
            _ => None,
        }
    }

    fn groups(self) -> &'static [VarGroup] {
        match self {
            Model::Plant => puma_plant::variables::VARIABLES,
            Model::Controller => puma_controller::variables::VARIABLES,
        }
    }

    /// The channel of variable `name` (an output first, else any other numeric variable:
    /// parameters, inputs), and whether it is an output.
    fn channel(self, name: &str) -> Option<(Channel, bool)> {
        if let Some(c) = output_channels(self.groups())
            .into_iter()
            .find(|c| c.name == name)
        {
            return Some((c, true));
        }
        for g in self.groups() {
            let ty = match g.ty {
                VarType::Boolean => ChannelType::Boolean,
                VarType::String => continue,
                _ => ChannelType::Real,
            };
            if (0..g.len).any(|k| g.element_name(k) == name) {
                let unit = g.unit.unwrap_or("").to_string();
                let name = name.to_string();
                return Some((Channel { name, unit, ty }, false));
            }
        }
        None
    }
}

impl std::str::FromStr for Model {
    type Err = String;
    fn from_str(s: &str) -> Result<Model, String> {
        match s {
            "plant" | "PumaPlant" => Ok(Model::Plant),
            "controller" | "PumaController" => Ok(Model::Controller),
            _ => Err(format!("{s:?} is not a model: plant or controller")),
        }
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

/// A header or value without the quotes fmpy puts around names.
fn unquote(s: &str) -> &str {
    let s = s.trim();
    s.strip_prefix('"')
        .and_then(|x| x.strip_suffix('"'))
        .unwrap_or(s)
}

/// A value: a number, or a Boolean as fmpy writes it (`True`, `False`).
fn value(x: &str) -> Result<f64, String> {
    let x = unquote(x);
    if x.eq_ignore_ascii_case("true") {
        return Ok(1.0);
    }
    if x.eq_ignore_ascii_case("false") {
        return Ok(0.0);
    }
    x.parse::<f64>()
        .map_err(|_| format!("{x:?} is not a number"))
}

/// Where a column goes: (model name, instance, channel).
type Placed = (String, String, Channel);

/// Places column `name`: `plant.`/`controller.` prefixed, an unprefixed variable of
/// `model` (or, without one, of the FMU that has it as an output), any other prefix as a
/// producer of that name.
fn place(name: &str, model: Option<Model>) -> Result<Placed, String> {
    let mk = |m: Model, c: Channel| (m.name().to_string(), m.instance().to_string(), c);
    let unknown = |var: &str| Channel {
        name: var.to_string(),
        unit: String::new(),
        ty: ChannelType::Real,
    };
    if let Some(m) = model {
        // One FMU's file: names as they are, a prefix of its own instance tolerated.
        let var = name
            .strip_prefix(m.instance())
            .and_then(|v| v.strip_prefix('.'))
            .unwrap_or(name);
        return Ok(match m.channel(var) {
            Some((c, _)) => mk(m, c),
            None => mk(m, unknown(var)),
        });
    }
    if let Some((prefix, var)) = name.split_once('.')
        && let Some(m) = Model::of_prefix(prefix)
    {
        return Ok(match m.channel(var) {
            Some((c, _)) => mk(m, c),
            None => mk(m, unknown(var)),
        });
    }
    // Unprefixed: an output of exactly one of the FMUs (their outputs are disjoint).
    let candidates: Vec<(Model, Channel, bool)> = [Model::Plant, Model::Controller]
        .into_iter()
        .filter_map(|m| m.channel(name).map(|(c, out)| (m, c, out)))
        .collect();
    if let Some((m, c, _)) = candidates.iter().find(|(_, _, out)| *out) {
        return Ok(mk(*m, c.clone()));
    }
    match candidates.as_slice() {
        [(m, c, _)] => return Ok(mk(*m, c.clone())),
        [_, _, ..] => {
            return Err(
                "is a variable of both PumaPlant and PumaController (an output of neither): name the FMU that wrote the file with --model plant or --model controller"
                    .to_string(),
            );
        }
        [] => {}
    }
    if let Some((prefix, var)) = name.split_once('.') {
        return Ok((prefix.to_string(), prefix.to_string(), unknown(var)));
    }
    Err("is neither a variable of PumaPlant or PumaController nor prefixed with an instance (`plant.q[1]`); if one of these FMUs wrote the file, name it with --model plant or --model controller".to_string())
}

/// Records the CSV at `path` into `recorder`; `run` names the run (default: the file stem).
///
/// Accepted: a result CSV of both FMUs (`time,plant.q[1],…,controller.tau[1],…`, as
/// `pumaftc.masters.cosim` and the Rust master write it), and a result of one FMU with
/// plain variable names (`fmpy simulate PumaPlant.fmu --output-file x.csv`: `"time","q[1]",…`,
/// Booleans as `True`/`False`). Unprefixed columns are matched to the FMU that has them as
/// outputs; `model` says which FMU wrote the file instead (all columns are its variables).
pub fn import_csv(
    path: &Path,
    recorder: &Arc<Recorder>,
    run: Option<&str>,
    model: Option<Model>,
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
    let names: Vec<&str> = header.split(',').map(unquote).collect();
    if names.first() != Some(&"time") {
        return Err(ImportError::Header {
            path: p.clone(),
            why: format!(
                "the first column must be `time` (a result CSV: time,plant.q[1],… or time,q[1],…), found {:?}",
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
        let (model, instance, ch) = place(name, model).map_err(|why| ImportError::Header {
            path: p.clone(),
            why: format!("column {} ({name:?}) {why}", i + 1),
        })?;
        let g = match groups.iter_mut().position(|g| g.hello.instance == instance) {
            Some(k) => &mut groups[k],
            None => {
                groups.push(Group {
                    hello: Hello {
                        model,
                        instance,
                        run: run.clone(),
                        channels: Vec::new(),
                        params: vec![("imported from".into(), p.clone())],
                    },
                    columns: Vec::new(),
                });
                groups.last_mut().expect("pushed")
            }
        };
        if g.hello.channels.iter().any(|c| c.name == ch.name) {
            return Err(ImportError::Header {
                path: p.clone(),
                why: format!(
                    "column {} ({name:?}) repeats {} of {}",
                    i + 1,
                    ch.name,
                    g.hello.instance
                ),
            });
        }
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
        let row: Result<Vec<f64>, String> = line.split(',').map(value).collect();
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

#[cfg(test)]
mod tests {
    use super::*;

    fn placed(name: &str, model: Option<Model>) -> (String, String, String, ChannelType) {
        let (m, i, c) = place(name, model).unwrap();
        (m, i, c.unit, c.ty)
    }

    #[test]
    fn columns_are_placed_by_prefix_or_by_the_fmu_that_outputs_them() {
        let plant = |unit: &str, ty| ("PumaPlant".into(), "plant".into(), unit.into(), ty);
        let ctrl = |unit: &str, ty| {
            (
                "PumaController".into(),
                "controller".into(),
                unit.into(),
                ty,
            )
        };
        use ChannelType::{Boolean, Real};
        assert_eq!(placed("plant.q[1]", None), plant("rad", Real));
        assert_eq!(placed("q[1]", None), plant("rad", Real));
        assert_eq!(placed("saturated[3]", None), plant("", Boolean));
        assert_eq!(placed("tau[2]", None), ctrl("N.m", Real));
        assert_eq!(placed("controller.tau[2]", None), ctrl("N.m", Real));
        assert_eq!(placed("pole_frozen_im[12]", None), ctrl("1/s", Real));
        // Not an output of either: the FMU that has the variable.
        assert_eq!(placed("fault.kind", None), plant("", Real));
        // --model: the columns are that FMU's variables (its inputs too).
        assert_eq!(placed("q[1]", Some(Model::Controller)), ctrl("rad", Real));
        assert_eq!(
            placed("controller.q[1]", Some(Model::Controller)),
            ctrl("rad", Real)
        );
        let (m, i, c) = place("other.x", None).unwrap();
        assert_eq!(
            (m.as_str(), i.as_str(), c.name.as_str()),
            ("other", "other", "x")
        );
        assert!(place("x", None).unwrap_err().contains("--model plant"));
    }

    #[test]
    fn fmpy_quotes_and_booleans_are_read() {
        assert_eq!(unquote(" \"q[1]\" "), "q[1]");
        assert_eq!(value("True"), Ok(1.0));
        assert_eq!(value("False"), Ok(0.0));
        assert_eq!(value("-1.5e-3"), Ok(-1.5e-3));
        assert!(value("x").is_err());
    }
}
