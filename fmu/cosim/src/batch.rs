//! Batches of measured runs for the campaign, and the metrics of a run recorded elsewhere
//! (the study's fmpy runs): the two subcommands through which Python uses the one
//! implementation of the run metrics, [`puma::metrics`].
//!
//! `puma-cosim batch` reads one JSON run per line on standard input and writes one JSON
//! result per line on standard output, as each run ends (the FMUs are loaded once):
//!
//! ```text
//! {"id": "…", "plant": ["fault.kind=constant", …], "controller": ["mode=pid", …],
//!  "reference": ["traj.q_goal=2", …], "t_end": 6.0, "step": 0.001,
//!  "criterion": {"max_error": 0.05, …}}
//! → {"id": "…", "status": "ok" | "diverged" | "failed", "message": "…", "wall_s": 0.02,
//!    "metrics": {…} | null}
//! ```
//!
//! A run that cannot start (a refused parameter) is `failed` with the FMU's message; one
//! whose plant state became non-finite is `diverged`, measured up to there; a line that is
//! not a run is answered with `failed` and the parse error, and the batch goes on.
//!
//! A run line may also ask `"stop_at_verdict": true` (stop at the first point that decides a
//! failure, [`puma::metrics::Accumulator::decided`]; the result then has `"stopped_at": t`
//! and `"stop_reason": "error_bound" | "stop_hit" | "diverged" | "not_recovered"`, null for
//! a run that went to t_end) and `"prefix": {"key", "t_on", "tune": ["NAME=VALUE", …],
//! "state": base64 | null, "export": bool}` (the shared prefix, [`crate::prefix`]; the result
//! then says `"prefix": "computed" | "shared" | "loaded" | "whole"` and, when it computed
//! and exported it, carries `"prefix_state"`).
//!
//! `puma-cosim metrics` reads one header line `{"points": n, "fault": {"joint": 2,
//! "t_off": 2.5} | null, "criterion": {…}, "reference": ["traj.…=…", …] | null}` and then n
//! rows of 25 little-endian f64 (t, e[1..6], tau[1..6], saturated[1..6],
//! at_position_limit[1..6], flags as 0/1), and writes the metrics as one JSON line. With a
//! `reference` (a list, empty for the paper's trajectory) the six values after t are the
//! plant's q, and the residual is the bench's ([`crate::reference::Residual`]), as in a batch.
//! With `"stop_at_verdict": true` (and `"grid_points": N + 1` when the rows are fewer than
//! the run's grid) the metrics are of the rows up to the first that decides a failure, with
//! `stopped_at` and `stop_reason`.

use std::io::BufRead;
#[cfg(feature = "fmi")]
use std::io::Write;
#[cfg(feature = "fmi")]
use std::time::Instant;

use anyhow::{Context, Result, bail};
use puma::Vec6;
use puma::metrics::{Accumulator, Criterion, FaultWindow, RunMetrics};
use serde::Deserialize;
use serde_json::{Value as Json, json};

use crate::assign::Assignment;
#[cfg(feature = "fmi")]
use crate::measure::{Loop, RunInputs};
#[cfg(feature = "fmi")]
use crate::prefix::{PrefixSpec, Prefixes, Use};
use crate::reference::{Reference, Residual};
#[cfg(feature = "fmi")]
use crate::{experiment::Experiment, fmu::Master, native::Native, points::Measured};

/// The criterion's thresholds as JSON gives them (missing ones take the defaults).
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CriterionSpec {
    /// See [`Criterion::max_error`].
    pub max_error: f64,
    /// See [`Criterion::recovery_error`].
    pub recovery_error: f64,
    /// See [`Criterion::recovery_time`].
    pub recovery_time: f64,
    /// See [`Criterion::divergence_error`].
    pub divergence_error: f64,
    /// See [`Criterion::forbid_stops`].
    pub forbid_stops: bool,
}

impl Default for CriterionSpec {
    fn default() -> Self {
        let c = Criterion::default();
        CriterionSpec {
            max_error: c.max_error,
            recovery_error: c.recovery_error,
            recovery_time: c.recovery_time,
            divergence_error: c.divergence_error,
            forbid_stops: c.forbid_stops,
        }
    }
}

