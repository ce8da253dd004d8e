//! The bench's reference trajectory: the bench, not a controller, owns it. It is built from
//! `traj.*` settings (the names, types and start values of PumaController's `traj.*`
//! parameters, the paper's trajectory by default) by [`puma::trajectory`], fed to a
//! controller's reference inputs where the wiring names them ([`crate::wiring`]), and it is
//! what the run metrics measure the plant's joint angles against ([`Residual`]).

use anyhow::{Context, Result, bail};
use puma::Vec6;
use puma::trajectory::{Order, Setpoint, Trajectory};

use crate::assign::{Assignment, Value};
use crate::table::{Causality, VariableTable};

/// The bench's `traj.*` settings as a variable table: PumaController's `traj.*` parameters
/// (one declaration of the names).
pub fn table() -> VariableTable {
    let full = VariableTable::controller();
    let vars = full
        .vars
        .iter()
        .filter(|v| v.name.starts_with("traj.") && v.causality == Causality::Parameter)
        .cloned()
        .collect();
    VariableTable::new("bench", vars)
}

/// The bench's reference trajectory.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reference {
    trajectory: Trajectory,
}

impl Default for Reference {
    fn default() -> Self {
        Reference {
            trajectory: Trajectory::paper(),
        }
    }
}

impl Reference {
    /// The paper's trajectory with `settings` (`traj.q_goal=…`, `traj.duration=4`, …)
    /// applied in order; unknown names and invalid trajectories are errors.
    pub fn from_settings(settings: &[Assignment]) -> Result<Reference> {
        let tr = Trajectory::paper();
        let (mut start, mut goal) = (tr.start(), tr.goal());
        let (mut t_start, mut duration) = (tr.t_start(), tr.duration());
        let mut degree = match tr.order() {
            Order::Quintic => 5,
            Order::Septic => 7,
        };
        let table = table();
        for a in settings {
            for s in table
                .resolve(a)
                .with_context(|| format!("in the bench's reference setting {}", a.name))?
            {
                let real = match s.value {
                    Value::Real(x) => x,
                    Value::Integer(k) => k as f64,
                    _ => bail!("bench: {} takes a number", s.name),
                };
                let elem = |prefix: &str| -> Option<usize> {
                    let inner = s.name.strip_prefix(prefix)?.strip_prefix('[')?;
                    inner.strip_suffix(']')?.parse::<usize>().ok()
                };
                if let Some(k) = elem("traj.q_start") {
                    start[k - 1] = real;
                } else if let Some(k) = elem("traj.q_goal") {
                    goal[k - 1] = real;
                } else {
                    match s.name.as_str() {
                        "traj.t_start" => t_start = real,
                        "traj.duration" => duration = real,
                        "traj.order" => degree = real as i32,
                        other => bail!("bench: {other} is not a reference setting"),
                    }
                }
            }
        }
        let order = Order::from_degree(degree as f64).map_err(|e| anyhow::anyhow!("bench: {e}"))?;
        let trajectory = Trajectory::new(start, goal, t_start, duration, order)
            .map_err(|e| anyhow::anyhow!("bench: {e}"))?;
        Ok(Reference { trajectory })
    }

    /// The trajectory.
    pub fn trajectory(&self) -> &Trajectory {
        &self.trajectory
    }

    /// The setpoint at t.
    #[inline]
    pub fn at(&self, t: f64) -> Setpoint {
        self.trajectory.at(t)
    }
}

/// The residual the run metrics judge, e = q_ref − q of the plant, on the convention the
/// metrics have always had: at t_k (k ≥ 1) the residual of t_{k−1} (what a controller with
/// a one-step computational delay acted on over [t_{k−1}, t_k]), at t_0 that of t_0. For
/// PumaController it equals its output `e` bit for bit.
#[derive(Debug, Clone, Copy, Default)]
pub struct Residual {
    previous: Option<Vec6>,
}

impl Residual {
    /// The residual it holds for the next point (`None` before the first), to save it.
    pub fn held(&self) -> Option<Vec6> {
        self.previous
    }
    /// A residual that holds `previous` (what [`Residual::held`] gave).
    pub fn holding(previous: Option<Vec6>) -> Residual {
        Residual { previous }
    }
    /// The residual to record at the point (t, q): pushes the one of t and returns the one
    /// of the previous point.
    #[inline]
    pub fn push(&mut self, reference: &Reference, t: f64, q: &Vec6) -> Vec6 {
        let now = reference.at(t).q - q;
        let out = self.previous.unwrap_or(now);
        self.previous = Some(now);
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_is_the_controllers_default() {
        // PumaController's traj.* start values are the paper's trajectory.
        let r = Reference::from_settings(&[]).unwrap();
        assert_eq!(r.trajectory(), &Trajectory::paper());
        let t = table();
        assert_eq!(t.array("traj.q_start").len(), 6);
        assert!(t.get("traj.order").is_some());
    }

    #[test]
    fn settings_and_errors() {
        let a = |s: &str| Assignment::parse(s).unwrap();
        let r = Reference::from_settings(&[
            a("traj.q_goal=2"),
            a("traj.q_goal[3]=0.5"),
            a("traj.order=5"),
        ])
        .unwrap();
        assert_eq!(
            r.trajectory().goal(),
            Vec6::new(2.0, 2.0, 0.5, 2.0, 2.0, 2.0)
        );
        assert_eq!(r.trajectory().order(), Order::Quintic);
        let e = Reference::from_settings(&[a("traj.speed=1")]).unwrap_err();
        assert!(format!("{e:#}").contains("traj.speed"), "{e:#}");
        let e = Reference::from_settings(&[a("traj.duration=0")]).unwrap_err();
        assert!(format!("{e:#}").contains("traj.duration"), "{e:#}");
    }

    #[test]
    fn residual_is_one_point_late() {
        let r = Reference::default();
        let mut res = Residual::default();
        let q0 = Vec6::repeat(0.9);
        let q1 = Vec6::repeat(0.8);
        assert_eq!(res.push(&r, 0.0, &q0), r.at(0.0).q - q0);
        assert_eq!(res.push(&r, 0.001, &q1), r.at(0.0).q - q0);
        assert_eq!(res.push(&r, 0.002, &q1), r.at(0.001).q - q1);
    }
}
