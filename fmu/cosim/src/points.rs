//! The run metrics' view of a closed loop: at every communication point the residual of the
//! plant's joint angles against the bench's reference, the command the plant received and
//! the plant's saturation and stop flags ([`Point`]), read by
//! either master without allocating ([`crate::measure::Loop::measure`] of
//! [`crate::fmu::Master`] and [`crate::native::Native`]) into a [`Meter`] over [`puma::metrics`].

use anyhow::{Context, Result, bail};
use puma::Vec6;
use puma::metrics::{Accumulator, Criterion, FaultWindow, RunMetrics, Verdict};

use crate::table::{Kind, VariableTable};

/// What the metrics need at one communication point t_k.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Point {
    /// t_k (s).
    pub t: f64,
    /// The residual of the plant's q against the bench's reference, one point late (see
    /// [`crate::reference::Residual`]; for PumaController its output `e`), rad.
    pub e: Vec6,
    /// The plant's input `tau`: the command it holds over [t_k, t_k+1] (N·m).
    pub tau: Vec6,
    /// The plant's `saturated` flags (of the step that ended at t_k).
    pub saturated: [bool; 6],
    /// The plant's `at_position_limit` flags.
    pub at_stop: [bool; 6],
}

/// The value references of the plant's fault parameters, to read the window a run has.
#[derive(Debug, Clone, Copy)]
pub struct FaultParameters {
    /// `fault.kind` (Integer, 1 = none).
    pub kind: u32,
    /// `fault.joint` (Integer, 1…6).
    pub joint: u32,
    /// `fault.t_off` (Real, s).
    pub t_off: u32,
}

impl FaultParameters {
    /// Finds them in the plant's table.
    pub fn of(plant: &VariableTable) -> Result<FaultParameters> {
        let find = |name: &str, integer: bool| -> Result<u32> {
            let v = plant
                .get(name)
                .with_context(|| format!("{} has no parameter {name}", plant.model))?;
            let ok = match v.kind {
                Kind::Integer | Kind::Enumeration { .. } => integer,
                Kind::Real => !integer,
                _ => false,
            };
            if !ok {
                bail!("{}: {name} has type {}", plant.model, v.kind.name());
            }
            Ok(v.vr)
        };
        Ok(FaultParameters {
            kind: find("fault.kind", true)?,
            joint: find("fault.joint", true)?,
            t_off: find("fault.t_off", false)?,
        })
    }

    /// The window from the parameter values (kind 1 is "none": no window).
    pub fn window(kind: i32, joint: i32, t_off: f64) -> Option<FaultWindow> {
        (kind != 1 && (1..=6).contains(&joint)).then(|| FaultWindow {
            joint: (joint - 1) as usize,
            t_off,
        })
    }
}

/// A measured run: its metrics, the fault window they were judged with and, if the loop
/// stopped early (a plant state that became non-finite), why.
#[derive(Debug)]
pub struct Measured {
    /// The metrics of the points the run reached.
    pub metrics: RunMetrics,
    /// The plant's fault window (`None`: no fault).
    pub fault: Option<FaultWindow>,
    /// The error that ended the loop before its last point, if any.
    pub stopped: Option<anyhow::Error>,
    /// The failure the measured points decide ([`Accumulator::decided`]); a run measured
    /// with `stop_at_verdict` that has fewer points than its grid ended at the first point
    /// that decided it.
    pub decided: Option<Verdict>,
}

/// Collects a master's points into the metrics: [`Meter::start`] once the plant's fault is
/// known (after initialization), [`Meter::push`] per point, [`Meter::finish`] with the
/// loop's outcome.
#[derive(Debug, Clone)]
pub struct Meter {
    criterion: Criterion,
    fault: Option<FaultWindow>,
    acc: Accumulator,
}

impl Meter {
    /// A meter judging by `criterion`.
    pub fn new(criterion: Criterion) -> Meter {
        Meter {
            criterion,
            fault: None,
            acc: Accumulator::new(criterion, None),
        }
    }
    /// The run starts with this fault window.
    pub fn start(&mut self, fault: Option<FaultWindow>) {
        self.fault = fault;
        self.acc = Accumulator::new(self.criterion, fault);
    }
    /// One point.
    #[inline]
    pub fn push(&mut self, p: &Point) {
        self.acc.push(p.t, &p.e, &p.tau, &p.saturated, &p.at_stop);
    }
    /// The failure the points so far decide, if any ([`Accumulator::decided`]).
    #[inline]
    pub fn decided(&self) -> Option<Verdict> {
        self.acc.decided()
    }
    /// The running sums ([`Accumulator::save`]).
    pub fn save(&self) -> [f64; Accumulator::SAVED] {
        self.acc.save()
    }
    /// A meter judging by `criterion` against `fault`, from the sums [`Meter::save`] gave
    /// for points before the fault's onset (which the window does not change).
    pub fn load(
        criterion: Criterion,
        fault: Option<FaultWindow>,
        saved: &[f64; Accumulator::SAVED],
    ) -> Meter {
        Meter {
            criterion,
            fault,
            acc: Accumulator::load(criterion, fault, saved),
        }
    }
    /// The measured run, given how the loop ended: an error before the first point is the
    /// run's failure (its parameters, its initialization); a later one ends it early.
    pub fn finish(self, outcome: Result<()>) -> Result<Measured> {
        let metrics = self.acc.finish();
        let decided = self.acc.decided();
        match outcome {
            Ok(()) if metrics.points > 0 => Ok(Measured {
                metrics,
                fault: self.fault,
                stopped: None,
                decided,
            }),
            Ok(()) => bail!("the run had no communication point"),
            Err(e) if metrics.points > 0 => Ok(Measured {
                metrics,
                fault: self.fault,
                stopped: Some(e),
                decided,
            }),
            Err(e) => Err(e),
        }
    }
}
