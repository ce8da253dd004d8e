//! The time grid of a run: from 0 to `t_end` in `steps` communication steps of `step`.

use anyhow::{Result, bail};

/// A validated time grid: t_k = k·step for k = 0 … steps, and steps·step = t_end (to
/// round-off).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Experiment {
    t_end: f64,
    step: f64,
    steps: usize,
}

impl Experiment {
    /// The paper's run: 6 s at 1 ms.
    pub const PAPER: (f64, f64) = (6.0, 1e-3);

    /// Checks that both are finite and positive and that `t_end` is a whole number of steps
    /// (N = round(t_end / step), with a relative tolerance of 1e-9).
    pub fn new(t_end: f64, step: f64) -> Result<Experiment> {
        if !(step.is_finite() && step > 0.0) {
            bail!("--step must be a positive number of seconds, got {step}");
        }
        if !(t_end.is_finite() && t_end > 0.0) {
            bail!("--t-end must be a positive number of seconds, got {t_end}");
        }
        let n = (t_end / step).round();
        if !(1.0..=1e9).contains(&n) {
            bail!(
                "--t-end {t_end} s / --step {step} s gives {n} steps; use between 1 and 1e9 steps"
            );
        }
        let steps = n as usize;
        let grid_end = steps as f64 * step;
        if (grid_end - t_end).abs() > 1e-9 * t_end.max(1.0) {
            bail!(
                "--t-end {t_end} s is not a whole number of steps of {step} s (the nearest grid end is {grid_end} s, {steps} steps); choose --t-end and --step so that t_end / step is an integer"
            );
        }
        Ok(Experiment { t_end, step, steps })
    }

    /// The stop time given to fmi2SetupExperiment.
    pub fn t_end(&self) -> f64 {
        self.t_end
    }
    /// The communication step size h.
    pub fn step(&self) -> f64 {
        self.step
    }
    /// N: the number of communication steps (the run records N + 1 rows).
    pub fn steps(&self) -> usize {
        self.steps
    }
    /// The communication point t_k = k·h.
    pub fn time(&self, k: usize) -> f64 {
        k as f64 * self.step
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_grid() {
        let e = Experiment::new(6.0, 1e-3).unwrap();
        assert_eq!(e.steps(), 6000);
        assert!((e.time(6000) - 6.0).abs() < 1e-12);
    }

    #[test]
    fn rejects_partial_steps_and_nonsense() {
        let msg = Experiment::new(1.0005, 1e-3).unwrap_err().to_string();
        assert!(msg.contains("whole number of steps"), "{msg}");
        assert!(Experiment::new(1.0, 0.0).is_err());
        assert!(Experiment::new(-1.0, 1e-3).is_err());
        assert!(Experiment::new(f64::NAN, 1e-3).is_err());
    }
}
