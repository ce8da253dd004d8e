//! The paper's printed gains (`preset=paper`) do not stabilise the arm, but a run with them
//! goes to the end: the controller never hands NaN to the plant, the plant stays finite.

mod common;

use common::*;

fn paper_run(mode: &str) {
    let (plant, controller) = fmus();
    let csv = scratch(&format!("paper-{mode}.csv"));
    let set_mode = format!("mode={mode}");
    cosim_ok(&[
        "fmu",
        "--plant",
        plant.to_str().unwrap(),
        "--controller",
        controller.to_str().unwrap(),
        "--set-plant",
        "fault.kind=constant",
        "--set-controller",
        "preset=paper",
        &set_mode,
        "--csv",
        csv.to_str().unwrap(),
    ]);
    let t = Csv::read(&csv);
    assert_eq!(t.rows.len(), 6001);
    assert!((t.rows[6000][0] - 6.0).abs() < 1e-12);
    for i in 1..=6 {
        let q = t.col(&format!("plant.q[{i}]"));
        let qd = t.col(&format!("plant.qd[{i}]"));
        for r in &t.rows {
            assert!(
                r[q].is_finite() && r[qd].is_finite(),
                "{mode}: t = {}",
                r[0]
            );
        }
    }
}

#[test]
fn paper_pid_runs_to_the_end() {
    paper_run("pid");
}

#[test]
fn paper_pole_placement_runs_to_the_end() {
    paper_run("pole_placement");
}

#[test]
fn paper_hybrid_runs_to_the_end() {
    paper_run("hybrid");
}
