//! The Rust `fmi` crate's FMI 3.0 import (0.8) as a master of the FMI 3.0 archives
//! (target/fmu/fmi3/), against the FMI 2.0 archives through the same crate:
//!
//! - the paper scenario's closed loop (tuned PID, fault case 1, 6 s at 1 ms) in co-simulation,
//!   in step mode and in event mode, equals the FMI 2.0 run of `puma-cosim fmu` to 1e-12 (of
//!   each value's size); in event mode with early return and 4 ms steps, which the controller
//!   ends at its 1 ms samples, to 1e-11 (rounded step sizes);
//! - the plant alone in model exchange, integrated here by a fixed-step RK4 through both
//!   standards' model-exchange calls (time events of a sine fault window), is the same run;
//! - refusals seen from this importer (its FMI 3.0 instances have no FMU-state calls).
//!
//! The crate's FMI 3.0 model description leaves `<Enumeration>` variables out (fmi-schema
//! 0.8 reads no such element): their value references are read from the archive's XML here.

mod common;

use std::collections::HashMap;

use common::*;
use fmi::EventFlags;
use fmi::fmi3::import::Fmi3Import;
use fmi::fmi3::{CoSimulation, Common, Fmi3Error, Fmi3Model, GetSet};
use fmi::traits::{FmiImport, FmiInstance, FmiModelExchange, FmiStatus};

/// An imported FMI 3.0 archive and its variables' value references by name.
struct Fmu3 {
    import: Fmi3Import,
    vr: HashMap<String, u32>,
}

fn attr<'a>(line: &'a str, name: &str) -> Option<&'a str> {
    let key = format!(" {name}=\"");
    let start = line.find(&key)? + key.len();
    Some(&line[start..start + line[start..].find('"')?])
}

impl Fmu3 {
    fn load(name: &str) -> Fmu3 {
        fmus(); // builds every archive
        let path = fmu_dir().join("fmi3").join(format!("{name}.fmu"));
        let import: Fmi3Import = fmi::import::from_path(&path).expect("an FMI 3.0 archive");
        let md = import.model_description();
        assert_eq!(md.fmi_version, "3.0");
        let mut vr: HashMap<String, u32> = md
            .model_variables
            .iter_abstract()
            .map(|v| (v.name().to_string(), v.value_reference()))
            .collect();
        let xml =
            std::fs::read_to_string(import.archive_path().join("modelDescription.xml")).unwrap();
        for line in xml
            .lines()
            .filter(|l| l.trim_start().starts_with("<Enumeration "))
        {
            vr.insert(
                attr(line, "name").unwrap().to_string(),
                attr(line, "valueReference").unwrap().parse().unwrap(),
            );
        }
        Fmu3 { import, vr }
    }
    fn vr(&self, name: &str) -> u32 {
        *self
            .vr
            .get(name)
            .unwrap_or_else(|| panic!("no variable {name}"))
    }
}

