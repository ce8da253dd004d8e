//! The metrics of a closed-loop run and the fault-tolerance criterion: one implementation
//! for every master (the study's fmpy runs, the campaign's Rust master and native loop).
//!
//! A run is a sequence of communication points t_0 < t_1 < … with, at each, the residual e
//! the controller reports, its command τ, and the plant's saturation and position-stop
//! flags. [`Accumulator::push`] takes them one point at a time (allocation-free, so a
//! master can call it in its step loop) and [`Accumulator::finish`] gives the
//! [`RunMetrics`]:
//!
//! - max |e|, RMS e and |e(t_end)| per joint; peak |τ| per joint;
//! - the time each joint, and any joint, spent saturated: Σ_k flag_k · (t_k − t_{k−1});
//! - the divergence time: the first t_k with a non-finite e or |e| > `divergence_error`;
//! - the recovery time after a fault window ending at t_off: the last t_k ≥ t_off at which the
//!   faulty joint's |e| ≥ `recovery_error`, minus t_off (0 if there is none, `None` —
//!   "never" — if it is still above at the last point);
//! - whether, and first when, any joint rested on a position stop.
//!
//! [`Criterion`] decides whether the arm tolerated the fault: |e| ≤ `max_error` on every joint
//! throughout, the faulty joint back below `recovery_error` for good within `recovery_time`
//! after the fault window, no divergence and (by default) no position stop touched.

use crate::Vec6;
use crate::model::NJ;

/// The thresholds of the tolerance criterion (all overridable; the defaults are the
/// campaign's and the study's).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Criterion {
    /// Bound on |e| of every joint, throughout the run (rad).
    pub max_error: f64,
    /// Bound the faulty joint's |e| must stay below after it has recovered (rad).
    pub recovery_error: f64,
    /// Time after the end of the fault window by which the faulty joint has recovered (s).
    pub recovery_time: f64,
    /// |e| beyond this on any joint (or a non-finite e) is divergence (rad).
    pub divergence_error: f64,
    /// Whether resting on a Table 1 position stop at any point breaks the criterion.
    pub forbid_stops: bool,
}

impl Default for Criterion {
    fn default() -> Self {
        Criterion {
            max_error: 0.05,
            recovery_error: 0.005,
            recovery_time: 2.0,
            divergence_error: 0.5,
            forbid_stops: true,
        }
    }
}

impl Criterion {
    /// Checks that every threshold is a finite positive number; the error names the field.
    pub fn validate(&self) -> Result<(), String> {
        for (name, v) in [
            ("max_error", self.max_error),
            ("recovery_error", self.recovery_error),
            ("recovery_time", self.recovery_time),
            ("divergence_error", self.divergence_error),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("{name} must be a finite number > 0, got {v}"));
            }
        }
        Ok(())
    }
}

/// The fault of a run, as the metrics need it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FaultWindow {
    /// The faulty joint, 0-based.
    pub joint: usize,
    /// The end of the fault window t_off (s).
    pub t_off: f64,
}

/// Why a run did not tolerate its fault (the first reason in this order).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// Every condition of the criterion holds.
    Tolerated,
    /// e became non-finite or exceeded `divergence_error`.
    Diverged,
    /// A joint rested on a position stop.
    StopHit,
    /// |e| exceeded `max_error` on some joint.
    ErrorBound,
    /// The faulty joint was not back below `recovery_error` for good in time.
    NotRecovered,
}

impl Verdict {
    /// The name used in datasets and reports.
    pub fn name(self) -> &'static str {
        match self {
            Verdict::Tolerated => "tolerated",
            Verdict::Diverged => "diverged",
            Verdict::StopHit => "stop_hit",
            Verdict::ErrorBound => "error_bound",
            Verdict::NotRecovered => "not_recovered",
        }
    }
}

