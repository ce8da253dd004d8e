// The model of the test fixture fmu/panic-toy, shared with fmu/fmi2/tests/abi.rs (which
// includes it and exports it into its own test binary to call the functions in-process).

use fmi2_export::{
    Dep, Group, Logger, Model, ModelInfo, Reader, Store, Variability, Writer, groups,
};

groups! {
    pub VARIABLES;
    U = Group::real_input("u", 1, &[0.0]);
    Y = Group::real_output("y", 1, Variability::Continuous).initial_deps(&[Dep::All(GAIN)]);
    GAIN = Group::real_parameter("gain", 1, &[2.0]).range(-10.0, 10.0);
}

/// y integrates gain·u; u = 13 makes the step panic, u < 0 makes it fail (fmi2Error).
#[derive(Debug, Clone, Default)]
pub struct PanicToy {
    y: f64,
}

impl Model for PanicToy {
    const INFO: ModelInfo = ModelInfo {
        name: "PanicToy",
        guid: "{fmi2-panic-toy}",
        description: "test fixture: a step that panics on u = 13 and fails on u < 0",
        version: "1",
        default_experiment: None,
        log_categories: &[],
        model_exchange: None,
        directional_derivatives: false,
    };
    fn variables() -> &'static [Group] {
        VARIABLES
    }
    fn new() -> Self {
        PanicToy::default()
    }
    fn prepare(&mut self, vars: &mut Store, _: &Logger, _: f64) -> Result<(), String> {
        self.y = 0.0;
        vars.real_mut(Y)[0] = 0.0;
        Ok(())
    }
    fn do_step(&mut self, vars: &mut Store, _: &Logger, _t: f64, h: f64) -> Result<(), String> {
        let u = vars.real1(U);
        if u == 13.0 {
            panic!("unlucky input u = {u}");
        }
        if u < 0.0 {
            return Err(format!("u = {u} must not be negative"));
        }
        self.y += vars.real1(GAIN) * u * h;
        vars.real_mut(Y)[0] = self.y;
        Ok(())
    }
    fn save(&self, w: &mut Writer) {
        w.f64(self.y);
    }
    fn load(&mut self, r: &mut Reader) -> Result<(), String> {
        self.y = r.f64()?;
        Ok(())
    }
}
