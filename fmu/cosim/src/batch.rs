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
//! `puma-cosim metrics` reads one header line `{"points": n, "fault": {"joint": 2,
//! "t_off": 2.5} | null, "criterion": {…}, "reference": ["traj.…=…", …] | null}` and then n
//! rows of 25 little-endian f64 (t, e[1..6], tau[1..6], saturated[1..6],
//! at_position_limit[1..6], flags as 0/1), and writes the metrics as one JSON line. With a
//! `reference` (a list, empty for the paper's trajectory) the six values after t are the
//! plant's q, and the residual is the bench's ([`crate::reference::Residual`]), as in a batch.

use std::io::{BufRead, Write};
use std::time::Instant;

use anyhow::{Context, Result, bail};
use puma::Vec6;
use puma::metrics::{Accumulator, Criterion, FaultWindow, RunMetrics};
use serde::Deserialize;
use serde_json::{Value as Json, json};

use crate::assign::Assignment;
use crate::experiment::Experiment;
use crate::fmu::Master;
use crate::native::Native;
use crate::points::Measured;
use crate::reference::{Reference, Residual};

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
}

/// Which closed loop runs a batch.
pub enum Backend {
    /// The two FMU archives through the `fmi` crate.
    Fmu(Box<Master>),
    /// The linked models (`puma::closed_loop`).
    Native(Box<Native>),
}

impl Backend {
    fn measure(
        &self,
        exp: &Experiment,
        bench: &[Assignment],
        plant: &[Assignment],
        controller: &[Assignment],
        criterion: Criterion,
        judged: Option<FaultWindow>,
    ) -> Result<Measured> {
        match self {
            Backend::Fmu(m) => m.measure_with(exp, bench, plant, controller, criterion, judged),
            Backend::Native(n) => n.measure_with(exp, bench, plant, controller, criterion, judged),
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

/// Runs one spec: never fails, the result says how the run went.
pub fn run_one(backend: &Backend, spec: &RunSpec) -> Json {
    let started = Instant::now();
    let outcome = (|| -> Result<Measured> {
        let exp = Experiment::new(spec.t_end, spec.step)?;
        let criterion = spec.criterion.criterion()?;
        backend.measure(
            &exp,
            &parse_all(&spec.reference)?,
            &parse_all(&spec.plant)?,
            &parse_all(&spec.controller)?,
            criterion,
            spec.window.as_ref().map(FaultSpec::window).transpose()?,
        )
    })();
    let wall = started.elapsed().as_secs_f64();
    let (status, message, metrics) = match outcome {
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
            (status, message, metrics_json(&m.metrics, m.fault))
        }
        Err(e) => ("failed", format!("{e:#}"), Json::Null),
    };
    json!({"id": spec.id, "status": status, "message": message, "wall_s": wall, "metrics": metrics})
}

/// `puma-cosim batch`: runs every line of `input`, writing each result as it ends.
pub fn serve(backend: &Backend, input: impl BufRead, mut output: impl Write) -> Result<usize> {
    let mut n = 0;
    for line in input.lines() {
        let line = line.context("reading the batch from standard input")?;
        if line.trim().is_empty() {
            continue;
        }
        let result = match serde_json::from_str::<RunSpec>(&line) {
            Ok(spec) => run_one(backend, &spec),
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
        acc.push(x[0], &e, &tau, &sat, &stop);
    }
    if input.read(&mut row[..1])? != 0 {
        bail!("more data than the header's {} rows", h.points);
    }
    if h.points == 0 {
        bail!("a run needs at least one point");
    }
    Ok(metrics_json(&acc.finish(), fault))
}