impl CriterionSpec {
    /// The validated criterion.
    pub fn criterion(&self) -> Result<Criterion> {
        let c = Criterion {
            max_error: self.max_error,
            recovery_error: self.recovery_error,
            recovery_time: self.recovery_time,
            divergence_error: self.divergence_error,
            forbid_stops: self.forbid_stops,
        };
        c.validate()
            .map_err(|e| anyhow::anyhow!("criterion: {e}"))?;
        Ok(c)
    }
}

/// One run of a batch.
#[cfg(feature = "fmi")]
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunSpec {
    /// The caller's name of the run, echoed in its result.
    #[serde(default)]
    pub id: Json,
    /// Plant parameters, `NAME=VALUE`.
    #[serde(default)]
    pub plant: Vec<String>,
    /// Controller parameters, `NAME=VALUE`.
    #[serde(default)]
    pub controller: Vec<String>,
    /// The bench's reference trajectory, `traj.*=VALUE` (default: the paper's; see
    /// [`crate::reference`]).
    #[serde(default)]
    pub reference: Vec<String>,
    /// Stop time (s).
    pub t_end: f64,
    /// Communication step (s).
    pub step: f64,
    /// The tolerance criterion.
    #[serde(default)]
    pub criterion: CriterionSpec,
    /// Judge the run against this fault window instead of the plant's (a cell's fault-free
    /// baseline: `{"joint": 2, "t_off": 2.5}`).
    #[serde(default)]
    window: Option<FaultSpec>,
    /// Stop at the first point that decides a failure ([`puma::metrics::Accumulator::decided`]):
    /// the metrics are then those up to there (`stopped_at`, `stop_reason`).
    #[serde(default)]
    pub stop_at_verdict: bool,
    /// The prefix this run shares with the other runs of its key ([`crate::prefix`]).
    #[serde(default)]
    pub prefix: Option<PrefixSpec>,
}

/// Which closed loop runs a batch.
#[cfg(feature = "fmi")]
pub enum Backend {
    /// The two FMU archives through the `fmi` crate.
    Fmu(Box<Master>),
    /// The linked models (`puma::closed_loop`).
    Native(Box<Native>),
}

#[cfg(feature = "fmi")]
impl Backend {
    /// Measures one run from its first point.
    pub fn measure(&self, r: &RunInputs) -> Result<Measured> {
        match self {
            Backend::Fmu(m) => m.measure_run(r),
            Backend::Native(n) => n.measure_run(r),
        }
    }
}

fn parse_all(list: &[String]) -> Result<Vec<Assignment>> {
    list.iter().map(|s| Assignment::parse(s)).collect()
}

fn opt(x: Option<f64>) -> Json {
    x.map_or(Json::Null, |v| json!(v))
}

/// A run's metrics as JSON (`fault_joint` 1-based; NaN becomes null).
pub fn metrics_json(m: &RunMetrics, fault: Option<FaultWindow>) -> Json {
    json!({
        "points": m.points,
        "t_end": m.t_end,
        "max_e": m.max_e,
        "rms_e": m.rms_e,
        "e_end": m.e_end,
        "peak_tau": m.peak_tau,
        "t_saturated": m.t_saturated,
        "t_any_saturated": m.t_any_saturated,
        "divergence_time": opt(m.divergence_time),
        "stop_time": opt(m.stop_time),
        "recovery_time": opt(m.recovery_time),
        "recovered": m.recovered,
        "worst_error": m.worst_error(),
        "verdict": m.verdict.name(),
        "tolerated": m.tolerated(),
        "fault_joint": fault.map(|f| f.joint + 1),
        "t_off": fault.map(|f| f.t_off),
    })
}