/// The metrics of one run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunMetrics {
    /// Number of communication points.
    pub points: usize,
    /// The last time (s).
    pub t_end: f64,
    /// max |e| per joint (rad).
    pub max_e: [f64; NJ],
    /// RMS of e per joint (rad).
    pub rms_e: [f64; NJ],
    /// |e| at the last point, per joint (rad).
    pub e_end: [f64; NJ],
    /// max |τ| per joint (N·m).
    pub peak_tau: [f64; NJ],
    /// Time each joint spent saturated (s).
    pub t_saturated: [f64; NJ],
    /// Time any joint spent saturated (s).
    pub t_any_saturated: f64,
    /// First time of divergence, if any (s).
    pub divergence_time: Option<f64>,
    /// First time any joint rested on a position stop, if any (s).
    pub stop_time: Option<f64>,
    /// Recovery time after the fault window (s); `None` without a fault or if the faulty
    /// joint never recovered (then `recovered` is `Some(false)`).
    pub recovery_time: Option<f64>,
    /// Whether the faulty joint recovered for good (`None` without a fault).
    pub recovered: Option<bool>,
    /// The criterion's verdict.
    pub verdict: Verdict,
}

impl RunMetrics {
    /// Whether the run tolerated its fault.
    pub fn tolerated(&self) -> bool {
        self.verdict == Verdict::Tolerated
    }
    /// The largest max |e| over the joints (rad).
    pub fn worst_error(&self) -> f64 {
        self.max_e.iter().copied().fold(0.0, nan_max)
    }
}

/// numpy's max: a NaN anywhere makes the result NaN.
#[inline]
fn nan_max(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else {
        a.max(b)
    }
}

/// Collects a run point by point.
#[derive(Debug, Clone)]
pub struct Accumulator {
    criterion: Criterion,
    fault: Option<FaultWindow>,
    points: usize,
    t_prev: f64,
    t_last: f64,
    max_e: [f64; NJ],
    sum_e2: [f64; NJ],
    e_end: [f64; NJ],
    peak_tau: [f64; NJ],
    t_saturated: [f64; NJ],
    t_any_saturated: f64,
    divergence_time: Option<f64>,
    stop_time: Option<f64>,
    /// The last point after t_off with the faulty joint's |e| ≥ recovery_error.
    last_above: Option<f64>,
    last_point_above: bool,
}

impl Accumulator {
    /// An empty run judged by `criterion`, with the fault window `fault` (`None`: no fault).
    pub fn new(criterion: Criterion, fault: Option<FaultWindow>) -> Accumulator {
        Accumulator {
            criterion,
            fault,
            points: 0,
            t_prev: 0.0,
            t_last: 0.0,
            max_e: [0.0; NJ],
            sum_e2: [0.0; NJ],
            e_end: [0.0; NJ],
            peak_tau: [0.0; NJ],
            t_saturated: [0.0; NJ],
            t_any_saturated: 0.0,
            divergence_time: None,
            stop_time: None,
            last_above: None,
            last_point_above: false,
        }
    }

    /// One communication point: time, residual, command, saturation and stop flags.
    #[inline]
    pub fn push(
        &mut self,
        t: f64,
        e: &Vec6,
        tau: &Vec6,
        saturated: &[bool; NJ],
        at_stop: &[bool; NJ],
    ) {
        let dt = if self.points == 0 {
            0.0
        } else {
            t - self.t_prev
        };
        let mut diverged = false;
        let mut any_saturated = false;
        for j in 0..NJ {
            let a = e[j].abs();
            self.max_e[j] = nan_max(self.max_e[j], a);
            self.sum_e2[j] += e[j] * e[j];
            self.e_end[j] = a;
            self.peak_tau[j] = nan_max(self.peak_tau[j], tau[j].abs());
            if saturated[j] {
                self.t_saturated[j] += dt;
                any_saturated = true;
            }
            diverged |= !e[j].is_finite() || a > self.criterion.divergence_error;
        }
        if any_saturated {
            self.t_any_saturated += dt;
        }
        if diverged && self.divergence_time.is_none() {
            self.divergence_time = Some(t);
        }
        if self.stop_time.is_none() && at_stop.iter().any(|&s| s) {
            self.stop_time = Some(t);
        }
        if let Some(f) = self.fault {
            self.last_point_above =
                t >= f.t_off && e[f.joint].abs() >= self.criterion.recovery_error;
            if self.last_point_above {
                self.last_above = Some(t);
            }
        }
        self.t_prev = t;
        self.t_last = t;
        self.points += 1;
    }

