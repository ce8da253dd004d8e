//! What a model provides: its identity, its variable table and its physics.

use crate::logger::Logger;
use crate::snapshot::{Reader, Writer};
use crate::store::Store;
use crate::variables::{Group, GroupId};

/// Static description of an FMU.
#[derive(Debug, Clone, Copy)]
pub struct ModelInfo {
    /// modelName and modelIdentifier (also the shared-library name).
    pub name: &'static str,
    /// The GUID (fmi2Instantiate rejects any other).
    pub guid: &'static str,
    /// One-line description.
    pub description: &'static str,
    /// Version string of the model.
    pub version: &'static str,
    /// Default experiment (start, stop, step), if any.
    pub default_experiment: Option<(f64, f64, f64)>,
    /// Extra log categories (name, description).
    pub log_categories: &'static [(&'static str, &'static str)],
    /// Model exchange: the model's continuous states and event indicators; `None`: a
    /// co-simulation FMU only.
    pub model_exchange: Option<ModelExchangeInfo>,
    /// Whether [`Model::directional_derivative`] is provided (`providesDirectionalDerivative`).
    pub directional_derivatives: bool,
}

/// What model exchange needs to know of a model.
#[derive(Debug, Clone, Copy)]
pub struct ModelExchangeInfo {
    /// Number of continuous states (the elements of the groups that have derivatives, in
    /// table order).
    pub states: usize,
    /// Number of event indicators.
    pub event_indicators: usize,
}

/// A terminal of the FMI 3.0 `terminalsAndIcons.xml`: variables a tool connects in one
/// gesture to the terminal of the same name of another FMU (matching rule `plug`: by member
/// name, every member present).
#[derive(Debug, Clone, Copy)]
pub struct Terminal {
    /// Terminal name.
    pub name: &'static str,
    /// What it is.
    pub description: &'static str,
    /// Its member variables; each one's member name is its variable name.
    pub members: &'static [GroupId],
}

/// The outcome of one event iteration (fmi2NewDiscreteStates), as fmi2EventInfo has it.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct EventInfo {
    /// Another iteration is needed at this time.
    pub new_discrete_states_needed: bool,
    /// The model asks to end the simulation.
    pub terminate_simulation: bool,
    /// The nominal values of the states changed.
    pub nominals_changed: bool,
    /// The values of the continuous states changed (the solver must re-read them).
    pub values_changed: bool,
    /// The next time event, if any.
    pub next_event_time: Option<f64>,
}