/// Runs one spec: never fails, the result says how the run went. `prefixes` keeps the
/// shared prefixes of the batch.
#[cfg(feature = "fmi")]
pub fn run_one(backend: &Backend, prefixes: &mut Prefixes, spec: &RunSpec) -> Json {
    let started = Instant::now();
    let mut used = None;
    let mut exported = None;
    let mut steps = 0;
    let outcome = (|| -> Result<Measured> {
        let inputs = RunInputs {
            exp: Experiment::new(spec.t_end, spec.step)?,
            bench: parse_all(&spec.reference)?,
            plant: parse_all(&spec.plant)?,
            controller: parse_all(&spec.controller)?,
            criterion: spec.criterion.criterion()?,
            judged: spec.window.as_ref().map(FaultSpec::window).transpose()?,
            stop_at_verdict: spec.stop_at_verdict,
        };
        steps = inputs.exp.steps();
        let Some(p) = &spec.prefix else {
            return backend.measure(&inputs);
        };
        let (m, how, text) = prefixes.measure(backend, &inputs, p);
        used = Some(how);
        exported = text;
        m
    })();
    let wall = started.elapsed().as_secs_f64();
    let (status, message, metrics, stopped_at, reason) = match outcome {
        Ok(m) => {
            let status = match &m.stopped {
                Some(_) => "diverged",
                None => "ok",
            };
            let message = m
                .stopped
                .as_ref()
                .map(|e| format!("{e:#}"))
                .unwrap_or_default();
            // Stopped at the verdict: fewer points than the grid, no loop error.
            let early = spec.stop_at_verdict && m.stopped.is_none() && m.metrics.points <= steps;
            let (at, why) = match (early, m.decided) {
                (true, Some(v)) => (json!(m.metrics.t_end), json!(v.name())),
                _ => (Json::Null, Json::Null),
            };
            (status, message, metrics_json(&m.metrics, m.fault), at, why)
        }
        Err(e) => (
            "failed",
            format!("{e:#}"),
            Json::Null,
            Json::Null,
            Json::Null,
        ),
    };
    let mut out = json!({"id": spec.id, "status": status, "message": message, "wall_s": wall,
                         "metrics": metrics, "stopped_at": stopped_at, "stop_reason": reason});
    if let Some(how) = used {
        out["prefix"] = json!(how.name());
        if let Use::Whole(why) = how {
            out["prefix_note"] = json!(why);
        }
    }
    if let Some(text) = exported {
        out["prefix_state"] = json!(text);
    }
    out
}

/// `puma-cosim batch`: runs every line of `input`, writing each result as it ends.
#[cfg(feature = "fmi")]
pub fn serve(backend: &Backend, input: impl BufRead, mut output: impl Write) -> Result<usize> {
    let mut n = 0;
    let mut prefixes = Prefixes::default();
    for line in input.lines() {
        let line = line.context("reading the batch from standard input")?;
        if line.trim().is_empty() {
            continue;
        }
        let result = match serde_json::from_str::<RunSpec>(&line) {
            Ok(spec) => run_one(backend, &mut prefixes, &spec),
            Err(e) => json!({"id": Json::Null, "status": "failed",
                             "message": format!("not a run: {e}"), "wall_s": 0.0, "metrics": Json::Null}),
        };
        writeln!(output, "{result}").context("writing a result to standard output")?;
        output.flush()?;
        n += 1;
    }
    Ok(n)
}

/// The header of `puma-cosim metrics`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct MetricsHeader {
    points: usize,
    #[serde(default)]
    fault: Option<FaultSpec>,
    #[serde(default)]
    criterion: CriterionSpec,
    #[serde(default)]
    reference: Option<Vec<String>>,
    /// Measure only up to the first point that decides a failure, as a batch run with
    /// `stop_at_verdict` does.
    #[serde(default)]
    stop_at_verdict: bool,
    /// The points of the run's whole grid, when the rows are fewer (a run recorded only up
    /// to where another master stopped it): a decision at the last row is then a stop.
    #[serde(default)]
    grid_points: Option<usize>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct FaultSpec {
    joint: usize,
    t_off: f64,
}

impl FaultSpec {
    fn window(&self) -> Result<FaultWindow> {
        if !(1..=6).contains(&self.joint) {
            bail!("fault.joint must be 1 … 6, got {}", self.joint);
        }
        Ok(FaultWindow {
            joint: self.joint - 1,
            t_off: self.t_off,
        })
    }
}

/// Values per row of `puma-cosim metrics`.
pub const ROW: usize = 25;