    /// The verdict, if the points pushed so far already decide it: a failure no later
    /// point can undo. Each condition only grows with time — the divergence and the stop
    /// time once set stay, max |e| never decreases, and a faulty joint above
    /// `recovery_error` later than `recovery_time` after t_off makes the recovery late
    /// whatever follows — so `Some(v)` means the full run fails too (its verdict may name
    /// a reason of higher rank that comes later, e.g. divergence after the error bound).
    /// A run that passes is decided only at its last point. `v` is the verdict
    /// [`Accumulator::finish`] gives now.
    #[inline]
    pub fn decided(&self) -> Option<Verdict> {
        let c = &self.criterion;
        let worst = self.max_e.iter().copied().fold(0.0, nan_max);
        if self.divergence_time.is_some() || !worst.is_finite() {
            Some(Verdict::Diverged)
        } else if c.forbid_stops && self.stop_time.is_some() {
            Some(Verdict::StopHit)
        } else if worst > c.max_error {
            Some(Verdict::ErrorBound)
        } else if self.last_point_above
            && self
                .fault
                .is_some_and(|f| self.t_last - f.t_off > c.recovery_time)
        {
            Some(Verdict::NotRecovered)
        } else {
            None
        }
    }

    /// The fault window the points are judged against. A run restored from a state saved
    /// before its fault's onset takes its own window here: the points before t_on ≤ t_off
    /// never depend on it.
    pub fn set_fault(&mut self, fault: Option<FaultWindow>) {
        self.fault = fault;
    }

    /// Values in [`Accumulator::save`]'s form.
    pub const SAVED: usize = 3 + 5 * NJ + 1 + 3 * 2 + 1;

    /// The running sums as [`Accumulator::SAVED`] numbers, bit for bit (the criterion and
    /// the fault window are the run's own, given back to [`Accumulator::load`]).
    pub fn save(&self) -> [f64; Self::SAVED] {
        let mut out = [0.0; Self::SAVED];
        let mut i = 0;
        let mut put = |x: f64| {
            out[i] = x;
            i += 1;
        };
        put(self.points as f64);
        put(self.t_prev);
        put(self.t_last);
        for a in [
            &self.max_e,
            &self.sum_e2,
            &self.e_end,
            &self.peak_tau,
            &self.t_saturated,
        ] {
            a.iter().for_each(|&x| put(x));
        }
        put(self.t_any_saturated);
        for o in [self.divergence_time, self.stop_time, self.last_above] {
            put(o.is_some() as u8 as f64);
            put(o.unwrap_or(0.0));
        }
        put(self.last_point_above as u8 as f64);
        out
    }

    /// An accumulator in the state [`Accumulator::save`] gave.
    pub fn load(
        criterion: Criterion,
        fault: Option<FaultWindow>,
        saved: &[f64; Self::SAVED],
    ) -> Accumulator {
        let mut it = saved.iter().copied();
        let mut next = || it.next().expect("SAVED values");
        let points = next() as usize;
        let t_prev = next();
        let t_last = next();
        let mut arr = || -> [f64; NJ] { core::array::from_fn(|_| next()) };
        let (max_e, sum_e2, e_end, peak_tau, t_saturated) = (arr(), arr(), arr(), arr(), arr());
        let t_any_saturated = next();
        let mut opt = || -> Option<f64> {
            let set = next() != 0.0;
            let v = next();
            set.then_some(v)
        };
        let (divergence_time, stop_time, last_above) = (opt(), opt(), opt());
        let last_point_above = next() != 0.0;
        Accumulator {
            criterion,
            fault,
            points,
            t_prev,
            t_last,
            max_e,
            sum_e2,
            e_end,
            peak_tau,
            t_saturated,
            t_any_saturated,
            divergence_time,
            stop_time,
            last_above,
            last_point_above,
        }
    }