/// A co-simulation model: the only thing an FMU crate implements.
///
/// The layer owns the variable values ([`Store`]); the model reads parameters and inputs
/// from it and writes outputs into it. A step that returns an error must leave the model
/// unchanged (the layer keeps the time and the store).
pub trait Model: Clone + Sized + 'static {
    /// Identity of the FMU.
    const INFO: ModelInfo;
    /// FMI 3.0: the terminals of `terminalsAndIcons.xml` (none: no such file).
    const TERMINALS: &'static [Terminal] = &[];
    /// FMI 3.0: the description of the variable `event_indicators` that holds the event
    /// indicators of model exchange (FMI 3.0 refers to them by a variable).
    const EVENT_INDICATORS: &'static str =
        "Event indicators of model exchange: a sign change is a state event";
    /// The variable table.
    fn variables() -> &'static [Group];
    /// A model before any parameter is applied.
    fn new() -> Self;
    /// Validates the parameters and computes the outputs at the start time; called in
    /// initialization mode (when the master reads values after setting some) and at
    /// fmi2ExitInitializationMode. Errors name the offending parameter.
    fn prepare(&mut self, vars: &mut Store, log: &Logger, start_time: f64) -> Result<(), String>;
    /// Advances from t to t + h (h > 0, checked by the layer).
    fn do_step(&mut self, vars: &mut Store, log: &Logger, t: f64, h: f64) -> Result<(), String>;
    /// As [`Model::do_step`], but may end at the model's first state event inside the step
    /// (a stop contact): returns the time reached, t + h when no event came first. The FMI 3.0
    /// layer calls it when the importer allows an early return. The default takes the
    /// whole step.
    fn do_step_until_event(
        &mut self,
        vars: &mut Store,
        log: &Logger,
        t: f64,
        h: f64,
    ) -> Result<f64, String> {
        self.do_step(vars, log, t, h).map(|()| t + h)
    }
    /// fmi2Terminate (and fmi2FreeInstance of a running instance): flush, close.
    fn terminate(&mut self, _vars: &mut Store, _log: &Logger) {}
    /// Takes tunable parameters the master set while the model runs (between steps, after
    /// fmi2SetFMUstate …) into account at time t, all of them at once before the next step;
    /// an error refuses them (the layer then restores the values before them and fails the
    /// step).
    fn tune(&mut self, _vars: &mut Store, _log: &Logger, _t: f64) -> Result<(), String> {
        Err("this model has no tunable parameters".into())
    }
    /// Writes the dynamic state (everything `do_step` changes besides the store).
    fn save(&self, w: &mut Writer);
    /// Reads what [`Model::save`] wrote.
    fn load(&mut self, r: &mut Reader) -> Result<(), String>;

    // ---- Model exchange (and values computed on demand). The defaults are those of a
    // co-simulation-only model.

    /// Computes what depends on the current time, states and inputs: in model exchange the
    /// outputs, the derivatives and the event indicators; in co-simulation the locals
    /// `do_step` leaves to be computed when read (state derivatives). The layer calls it
    /// before values are read after any change.
    fn evaluate(&mut self, _vars: &mut Store, _t: f64) -> Result<(), String> {
        Ok(())
    }
    /// Co-simulation: computes the outputs marked [`crate::Group::on_demand`] from the model's
    /// current state, at time `t`. The layer calls it before such an output is read after a
    /// step, a tuning or a restored state (never more often), so that a master that reads
    /// none of them pays nothing for them. The values must be those an eager computation at
    /// every step would give.
    fn on_demand(&mut self, _vars: &mut Store, _log: &Logger, _t: f64) {}
    /// Enters model exchange at the end of initialization (after `prepare`).
    fn start_model_exchange(
        &mut self,
        _vars: &mut Store,
        _log: &Logger,
        _t: f64,
    ) -> Result<(), String> {
        Err("this model has no model-exchange interface".into())
    }
    /// The continuous states (length [`ModelExchangeInfo::states`]).
    fn states(&self, _x: &mut [f64]) {}
    /// Sets the continuous states (finite, of the right length: checked by the layer; a
    /// model without states is only ever given the empty vector).
    fn set_states(&mut self, _x: &[f64]) -> Result<(), String> {
        Ok(())
    }
    /// The state derivatives computed by the last [`Model::evaluate`].
    fn derivatives(&self, _dx: &mut [f64]) {}
    /// The event indicators computed by the last [`Model::evaluate`].
    fn event_indicators(&self, _z: &mut [f64]) {}
    /// Nominal magnitudes of the states.
    fn nominals(&self, n: &mut [f64]) {
        n.fill(1.0);
    }
    /// One event iteration at time t (fmi2NewDiscreteStates): time and state events.
    fn event_update(
        &mut self,
        _vars: &mut Store,
        _log: &Logger,
        _t: f64,
    ) -> Result<EventInfo, String> {
        Ok(EventInfo::default())
    }
    /// The integrator accepted a step ending at t (fmi2CompletedIntegratorStep): whether
    /// an event must be handled now.
    fn completed_step(&mut self, _vars: &mut Store, _log: &Logger, _t: f64) -> bool {
        false
    }
    /// fmi2GetDirectionalDerivative: `out` = ∂unknowns/∂knowns · `seed` at the current
    /// point; unknowns and knowns are scalar indices of the table (the FMI 2.0 value
    /// references; the FMI 3.0 layer expands its array variables into them). Errors name a
    /// variable it cannot differentiate.
    fn directional_derivative(
        &mut self,
        _vars: &mut Store,
        _t: f64,
        _unknowns: &[u32],
        _knowns: &[u32],
        _seed: &[f64],
        _out: &mut [f64],
    ) -> Result<(), String> {
        Err("this model provides no directional derivatives".into())
    }

    // ---- Co-simulation with events (FMI 3.0). The defaults are those of a model without
    // time events; the FMI 2.0 layer never calls these.

    /// The first time after `t` at which a co-simulation step should end for a time event of
    /// the model (a fault switching, a controller sample), if any: the FMI 3.0 layer ends a
    /// step there when the importer allows an early return, and raises eventHandlingNeeded
    /// at it in event mode.
    fn next_time_event(&self, _t: f64) -> Option<f64> {
        None
    }
    /// Whether the last co-simulation step changed a discrete state the importer should
    /// handle in event mode (a joint reaching or leaving its stop).
    fn step_event(&self) -> bool {
        false
    }
    /// Co-simulation with event mode (FMI 3.0 `eventModeUsed`), at the end of
    /// initialization: returns whether the model updates its discrete states in event mode
    /// ([`Model::event_update`], as in model exchange) instead of at the start of each step.
    fn start_co_simulation_events(
        &mut self,
        _vars: &mut Store,
        _log: &Logger,
        _t: f64,
    ) -> Result<bool, String> {
        Ok(false)
    }
}