/// `puma-cosim metrics`: the metrics of a run recorded elsewhere.
pub fn metrics_of(mut input: impl BufRead) -> Result<Json> {
    let mut header = String::new();
    input
        .read_line(&mut header)
        .context("reading the header line")?;
    let h: MetricsHeader = serde_json::from_str(&header).context("the header line")?;
    let fault = h.fault.as_ref().map(FaultSpec::window).transpose()?;
    let mut acc = Accumulator::new(h.criterion.criterion()?, fault);
    let reference = match &h.reference {
        Some(list) => Some(Reference::from_settings(&parse_all(list)?)?),
        None => None,
    };
    let mut residual = Residual::default();
    let mut row = [0u8; ROW * 8];
    let mut stopped = None;
    for k in 0..h.points {
        input
            .read_exact(&mut row)
            .with_context(|| format!("reading row {k} of {}", h.points))?;
        let x: [f64; ROW] =
            core::array::from_fn(|i| f64::from_le_bytes(row[8 * i..8 * i + 8].try_into().unwrap()));
        let mut e = Vec6::from_column_slice(&x[1..7]);
        if let Some(r) = &reference {
            e = residual.push(r, x[0], &e);
        }
        let tau = Vec6::from_column_slice(&x[7..13]);
        let sat = core::array::from_fn(|i| x[13 + i] != 0.0);
        let stop = core::array::from_fn(|i| x[19 + i] != 0.0);
        if stopped.is_none() {
            acc.push(x[0], &e, &tau, &sat, &stop);
            if h.stop_at_verdict && k + 1 < h.grid_points.unwrap_or(h.points).max(h.points) {
                stopped = acc.decided().map(|v| (x[0], v));
            }
        }
    }
    if input.read(&mut row[..1])? != 0 {
        bail!("more data than the header's {} rows", h.points);
    }
    if h.points == 0 {
        bail!("a run needs at least one point");
    }
    let mut out = metrics_json(&acc.finish(), fault);
    if h.stop_at_verdict {
        out["stopped_at"] = stopped.map_or(Json::Null, |(t, _)| json!(t));
        out["stop_reason"] = stopped.map_or(Json::Null, |(_, v)| json!(v.name()));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The input of `puma-cosim metrics`: the header line, then the rows.
    fn input(header: &str, rows: &[[f64; ROW]]) -> Vec<u8> {
        let mut bytes = format!("{header}\n").into_bytes();
        for row in rows {
            for x in row {
                bytes.extend_from_slice(&x.to_le_bytes());
            }
        }
        bytes
    }

    /// A row at `t`: joint 1's e and tau, joint 2's saturation flag.
    fn row(t: f64, e1: f64, tau1: f64, saturated2: bool) -> [f64; ROW] {
        let mut x = [0.0; ROW];
        x[0] = t;
        x[1] = e1;
        x[7] = tau1;
        x[14] = f64::from(u8::from(saturated2));
        x
    }

    /// The wire format read by hand (in both builds, with and without the feature `fmi`).
    #[test]
    fn metrics_of_three_points_read_by_hand() {
        let rows = [
            row(0.0, 0.0, 1.0, false),
            row(0.001, 0.01, -3.0, true),
            row(0.002, -0.02, 2.0, true),
        ];
        let m = metrics_of(
            &input(
                r#"{"points": 3, "fault": {"joint": 2, "t_off": 0.001}}"#,
                &rows,
            )[..],
        )
        .unwrap();
        assert_eq!(m["points"], 3);
        assert_eq!(m["max_e"][0], 0.02);
        let rms = ((0.01f64.powi(2) + 0.02f64.powi(2)) / 3.0).sqrt();
        assert!((m["rms_e"][0].as_f64().unwrap() - rms).abs() < 1e-15);
        assert_eq!(m["e_end"][0], 0.02);
        assert_eq!(m["peak_tau"][0], 3.0);
        assert_eq!(m["max_e"][1], 0.0);
        assert_eq!(
            (m["fault_joint"].as_u64(), m["t_off"].as_f64()),
            (Some(2), Some(0.001))
        );
    }

    #[test]
    fn metrics_of_refuses_rows_the_header_does_not_announce_and_a_joint_out_of_range() {
        let rows = [row(0.0, 0.0, 0.0, false), row(0.001, 0.0, 0.0, false)];
        let e = metrics_of(&input(r#"{"points": 1}"#, &rows)[..]).unwrap_err();
        assert!(
            e.to_string().contains("more data than the header's 1 rows"),
            "{e:#}"
        );
        let e = metrics_of(&input(r#"{"points": 3}"#, &rows)[..]).unwrap_err();
        assert!(format!("{e:#}").contains("reading row 2 of 3"), "{e:#}");
        let e =
            metrics_of(&input(r#"{"points": 2, "fault": {"joint": 7, "t_off": 1}}"#, &rows)[..])
                .unwrap_err();
        assert!(
            e.to_string().contains("fault.joint must be 1 … 6, got 7"),
            "{e:#}"
        );
    }
}
