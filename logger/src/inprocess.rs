//! The closed loop of the two FMU models driven in-process through `fmi2_export::Instance`
//! (the same calls and schedule as the fmpy master, `pumaftc.masters.cosim`), for the benchmarks and tests.

use std::ffi::CString;

use fmi2_export::{Causality, Instance, Layout, Logger, Model, Status, VarType};
use puma_controller::PumaController;
use puma_plant::PumaPlant;

/// A parameter value.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// A Real.
    Real(f64),
    /// An Integer, or an enumeration item by name.
    Item(String),
    /// A String.
    Text(String),
}

/// A finished run: every output of both models at every communication point.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Run {
    /// Communication points.
    pub time: Vec<f64>,
    /// Plant outputs per point (Booleans as 0/1), in table order.
    pub plant: Vec<Vec<f64>>,
    /// Controller outputs per point.
    pub controller: Vec<Vec<f64>>,
}

fn ok(what: &str, s: Status) -> Result<(), String> {
    match s {
        Status::Ok | Status::Warning => Ok(()),
        s => Err(format!("{what}: fmi2{s:?}")),
    }
}

fn find(layout: &Layout, name: &str) -> Result<(u32, VarType), String> {
    for (i, g) in layout.groups().iter().enumerate() {
        for k in 0..g.len {
            if g.element_name(k) == name {
                return Ok((layout.first_vr(fmi2_export::GroupId(i)) + k as u32, g.ty));
            }
        }
    }
    Err(format!("no variable {name}"))
}

fn set<M: Model>(inst: &mut Instance<M>, name: &str, v: &Value) -> Result<(), String> {
    let (vr, ty) = find(inst.layout(), name)?;
    let st = match (v, ty) {
        (Value::Real(x), VarType::Real) => inst.set_real(&[vr], &[*x]),
        (Value::Real(x), _) => inst.set_integer(&[vr], &[*x as i32]),
        (Value::Item(s), VarType::Enumeration(e)) => {
            let code = e.value_of(s).ok_or(format!("{name}: no item {s}"))?;
            inst.set_integer(&[vr], &[code])
        }
        (Value::Item(s), _) => inst.set_integer(&[vr], &[s.parse().map_err(|_| s.clone())?]),
        (Value::Text(s), _) => inst.set_string(
            &[vr],
            &[Some(CString::new(s.as_str()).map_err(|e| e.to_string())?)],
        ),
    };
    ok(&format!("setting {name}"), st)
}

fn outputs<M: Model>(inst: &Instance<M>) -> (Vec<u32>, Vec<u32>) {
    let l = inst.layout();
    let (mut reals, mut bools) = (Vec::new(), Vec::new());
    for (i, g) in l.groups().iter().enumerate() {
        if g.causality != Causality::Output {
            continue;
        }
        let first = l.first_vr(fmi2_export::GroupId(i));
        let vrs = (0..g.len as u32).map(|k| first + k);
        match g.ty {
            VarType::Real => reals.extend(vrs),
            VarType::Boolean => bools.extend(vrs),
            _ => {}
        }
    }
    (reals, bools)
}

fn read<M: Model>(inst: &mut Instance<M>, vrs: &(Vec<u32>, Vec<u32>), row: &mut Vec<f64>) {
    row.clear();
    let mut r = vec![0.0; vrs.0.len()];
    let mut b = vec![0; vrs.1.len()];
    inst.get_real(&vrs.0, &mut r);
    inst.get_boolean(&vrs.1, &mut b);
    row.extend(r);
    row.extend(b.iter().map(|&x| x as f64));
}

/// Runs plant and controller from 0 to `t_end` with step `h`; `telemetry` (if any) is set
/// as both models' `telemetry` parameter; `record` keeps every output row.
pub fn closed_loop(
    t_end: f64,
    h: f64,
    plant_params: &[(&str, Value)],
    controller_params: &[(&str, Value)],
    telemetry: Option<&str>,
    record: bool,
) -> Result<Run, String> {
    let mut plant: Instance<PumaPlant> = Instance::new(Logger::new(
        None,
        core::ptr::null_mut(),
        "plant",
        false,
        &[],
    ));
    let mut ctrl: Instance<PumaController> = Instance::new(Logger::new(
        None,
        core::ptr::null_mut(),
        "controller",
        false,
        &[],
    ));
    ok("plant setup", plant.setup_experiment(0.0, Some(t_end)))?;
    ok("controller setup", ctrl.setup_experiment(0.0, Some(t_end)))?;
    ok("plant init", plant.enter_initialization())?;
    ok("controller init", ctrl.enter_initialization())?;
    for (n, v) in plant_params {
        set(&mut plant, n, v)?;
    }
    for (n, v) in controller_params {
        set(&mut ctrl, n, v)?;
    }
    if let Some(t) = telemetry {
        set(&mut plant, "telemetry", &Value::Text(t.into()))?;
        set(&mut ctrl, "telemetry", &Value::Text(t.into()))?;
    }
    let state: Vec<u32> = ["q", "qd"]
        .iter()
        .flat_map(|b| (1..=6).map(move |k| format!("{b}[{k}]")))
        .map(|n| find(plant.layout(), &n).map(|x| x.0))
        .collect::<Result<_, _>>()?;
    let c_in: Vec<u32> = ["q", "qd"]
        .iter()
        .flat_map(|b| (1..=6).map(move |k| format!("{b}[{k}]")))
        .map(|n| find(ctrl.layout(), &n).map(|x| x.0))
        .collect::<Result<_, _>>()?;
    let tau_c: Vec<u32> = (1..=6)
        .map(|k| find(ctrl.layout(), &format!("tau[{k}]")).map(|x| x.0))
        .collect::<Result<_, _>>()?;
    let tau_p: Vec<u32> = (1..=6)
        .map(|k| find(plant.layout(), &format!("tau[{k}]")).map(|x| x.0))
        .collect::<Result<_, _>>()?;
    let mut x = [0.0; 12];
    let mut tau = [0.0; 6];
    ok("plant get", plant.get_real(&state, &mut x))?;
    ok("controller set", ctrl.set_real(&c_in, &x))?;
    ok("plant exit init", plant.exit_initialization())?;
    ok("controller exit init", ctrl.exit_initialization())?;
    let (po, co) = (outputs(&plant), outputs(&ctrl));
    let n = (t_end / h).round() as usize;
    let mut run = Run::default();
    let mut row = Vec::new();
    for k in 0..=n {
        let t = k as f64 * h;
        plant.get_real(&state, &mut x);
        ctrl.set_real(&c_in, &x);
        ctrl.get_real(&tau_c, &mut tau);
        plant.set_real(&tau_p, &tau);
        if record {
            run.time.push(t);
            read(&mut plant, &po, &mut row);
            run.plant.push(row.clone());
            read(&mut ctrl, &co, &mut row);
            run.controller.push(row.clone());
        }
        if k == n {
            break;
        }
        ok("plant step", plant.do_step(t, h))?;
        ok("controller step", ctrl.do_step(t, h))?;
    }
    ok("plant terminate", plant.terminate())?;
    ok("controller terminate", ctrl.terminate())?;
    Ok(run)
}

/// Parameters of one model by name.
pub type Params = Vec<(&'static str, Value)>;

/// The paper run: fault case 1 (constant 40 N.m on joint 2 from 1.5 s to 2.5 s), the tuned
/// hybrid controller, 6 s at 1 ms.
pub fn paper_params() -> (Params, Params) {
    (
        vec![("fault.kind", Value::Item("constant".into()))],
        vec![("mode", Value::Item("hybrid".into()))],
    )
}