/// The paper run's loop (pumaftc.masters.cosim's schedule) over the FMI 3.0 archives:
/// rows (t, plant q, plant qd, controller tau). In event mode the instances handle their
/// events (the controller's samples) before the values are exchanged; with early return the
/// controller steps first and the plant follows it to the time it reached.
fn closed_loop(event_mode: bool, early_return: bool, step: f64) -> Vec<Vec<f64>> {
    let (p, c) = (Fmu3::load("PumaPlant"), Fmu3::load("PumaController"));
    let mut plant = p
        .import
        .instantiate_cs("plant", false, false, event_mode, early_return, &[])
        .expect("fmi3InstantiateCoSimulation");
    let mut ctrl = c
        .import
        .instantiate_cs("controller", false, false, event_mode, early_return, &[])
        .expect("fmi3InstantiateCoSimulation");
    let t_end = 6.0;
    Common::enter_initialization_mode(&mut plant, None, 0.0, Some(t_end)).unwrap();
    Common::enter_initialization_mode(&mut ctrl, None, 0.0, Some(t_end)).unwrap();
    // Fault case 1 (kind constant: Enumeration item 2), mode pid (1), preset tuned (2).
    plant.set_int64(&[p.vr("fault.kind")], &[2]).unwrap();
    ctrl.set_int64(&[c.vr("mode"), c.vr("preset")], &[1, 2])
        .unwrap();
    let (pq, ptau) = ([p.vr("q"), p.vr("qd")], [p.vr("tau")]);
    let (cq, ctau) = ([c.vr("q"), c.vr("qd")], [c.vr("tau")]);
    let mut x = [0.0; 12];
    let mut tau = [0.0; 6];
    plant.get_float64(&pq, &mut x).unwrap();
    ctrl.set_float64(&cq, &x).unwrap();
    Common::exit_initialization_mode(&mut plant).unwrap();
    Common::exit_initialization_mode(&mut ctrl).unwrap();
    let events = |inst: &mut fmi::fmi3::instance::InstanceCS| {
        let mut flags = EventFlags::default();
        loop {
            Common::update_discrete_states(inst, &mut flags).unwrap();
            if !flags.discrete_states_need_update {
                break;
            }
        }
        inst.enter_step_mode().unwrap();
    };
    if event_mode {
        events(&mut plant);
        events(&mut ctrl);
    }
    let (mut rows, mut t) = (Vec::new(), 0.0f64);
    let (mut ctrl_event, mut plant_event) = (false, false);
    loop {
        plant.get_float64(&pq, &mut x).unwrap();
        ctrl.set_float64(&cq, &x).unwrap();
        if ctrl_event {
            Common::enter_event_mode(&mut ctrl).unwrap();
            events(&mut ctrl);
        }
        ctrl.get_float64(&ctau, &mut tau).unwrap();
        plant.set_float64(&ptau, &tau).unwrap();
        if plant_event {
            Common::enter_event_mode(&mut plant).unwrap();
            events(&mut plant);
        }
        rows.push([&[t][..], &x, &tau].concat());
        if t >= t_end - 1e-9 {
            break;
        }
        let h = if t + step <= t_end + 1e-9 {
            step
        } else {
            t_end - t
        };
        let (mut term, mut early, mut reached) = (false, false, 0.0);
        ctrl.do_step(
            t,
            h,
            true,
            &mut ctrl_event,
            &mut term,
            &mut early,
            &mut reached,
        )
        .unwrap();
        assert!(early || (reached - (t + h)).abs() <= 1e-12, "{t} {reached}");
        // The plant follows to where the controller ended (the whole step: h itself).
        let ended_early = early;
        let plant_h = if ended_early { reached - t } else { h };
        let mut plant_reached = 0.0;
        plant
            .do_step(
                t,
                plant_h,
                true,
                &mut plant_event,
                &mut term,
                &mut early,
                &mut plant_reached,
            )
            .unwrap();
        assert!(!early && (plant_reached - reached).abs() <= 1e-12);
        // The next communication point: where an early return ended, else on the grid of
        // `step` (as the FMI 2.0 masters count it).
        t = if ended_early {
            reached
        } else {
            ((t + h) / step).round() * step
        };
    }
    Common::terminate(&mut plant).unwrap();
    Common::terminate(&mut ctrl).unwrap();
    rows
}

/// The same scenario through the FMI 2.0 archives (`puma-cosim fmu`, the `fmi` crate's FMI
/// 2.0 import).
fn fmi2_run() -> Csv {
    let (plant, controller) = fmus();
    let csv = scratch("fmi3-reference.csv");
    cosim_ok(&[
        "fmu",
        "--plant",
        plant.to_str().unwrap(),
        "--controller",
        controller.to_str().unwrap(),
        "--csv",
        csv.to_str().unwrap(),
        "--t-end",
        "6",
        "--step",
        "0.001",
        "--set-plant",
        "fault.kind=constant",
        "--set-controller",
        "mode=pid",
        "preset=tuned",
    ]);
    Csv::read(&csv)
}

