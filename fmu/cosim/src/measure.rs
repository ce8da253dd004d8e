//! One measured run on either closed loop: the FMU archives ([`crate::fmu::Master`]) or the
//! linked models ([`crate::native::Native`]). A run starts at its first point, advances point
//! by point (stopping at the first point that decides a failure when asked) and finishes as
//! [`Measured`]. The shared prefix ([`crate::prefix`]) advances one run to the last point
//! before the fault's onset and goes on from copies of it; the two loops differ only in how a
//! run is copied, so everything else is written once, here.

use anyhow::Result;
use puma::metrics::{Criterion, FaultWindow};

use crate::assign::Assignment;
use crate::experiment::Experiment;
use crate::points::{Measured, Meter};
use crate::prefix::points_before;

/// Everything one run is measured from (a batch's parsed [`crate::batch::RunSpec`]).
#[derive(Debug, Clone)]
pub struct RunInputs {
    /// The time grid.
    pub exp: Experiment,
    /// The bench's reference settings (`traj.*=…`; none: the paper's trajectory, or
    /// PumaController's own `traj.*` settings).
    pub bench: Vec<Assignment>,
    /// Plant settings.
    pub plant: Vec<Assignment>,
    /// Controller settings.
    pub controller: Vec<Assignment>,
    /// The tolerance criterion.
    pub criterion: Criterion,
    /// The fault window to judge by instead of the plant's (a cell's fault-free baseline is
    /// judged by the window of the cell's fault).
    pub judged: Option<FaultWindow>,
    /// Stop at the first point that decides a failure.
    pub stop_at_verdict: bool,
}

impl RunInputs {
    /// A run with the bench's default reference, judged by the plant's own fault window.
    pub fn new(
        exp: Experiment,
        plant: &[Assignment],
        controller: &[Assignment],
        criterion: Criterion,
        stop_at_verdict: bool,
    ) -> RunInputs {
        RunInputs {
            exp,
            bench: Vec::new(),
            plant: plant.to_vec(),
            controller: controller.to_vec(),
            criterion,
            judged: None,
            stop_at_verdict,
        }
    }
}

/// A closed loop whose runs are measured with the run metrics ([`crate::points`]).
pub trait Loop {
    /// A run between two communication points: the models or instances, the meter of the
    /// points so far, the next point.
    type Run;

    /// The run of `r` at its first point, its meter started with `r.judged` or else the
    /// plant's fault window.
    fn start(&self, r: &RunInputs) -> Result<Self::Run>;

    /// Runs the points from the run's next point to `until − 1` (exchange, measure, step);
    /// with `stop_at_verdict` it returns at the first point that decides a failure.
    fn advance(
        &self,
        exp: &Experiment,
        run: &mut Self::Run,
        until: usize,
        stop_at_verdict: bool,
    ) -> Result<()>;

    /// The run's next point and its meter.
    fn point(run: &Self::Run) -> (usize, &Meter);

    /// The measured run, given how its loop ended ([`Meter::finish`]).
    fn finish(run: Self::Run, outcome: Result<()>) -> Result<Measured>;

    /// Runs `r` from its first point and measures it (a step that fails after the first
    /// point ends the run early: [`Measured::stopped`]); with `r.stop_at_verdict` up to the
    /// first point that decides a failure ([`Measured::decided`]).
    fn measure_run(&self, r: &RunInputs) -> Result<Measured> {
        let mut run = self.start(r)?;
        let outcome = self.advance(&r.exp, &mut run, r.exp.steps() + 1, r.stop_at_verdict);
        Self::finish(run, outcome)
    }

    /// [`Loop::measure_run`] of [`RunInputs::new`].
    fn measure(
        &self,
        exp: &Experiment,
        plant_settings: &[Assignment],
        controller_settings: &[Assignment],
        criterion: Criterion,
        stop_at_verdict: bool,
    ) -> Result<Measured> {
        let r = RunInputs::new(
            *exp,
            plant_settings,
            controller_settings,
            criterion,
            stop_at_verdict,
        );
        self.measure_run(&r)
    }

    /// The shared prefix of `r`'s key: its run advanced to the last point before `t_on`
    /// ([`points_before`]), or why there is none to share (`Ok(Err(why))`): the fault acts
    /// from the first point, or the points before the onset already decide the verdict.
    fn prefix(&self, r: &RunInputs, t_on: f64) -> Result<Result<Self::Run, &'static str>> {
        let k = points_before(&r.exp, t_on);
        if k == 0 {
            return Ok(Err("the fault acts from the first point"));
        }
        let mut run = self.start(r)?;
        self.advance(&r.exp, &mut run, k, true)?;
        let (at, meter) = Self::point(&run);
        Ok(if at == k && meter.decided().is_none() {
            Ok(run)
        } else {
            Err("the verdict is decided before the onset")
        })
    }
}