    /// The metrics of the points pushed so far.
    pub fn finish(&self) -> RunMetrics {
        let n = self.points.max(1) as f64;
        let rms_e = core::array::from_fn(|j| (self.sum_e2[j] / n).sqrt());
        let (recovery_time, recovered) = match self.fault {
            None => (None, None),
            Some(f) => match self.last_above {
                None => (Some(0.0), Some(true)),
                Some(_) if self.last_point_above => (None, Some(false)),
                Some(t) => (Some(t - f.t_off), Some(true)),
            },
        };
        let mut m = RunMetrics {
            points: self.points,
            t_end: self.t_last,
            max_e: self.max_e,
            rms_e,
            e_end: self.e_end,
            peak_tau: self.peak_tau,
            t_saturated: self.t_saturated,
            t_any_saturated: self.t_any_saturated,
            divergence_time: self.divergence_time,
            stop_time: self.stop_time,
            recovery_time,
            recovered,
            verdict: Verdict::Tolerated,
        };
        let c = &self.criterion;
        m.verdict = if m.divergence_time.is_some() || !m.worst_error().is_finite() {
            Verdict::Diverged
        } else if c.forbid_stops && m.stop_time.is_some() {
            Verdict::StopHit
        } else if m.worst_error() > c.max_error {
            Verdict::ErrorBound
        } else if recovered == Some(false) || recovery_time.is_some_and(|r| r > c.recovery_time) {
            Verdict::NotRecovered
        } else {
            Verdict::Tolerated
        };
        m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const NO: [bool; NJ] = [false; NJ];

    fn e(j: usize, x: f64) -> Vec6 {
        let mut v = Vec6::zeros();
        v[j] = x;
        v
    }

    #[test]
    fn hand_computed_run() {
        // Joint 2 (index 1) faulty, window ends at 1.0 s; points every 0.5 s.
        let mut acc = Accumulator::new(
            Criterion::default(),
            Some(FaultWindow {
                joint: 1,
                t_off: 1.0,
            }),
        );
        let mut sat = NO;
        sat[3] = true;
        acc.push(0.0, &e(1, 0.0), &e(0, 10.0), &NO, &NO);
        acc.push(0.5, &e(1, 0.03), &e(0, -20.0), &sat, &NO);
        acc.push(1.0, &e(1, -0.01), &e(0, 5.0), &sat, &NO);
        acc.push(1.5, &e(1, 0.004), &e(0, 1.0), &NO, &NO);
        let m = acc.finish();
        assert_eq!(m.points, 4);
        assert_eq!(m.max_e[1], 0.03);
        assert!(
            (m.rms_e[1] - ((0.03f64.powi(2) + 0.01f64.powi(2) + 0.004f64.powi(2)) / 4.0).sqrt())
                .abs()
                < 1e-18
        );
        assert_eq!(m.e_end[1], 0.004);
        assert_eq!(m.peak_tau[0], 20.0);
        assert_eq!(m.t_saturated[3], 1.0);
        assert_eq!(m.t_any_saturated, 1.0);
        // Last point at or after t_off with |e2| ≥ 5 mrad: 1.0 s, so recovery 0 s.
        assert_eq!((m.recovery_time, m.recovered), (Some(0.0), Some(true)));
        assert_eq!(m.verdict, Verdict::Tolerated);
    }

    #[test]
    fn each_verdict() {
        let f = Some(FaultWindow {
            joint: 0,
            t_off: 0.0,
        });
        let run = |points: &[(f64, f64, bool)]| {
            let mut acc = Accumulator::new(Criterion::default(), f);
            for &(t, x, stop) in points {
                let mut s = NO;
                s[2] = stop;
                acc.push(t, &e(0, x), &Vec6::zeros(), &NO, &s);
            }
            acc.finish()
        };
        assert_eq!(
            run(&[(0.0, 0.0, false), (1.0, 0.6, false)]).verdict,
            Verdict::Diverged
        );
        assert_eq!(
            run(&[(0.0, 0.0, false), (1.0, f64::NAN, false)]).verdict,
            Verdict::Diverged
        );
        assert_eq!(run(&[(0.0, 0.0, true)]).verdict, Verdict::StopHit);
        assert_eq!(
            run(&[(0.0, 0.06, false), (3.0, 0.0, false)]).verdict,
            Verdict::ErrorBound
        );
        // Still above at the end: never recovered.
        let m = run(&[(0.0, 0.01, false), (1.0, 0.01, false)]);
        assert_eq!(
            (m.verdict, m.recovered, m.recovery_time),
            (Verdict::NotRecovered, Some(false), None)
        );
        // Recovered, but only after 2.5 s > 2 s.
        let m = run(&[(0.0, 0.01, false), (2.5, 0.01, false), (3.0, 0.001, false)]);
        assert_eq!(
            (m.verdict, m.recovery_time),
            (Verdict::NotRecovered, Some(2.5))
        );
        // Stops allowed by the criterion.
        let mut acc = Accumulator::new(
            Criterion {
                forbid_stops: false,
                ..Criterion::default()
            },
            None,
        );
        acc.push(0.0, &Vec6::zeros(), &Vec6::zeros(), &NO, &[true; NJ]);
        let m = acc.finish();
        assert_eq!(
            (m.verdict, m.stop_time, m.recovered),
            (Verdict::Tolerated, Some(0.0), None)
        );
    }

    #[test]
    fn decided_early_agrees_with_the_full_run() {
        // A run that breaks each condition at 1.0 s and goes on to 3.0 s: `decided` names a
        // failure from the first point that shows it, and the full run fails too.
        let f = Some(FaultWindow {
            joint: 0,
            t_off: 0.5,
        });
        // (name, the failure, the run's (|e| on joint 1, at a stop) at time t)
        type Case = (&'static str, Verdict, fn(f64) -> (f64, bool));
        let cases: [Case; 4] = [
            ("error", Verdict::ErrorBound, |t| {
                (if t >= 1.0 { 0.06 } else { 0.0 }, false)
            }),
            ("stop", Verdict::StopHit, |t| (0.0, t >= 1.0)),
            ("diverged", Verdict::Diverged, |t| {
                (if t >= 1.0 { 0.7 } else { 0.0 }, false)
            }),
            // Above 5 mrad from 2.0 s on: late once t − t_off > 2 s, at 2.75 s.
            ("late", Verdict::NotRecovered, |t| {
                (if t >= 2.0 { 0.01 } else { 0.0 }, false)
            }),
        ];
        for (name, verdict, shape) in cases {
            let mut acc = Accumulator::new(Criterion::default(), f);
            let mut first = None;
            for k in 0..=12 {
                let t = 0.25 * k as f64;
                let (x, stop) = shape(t);
                let mut s = NO;
                s[1] = stop;
                acc.push(t, &e(0, x), &Vec6::zeros(), &NO, &s);
                if first.is_none() && acc.decided().is_some() {
                    first = Some((t, acc.decided().unwrap(), acc.finish().verdict));
                }
            }
            let (t, v, partial) = first.unwrap_or_else(|| panic!("{name}: never decided"));
            let expect_t = if name == "late" { 2.75 } else { 1.0 };
            assert_eq!((t, v, partial), (expect_t, verdict, verdict), "{name}");
            assert!(!acc.finish().tolerated(), "{name}");
        }
        // A passing run is never decided early.
        let mut acc = Accumulator::new(Criterion::default(), f);
        for k in 0..=12 {
            acc.push(0.25 * k as f64, &e(0, 0.001), &Vec6::zeros(), &NO, &NO);
            assert_eq!(acc.decided(), None);
        }
        assert!(acc.finish().tolerated());
    }

    #[test]
    fn saved_accumulator_goes_on_bit_for_bit() {
        let f = Some(FaultWindow {
            joint: 2,
            t_off: 0.3,
        });
        let mut whole = Accumulator::new(Criterion::default(), f);
        let mut sat = NO;
        sat[4] = true;
        let point = |acc: &mut Accumulator, k: usize| {
            let t = 0.1 * k as f64;
            let x = (k as f64 * 0.7).sin() * 0.02;
            let s = if k.is_multiple_of(3) { sat } else { NO };
            let stop = if k == 7 { [true; NJ] } else { NO };
            acc.push(t, &e(2, x), &e(1, 3.0 * x), &s, &stop);
        };
        for k in 0..4 {
            point(&mut whole, k);
        }
        let mut resumed = Accumulator::load(Criterion::default(), f, &whole.save());
        for k in 4..10 {
            point(&mut whole, k);
            point(&mut resumed, k);
        }
        assert_eq!(whole.finish(), resumed.finish());
        assert_eq!(
            whole.save().map(f64::to_bits),
            resumed.save().map(f64::to_bits)
        );
    }

    #[test]
    fn criterion_validation_names_the_field() {
        let bad = Criterion {
            recovery_time: -1.0,
            ..Criterion::default()
        };
        assert!(bad.validate().unwrap_err().contains("recovery_time"));
        let nan = Criterion {
            max_error: f64::NAN,
            ..Criterion::default()
        };
        assert!(nan.validate().unwrap_err().contains("max_error"));
        assert!(Criterion::default().validate().is_ok());
    }
}