#[test]
fn fmi3_co_simulation_through_the_fmi_crate_equals_fmi2() {
    let reference = fmi2_run();
    let cols: Vec<usize> = (1..=6)
        .map(|i| format!("plant.q[{i}]"))
        .chain((1..=6).map(|i| format!("plant.qd[{i}]")))
        .chain((1..=6).map(|i| format!("controller.tau[{i}]")))
        .map(|n| reference.col(&n))
        .collect();
    for (event_mode, early_return, step) in [
        (false, false, 1e-3),
        (true, false, 1e-3),
        (true, true, 4e-3),
    ] {
        let rows = closed_loop(event_mode, early_return, step);
        assert_eq!(
            rows.len(),
            reference.rows.len(),
            "{event_mode} {early_return} {step}"
        );
        // Relative to the value's size (N·m torques up to 10² N·m): with 4 ms steps cut at
        // the 1 ms samples the plant steps by differences of sample times, which round
        // differently from the FMI 2.0 master's fixed 1 ms.
        let mut worst = 0.0f64;
        for (r, f) in rows.iter().zip(&reference.rows) {
            assert!((r[0] - f[0]).abs() <= 1e-12);
            for (k, &c) in cols.iter().enumerate() {
                worst = worst.max((r[1 + k] - f[c]).abs() / f[c].abs().max(1.0));
            }
        }
        println!(
            "event mode {event_mode}, early return {early_return}, step {step}: max |FMI 3 - FMI 2| / max(1, |FMI 2|) = {worst:e}"
        );
        // The same schedule agrees to the last bits; the 4 ms schedule's rounded step sizes
        // leave a few 1e-12 after 6 s (measured 1.8e-12).
        let tol = if step == 1e-3 { 1e-12 } else { 1e-11 };
        assert!(worst <= tol, "{event_mode} {early_return} {step}: {worst}");
    }
}

