//! `puma-cosim fmu` (the two FMUs through the `fmi` crate) and `puma-cosim native` (the
//! linked models in `puma::closed_loop::run`) give the same run of the paper scenario:
//! 6 s at 1 ms, tuned preset, fault case 1 (constant 40 N·m on joint 2 from 1.5 to 2.5 s).

mod common;

use common::*;
use puma_cosim::fmu::Fmu;
use puma_cosim::{Kind, VariableTable};

fn agree(mode: &str) {
    let (plant, controller) = fmus();
    let set_controller = format!("mode={mode}");
    let fmu_csv = scratch(&format!("agree-fmu-{mode}.csv"));
    let native_csv = scratch(&format!("agree-native-{mode}.csv"));
    let common_args = [
        "--t-end",
        "6",
        "--step",
        "0.001",
        "--set-plant",
        "fault.kind=constant",
        "fault.joint=2",
        "--set-controller",
        "preset=tuned",
        &set_controller,
    ];
    let mut a = vec![
        "fmu",
        "--plant",
        plant.to_str().unwrap(),
        "--controller",
        controller.to_str().unwrap(),
        "--csv",
        fmu_csv.to_str().unwrap(),
    ];
    a.extend(common_args);
    cosim_ok(&a);
    let mut b = vec!["native", "--csv", native_csv.to_str().unwrap()];
    b.extend(common_args);
    cosim_ok(&b);

    let f = Csv::read(&fmu_csv);
    let n = Csv::read(&native_csv);
    assert_eq!(f.rows.len(), 6001, "rows t = 0 … 6 s");
    assert_eq!(n.rows.len(), 6001);
    assert_eq!(f.header[0], "time");
    assert!((f.rows[6000][0] - 6.0).abs() < 1e-12);
    // Every native column is an FMU output of the same name.
    for (j, name) in n.header.iter().enumerate() {
        let i = f.col(name);
        let strict = ["plant.q[", "plant.qd[", "controller.tau["]
            .iter()
            .any(|p| name.starts_with(p));
        for (k, (rf, rn)) in f.rows.iter().zip(&n.rows).enumerate() {
            let (x, y) = (rf[i], rn[j]);
            let tol = if strict {
                1e-9
            } else {
                1e-9 * x.abs().max(1.0)
            };
            assert!(
                (x - y).abs() <= tol,
                "{mode}: {name} at row {k} (t = {}): fmu {x} vs native {y}",
                rf[0]
            );
        }
    }
    for i in 1..=6 {
        let name = format!("controller.e[{i}]");
        for csv in [&f, &n] {
            let e = csv.rows[6000][csv.col(&name)];
            assert!(e.abs() < 0.01, "{mode}: |{name}(6 s)| = {e}");
        }
    }
    // The fault acted on joint 2 only, inside its window.
    let fault = f.col("plant.tau_fault[2]");
    let t15 = f.rows[1600][fault];
    assert!((t15 - 40.0).abs() < 1e-12, "fault at 1.6 s: {t15}");
    assert_eq!(f.rows[3000][fault], 0.0);
}

#[test]
fn pid_fmu_equals_native() {
    agree("pid");
}

#[test]
fn pole_placement_fmu_equals_native() {
    agree("pole_placement");
}

#[test]
fn hybrid_fmu_equals_native() {
    agree("hybrid");
}

/// The variable tables read from the FMUs' model descriptions equal those of the linked
/// crates (value references, names, types, enumeration items, causality), so both modes
/// accept the same `NAME=VALUE`. (An FMU may declare a choice as an Enumeration type or as
/// an Integer with coded values in its description; the items must be the same.)
#[test]
fn fmu_tables_equal_linked_tables() {
    let (plant, controller) = fmus();
    let p = Fmu::load(&plant).unwrap();
    let c = Fmu::load(&controller).unwrap();
    let native = puma_cosim::native::Native::new();
    let same = |a: &VariableTable, b: &VariableTable| {
        assert_eq!(a.model, b.model);
        assert_eq!(a.vars.len(), b.vars.len());
        for (x, y) in a.vars.iter().zip(&b.vars) {
            let (mut x, mut y) = (x.clone(), y.clone());
            for v in [&mut x, &mut y] {
                if let Kind::Enumeration { type_name, .. } = &mut v.kind {
                    *type_name = None;
                }
            }
            assert_eq!(x, y);
        }
    };
    same(p.table(), native.plant_table());
    same(c.table(), native.controller_table());
}
