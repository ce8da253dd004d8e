//! Runs every preset × mode × paper fault case in the core closed loop and prints the
//! residuals: `cargo run --release -p puma --example presets`.

use puma::closed_loop::run;
use puma::control::{ControlLaw, Controller, DesignSpec, Mode, Preset};
use puma::fault::{Fault, FaultSpec};
use puma::plant::{Plant, PlantSettings};
use puma::trajectory::Trajectory;
use puma::{Model, Vec6};

fn main() {
    let model = Model::puma560();
    let traj = Trajectory::paper();
    for preset in [Preset::Tuned, Preset::Paper] {
        for mode in [Mode::Pid, Mode::PolePlacement, Mode::Hybrid] {
            let v = preset.values(mode).unwrap();
            let feedback = match v.poles {
                Some(poles) => {
                    DesignSpec::paper_point(2.5, v.source, poles)
                        .design(&model)
                        .unwrap()
                        .gain
                }
                None => puma::paper::paper_feedback_gain(),
            };
            for case in 1..=3u8 {
                let law = ControlLaw {
                    mode,
                    pid: v.pid,
                    feedback,
                    feedback_ki: v.feedback_ki,
                    derivative: v.derivative,
                    compensation: v.compensation,
                    tau_max: Vec6::from_row_slice(&model.limits().torque),
                    anti_windup: v.anti_windup,
                };
                let fault = Fault::new(FaultSpec::paper_case(case, 1.0)).unwrap();
                let mut plant = Plant::new(
                    model.clone(),
                    fault,
                    PlantSettings::default(),
                    traj.start(),
                    Vec6::zeros(),
                )
                .unwrap();
                let mut ctrl = Controller::new(law, traj, model.clone(), 0.0).unwrap();
                let mut max_e = Vec6::zeros();
                let mut last = Vec6::zeros();
                let mut sat = 0usize;
                let mut limit = 0usize;
                let mut peak_tau = 0.0f64;
                run(&mut plant, &mut ctrl, 1e-3, 6000, |s| {
                    max_e = max_e.zip_map(&s.e, |a, b| a.max(b.abs()));
                    last = s.e;
                    peak_tau = peak_tau.max(s.tau_cmd.amax());
                    sat += s.flags.saturated.iter().any(|x| *x) as usize;
                    limit += s.flags.position_limit.iter().any(|x| *x) as usize;
                })
                .unwrap();
                println!(
                    "{:<6} {:<15} case {case}: max|e| {:.4} {:.4} {:.4} {:.4} {:.4} {:.4}  |e(6s)|max {:.2e}  peak tau {:.0}  sat steps {sat} stop steps {limit}",
                    preset.name(),
                    mode.name(),
                    max_e[0],
                    max_e[1],
                    max_e[2],
                    max_e[3],
                    max_e[4],
                    max_e[5],
                    last.amax(),
                    peak_tau
                );
            }
        }
    }
}