/// One RK4 step of the plant's states through `derivatives` at (t, x).
fn rk4(
    x: &[f64; 12],
    t: f64,
    h: f64,
    mut derivatives: impl FnMut(f64, &[f64; 12]) -> [f64; 12],
) -> [f64; 12] {
    let add = |a: &[f64; 12], b: &[f64; 12], s: f64| core::array::from_fn(|i| a[i] + s * b[i]);
    let k1 = derivatives(t, x);
    let k2 = derivatives(t + h / 2.0, &add(x, &k1, h / 2.0));
    let k3 = derivatives(t + h / 2.0, &add(x, &k2, h / 2.0));
    let k4 = derivatives(t + h, &add(x, &k3, h));
    core::array::from_fn(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
}

/// A small model-exchange master, the same for both standards (the crate's generic
/// `FmiModelExchange`): from the end of initialization to `t_end`, event iterations at the
/// time events the FMU announces, fixed-step RK4 between them. The states after every step,
/// and the number of events.
fn model_exchange<I: FmiModelExchange>(inst: &mut I, t_end: f64, h: f64) -> (Vec<[f64; 12]>, usize)
where
    <<I as FmiInstance>::Status as FmiStatus>::Err: std::fmt::Debug,
{
    let mut flags = EventFlags::default();
    let (mut x, mut t, mut events, mut rows) = ([0.0; 12], 0.0f64, 0, Vec::new());
    loop {
        loop {
            inst.update_discrete_states(&mut flags).expect("update");
            if !flags.discrete_states_need_update {
                break;
            }
        }
        inst.enter_continuous_time_mode().expect("continuous");
        inst.get_continuous_states(&mut x).expect("states");
        rows.push(x);
        let until = flags.next_event_time.unwrap_or(t_end).min(t_end);
        while t < until - 1e-12 {
            let step = h.min(until - t);
            x = rk4(&x, t, step, |s, y| {
                inst.set_time(s).expect("time");
                inst.set_continuous_states(y).expect("set states");
                let mut dx = [0.0; 12];
                inst.get_continuous_state_derivatives(&mut dx)
                    .expect("derivatives");
                dx
            });
            t += step;
            inst.set_time(t).expect("time");
            inst.set_continuous_states(&x).expect("set states");
            rows.push(x);
        }
        if t >= t_end - 1e-12 {
            return (rows, events);
        }
        inst.enter_event_mode().expect("event mode");
        events += 1;
    }
}

#[test]
fn fmi3_model_exchange_through_the_fmi_crate_equals_fmi2() {
    use fmi::fmi2::import::Fmi2Import;
    use fmi::fmi2::instance::Common as Fmi2Common;
    let (plant2, _) = fmus();
    let p3 = Fmu3::load("PumaPlant");
    let fmi2: Fmi2Import = fmi::import::from_path(&plant2).unwrap();
    let vr2 = |name: &str| {
        fmi2.model_description()
            .model_variables
            .variables
            .iter()
            .find(|v| v.name == name)
            .unwrap_or_else(|| panic!("{name}"))
            .value_reference
    };
    // A sine fault on joint 2 from 0.2 s to 0.3 s (two time events), 0.5 s at 1 ms.
    let t_end = 0.5;
    let mut me3 = p3.import.instantiate_me("plant3", false, false).unwrap();
    FmiInstance::enter_initialization_mode(&mut me3, None, 0.0, Some(t_end)).unwrap();
    me3.set_int64(&[p3.vr("fault.kind")], &[3]).unwrap();
    me3.set_float64(&[p3.vr("fault.t_on"), p3.vr("fault.t_off")], &[0.2, 0.3])
        .unwrap();
    FmiInstance::exit_initialization_mode(&mut me3).unwrap();
    let mut me2 = fmi2.instantiate_me("plant2", false, false).unwrap();
    FmiInstance::enter_initialization_mode(&mut me2, None, 0.0, Some(t_end)).unwrap();
    Fmi2Common::set_integer(&mut me2, &[vr2("fault.kind")], &[3]).unwrap();
    Fmi2Common::set_real(
        &mut me2,
        &[vr2("fault.t_on"), vr2("fault.t_off")],
        &[0.2, 0.3],
    )
    .unwrap();
    FmiInstance::exit_initialization_mode(&mut me2).unwrap();
    let (rows3, events3) = model_exchange(&mut me3, t_end, 1e-3);
    let (rows2, events2) = model_exchange(&mut me2, t_end, 1e-3);
    assert_eq!(
        (events3, events2),
        (2, 2),
        "the fault window's start and end"
    );
    assert_eq!(rows3.len(), rows2.len());
    assert_eq!(rows3, rows2, "the same run, bit for bit");
    assert!(rows3.last().unwrap()[1] != 1.0, "the arm moved");
}

#[test]
fn fmi3_refusals_seen_through_the_fmi_crate() {
    // (The crate's FMI 3.0 instances have no FMU-state calls in 0.8; tests/fmi3/test_archives.py
    // and the C master test them.)
    let p = Fmu3::load("PumaPlant");
    let mut b = p
        .import
        .instantiate_cs("b", false, false, false, false, &[])
        .unwrap();
    Common::enter_initialization_mode(&mut b, None, 0.0, None).unwrap();
    assert_eq!(
        b.set_float64(&[p.vr("payload")], &[-1.0]),
        Err(Fmi3Error::Error)
    );
    let mut c = p
        .import
        .instantiate_cs("c", false, false, false, false, &[])
        .unwrap();
    Common::enter_initialization_mode(&mut c, None, 0.0, None).unwrap();
    assert_eq!(
        c.set_float64(&[p.vr("q0")], &[1.0; 5]),
        Err(Fmi3Error::Error),
        "6 values belong to q0"
    );
    let mut d = p
        .import
        .instantiate_cs("d", false, false, false, false, &[])
        .unwrap();
    assert_eq!(
        Common::exit_initialization_mode(&mut d),
        Err(Fmi3Error::Error),
        "not in initialization mode"
    );
    let mut e = p
        .import
        .instantiate_cs("e", false, false, false, false, &[])
        .unwrap();
    Common::enter_initialization_mode(&mut e, None, 0.0, Some(1.0)).unwrap();
    Common::exit_initialization_mode(&mut e).unwrap();
    let (mut ev, mut term, mut early, mut last) = (false, false, false, 0.0);
    assert_eq!(
        e.do_step(0.0, 2.0, true, &mut ev, &mut term, &mut early, &mut last),
        Err(Fmi3Error::Error),
        "past stopTime"
    );
}
