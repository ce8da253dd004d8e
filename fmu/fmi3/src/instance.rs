//! One FMI 3.0 instance: the state machines of model exchange and of co-simulation (with
//! event mode and early return) around the [`Core`] it shares with FMI 2.0.
//!
//! Every operation checks that the standard allows it in the current state. Any fmi3Error —
//! a call in a state that does not allow it, a refused value, a failing step — moves the
//! instance to Terminated, as FMI 3.0 section 2.3 prescribes: the values stay readable,
//! fmi3Reset and fmi3SetFMUState recover.

use std::ffi::CString;

use fmi2_export::common::not_settable;
use fmi2_export::variables::Phase;
use fmi2_export::{
    Core, EventInfo, Interface, Layout, Logger, MeVector, Model, Reads, Snapshot, Status, Store,
};

use crate::dependencies::{self, Dependency};
use crate::view::{Ty, Var, View, group_ty};

/// The states of FMI 3.0 (sections 2.3, 3.2 and 4.2) this layer's instances can be in: the
/// FMUs have no structural parameters, clocks or intermediate update, and fmi3DoStep never
/// returns fmi3Discard, so Configuration, Reconfiguration, ClockActivation,
/// IntermediateUpdate and StepDiscarded Mode are never entered.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum State {
    /// After fmi3Instantiate… or fmi3Reset.
    Instantiated,
    /// Between fmi3EnterInitializationMode and fmi3ExitInitializationMode.
    InitializationMode,
    /// Discrete states are updated (model exchange; co-simulation with eventModeUsed).
    EventMode,
    /// Model exchange: the importer integrates the continuous states.
    ContinuousTimeMode,
    /// Co-simulation: ready for fmi3DoStep.
    StepMode,
    /// After fmi3Terminate or an fmi3Error.
    Terminated,
    /// After an fmi3Fatal (only fmi3FreeInstance is allowed).
    Fatal,
}

impl State {
    /// The standard's name.
    pub fn name(self) -> &'static str {
        match self {
            Instantiated => "Instantiated",
            InitializationMode => "InitializationMode",
            EventMode => "EventMode",
            ContinuousTimeMode => "ContinuousTimeMode",
            StepMode => "StepMode",
            Terminated => "Terminated",
            Fatal => "Fatal",
        }
    }
    fn code(self) -> u8 {
        self as u8
    }
    fn from_code(b: u8) -> Option<State> {
        Some(match b {
            0 => Instantiated,
            1 => InitializationMode,
            2 => EventMode,
            3 => ContinuousTimeMode,
            4 => StepMode,
            5 => Terminated,
            6 => Fatal,
            _ => return None,
        })
    }
    /// Whether the model runs (initialized, not terminated).
    fn running(self) -> bool {
        matches!(self, EventMode | ContinuousTimeMode | StepMode)
    }
}

use State::*;

/// Which states allow a call, and for which interface it exists.
#[derive(Debug, Clone, Copy)]
pub struct Allowed {
    /// The states in which the call is allowed.
    pub states: &'static [State],
    /// The interface the call belongs to (None: common).
    pub interface: Option<Interface>,
    /// Why no reachable state allows it (a mode these FMUs never enter).
    pub never: &'static str,
}

impl Allowed {
    const fn both(states: &'static [State]) -> Allowed {
        Allowed {
            states,
            interface: None,
            never: "",
        }
    }
    const fn cs(states: &'static [State]) -> Allowed {
        Allowed {
            states,
            interface: Some(Interface::CoSimulation),
            never: "",
        }
    }
    const fn me(states: &'static [State]) -> Allowed {
        Allowed {
            states,
            interface: Some(Interface::ModelExchange),
            never: "",
        }
    }
}

// The state tables of FMI 3.0.2 (section 2.3 for the common states, 3.2 model exchange, 4.2
// co-simulation), restricted to the states above. Where the functions of one interface are
// named, an instance of the other refuses them whatever its state.

const ALL: &[State] = &[
    Instantiated,
    InitializationMode,
    EventMode,
    ContinuousTimeMode,
    StepMode,
    Terminated,
];
/// fmi3SetDebugLogging, fmi3Reset and the FMU-state functions: the super state "FMU State
/// Settable", every state but Fatal.
pub const ANY: Allowed = Allowed::both(ALL);
/// fmi3Get{Type}: the start values in Instantiated (table of section 2.3.2), then every
/// state but the configuration modes.
pub const GET: Allowed = Allowed::both(ALL);
/// fmi3SetFloat64/32: not in Terminated; in ContinuousTimeMode only continuous inputs.
pub const SET_FLOAT: Allowed = Allowed::both(&[
    Instantiated,
    InitializationMode,
    EventMode,
    ContinuousTimeMode,
    StepMode,
]);
/// The other fmi3Set{Type}: no continuous variables of these types, so not in
/// ContinuousTimeMode.
pub const SET: Allowed = Allowed::both(&[Instantiated, InitializationMode, EventMode, StepMode]);
/// fmi3GetNumberOfVariableDependencies, fmi3GetVariableDependencies.
pub const DEPENDENCIES: Allowed = Allowed::both(ALL);
/// fmi3EnterConfigurationMode of model exchange (to ReconfigurationMode from EventMode).
pub const ENTER_CONFIGURATION_ME: Allowed = Allowed::both(&[Instantiated, EventMode]);
/// fmi3EnterConfigurationMode of co-simulation (to ReconfigurationMode from StepMode).
pub const ENTER_CONFIGURATION_CS: Allowed = Allowed::both(&[Instantiated, StepMode]);
/// fmi3ExitConfigurationMode.
pub const EXIT_CONFIGURATION: Allowed = Allowed {
    states: &[],
    interface: None,
    never: "only in ConfigurationMode or ReconfigurationMode, which this FMU never enters: it has no structural parameters",
};
/// fmi3EnterInitializationMode.
pub const ENTER_INITIALIZATION: Allowed = Allowed::both(&[Instantiated]);
/// fmi3ExitInitializationMode.
pub const EXIT_INITIALIZATION: Allowed = Allowed::both(&[InitializationMode]);
/// fmi3EnterEventMode: from ContinuousTimeMode (model exchange) or StepMode (co-simulation
/// with eventModeUsed).
pub const ENTER_EVENT_MODE: Allowed = Allowed::both(&[ContinuousTimeMode, StepMode]);
/// fmi3Terminate: the super state Initialized.
pub const TERMINATE: Allowed = Allowed::both(&[EventMode, ContinuousTimeMode, StepMode]);
/// fmi3UpdateDiscreteStates, fmi3EvaluateDiscreteStates.
pub const EVENT: Allowed = Allowed::both(&[EventMode]);
/// fmi3GetDirectionalDerivative, fmi3GetAdjointDerivative.
pub const DERIVATIVES: Allowed = Allowed::both(&[
    InitializationMode,
    EventMode,
    ContinuousTimeMode,
    StepMode,
    Terminated,
]);
/// fmi3GetClock, fmi3SetClock.
pub const CLOCK: Allowed = Allowed::both(&[EventMode]);
/// fmi3GetIntervalDecimal/Fraction.
pub const GET_INTERVAL: Allowed = Allowed::both(&[InitializationMode, EventMode]);
/// fmi3GetShift…, fmi3SetInterval…, fmi3SetShift….
pub const CLOCK_SETUP: Allowed = Allowed::both(&[InitializationMode]);
/// fmi3EnterContinuousTimeMode.
pub const ENTER_CONTINUOUS_TIME_MODE: Allowed = Allowed::me(&[EventMode]);
/// fmi3CompletedIntegratorStep, fmi3SetTime, fmi3SetContinuousStates.
pub const CONTINUOUS: Allowed = Allowed::me(&[ContinuousTimeMode]);
/// fmi3GetContinuousStates, fmi3GetContinuousStateDerivatives, fmi3GetEventIndicators,
/// fmi3GetNominalsOfContinuousStates.
pub const ME_GET: Allowed = Allowed::me(&[
    InitializationMode,
    EventMode,
    ContinuousTimeMode,
    Terminated,
]);
/// fmi3GetNumberOfContinuousStates, fmi3GetNumberOfEventIndicators.
pub const ME_NUMBER: Allowed = Allowed::me(&[Instantiated, EventMode]);
/// fmi3EnterStepMode.
pub const ENTER_STEP_MODE: Allowed = Allowed::cs(&[EventMode]);
/// fmi3DoStep.
pub const DO_STEP: Allowed = Allowed::cs(&[StepMode]);
/// fmi3GetOutputDerivatives (StepDiscarded, IntermediateUpdateMode never occur).
pub const OUTPUT_DERIVATIVES: Allowed = Allowed::cs(&[StepMode, Terminated]);
/// fmi3ActivateModelPartition (scheduled execution: never instantiated).
pub const ACTIVATE_MODEL_PARTITION: Allowed = Allowed {
    states: &[],
    interface: Some(Interface::ScheduledExecution),
    never: "",
};

/// The magic of FMI 3.0 FMU states ("FMI3STAT").
pub const SNAPSHOT_MAGIC: u64 = 0x464d_4933_5354_4154;

// The bits of a snapshot's state byte besides the state.
const ME_BIT: u8 = 0x10;
const ERRORED_BIT: u8 = 0x20;
const MODEL_EVENTS_BIT: u8 = 0x40;

/// What fmi3DoStep reports.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepResult {
    /// The importer must enter event mode (an event at `last_successful_time`).
    pub event_handling_needed: bool,
    /// The step ended before the requested time (at a time event of the model).
    pub early_return: bool,
    /// The time reached.
    pub last_successful_time: f64,
}

/// How an instance was created (fmi3InstantiateCoSimulation's flags).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct CoSimulationFlags {
    /// eventModeUsed: the importer handles events in event mode.
    pub event_mode_used: bool,
    /// earlyReturnAllowed: fmi3DoStep may end before the requested time.
    pub early_return_allowed: bool,
}

/// An FMI 3.0 instance of model `M`.
pub struct Instance<M: Model> {
    core: Core<M>,
    view: View,
    state: State,
    flags: CoSimulationFlags,
    /// Co-simulation in event mode: the model updates its discrete states there.
    model_events: bool,
    /// An fmi3Error brought the instance to Terminated (values stay as they were).
    errored: bool,
    /// The model's terminate ran (fmi3Terminate, or fmi3FreeInstance of a running model).
    finished: bool,
}

impl<M: Model> Instance<M> {
    /// A new instance in state Instantiated.
    pub fn new(log: Logger, interface: Interface, flags: CoSimulationFlags) -> Instance<M> {
        Instance {
            core: Core::new(log, interface),
            view: View::of::<M>(),
            state: Instantiated,
            flags,
            model_events: false,
            errored: false,
            finished: false,
        }
    }

    /// The master's logger.
    pub fn log(&self) -> &Logger {
        &self.core.log
    }
    /// The interface it was instantiated for.
    pub fn interface(&self) -> Interface {
        self.core.interface()
    }
    /// Current state.
    pub fn state(&self) -> State {
        self.state
    }
    /// Current time.
    pub fn time(&self) -> f64 {
        self.core.time()
    }
    /// The values (read-only).
    pub fn store(&self) -> &Store {
        self.core.store()
    }
    /// The table's layout (scalar indices).
    pub fn layout(&self) -> &Layout {
        self.core.layout()
    }
    /// The FMI 3.0 view of the variables.
    pub fn view(&self) -> &View {
        &self.view
    }

    /// Checks the state for `call`; logs and fails (to Terminated) otherwise.
    pub fn check(&mut self, call: &str, allowed: Allowed) -> Result<(), Status> {
        if let Some(interface) = allowed.interface
            && interface != self.interface()
        {
            return Err(self.fail(&format!(
                "{call} is a {} function; this instance was instantiated for {}",
                interface.name(),
                self.interface().name(),
            )));
        }
        if allowed.states.contains(&self.state) {
            return Ok(());
        }
        let allowed_in = if allowed.states.is_empty() {
            allowed.never.to_string()
        } else {
            let names: Vec<_> = allowed.states.iter().map(|s| s.name()).collect();
            format!("allowed in: {}", names.join(", "))
        };
        let message = format!(
            "{call} is not allowed in state {} ({allowed_in})",
            self.state.name()
        );
        Err(self.fail(&message))
    }

    /// Logs an error and moves to Terminated (FMI 3.0: any fmi3Error does).
    pub fn fail(&mut self, message: &str) -> Status {
        self.core.log.error(message);
        if self.state != Fatal {
            self.state = Terminated;
            self.errored = true;
        }
        Status::Error
    }

    /// Marks the instance fatally broken (a panic was caught).
    pub fn fatal(&mut self, message: &str) -> Status {
        self.core
            .log
            .log(fmi2_export::Level::Fatal, "logStatusError", message);
        self.state = Fatal;
        Status::Fatal
    }

    fn trace(&self, text: impl FnOnce() -> String) {
        if self.core.log.wants("logFmiCall") {
            self.core
                .log
                .log(fmi2_export::Level::Info, "logFmiCall", &text());
        }
    }

    fn done(&mut self, r: Result<(), String>) -> Status {
        match r {
            Ok(()) => Status::Ok,
            Err(e) => self.fail(&e),
        }
    }

    fn initializing(&self) -> bool {
        self.state == InitializationMode
    }

    fn phase(&self) -> Phase {
        match self.state {
            Instantiated => Phase::BeforeInitialization,
            InitializationMode => Phase::Initialization,
            _ => Phase::Simulation,
        }
    }

    // ---- Common functions

    /// fmi3SetDebugLogging.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[String]) -> Status {
        let call = "fmi3SetDebugLogging";
        if let Err(s) = self.check(call, ANY) {
            return s;
        }
        match self.core.log.configure(on, categories) {
            Ok(()) => Status::Ok,
            Err(e) => self.fail(&format!("{call}: {e}")),
        }
    }

    /// fmi3EnterInitializationMode (with the experiment's start and stop time).
    pub fn enter_initialization(&mut self, start: f64, stop: Option<f64>) -> Status {
        let call = "fmi3EnterInitializationMode";
        if let Err(s) = self.check(call, ENTER_INITIALIZATION) {
            return s;
        }
        self.trace(|| format!("{call}(startTime={start}, stopTime={stop:?})"));
        if let Err(e) = self.core.set_experiment(call, start, stop) {
            return self.fail(&e);
        }
        self.state = InitializationMode;
        self.core.invalidate(true);
        Status::Ok
    }

    /// fmi3ExitInitializationMode: validates the parameters (the model's `prepare`); model
    /// exchange and co-simulation with eventModeUsed go on in EventMode, co-simulation
    /// without it in StepMode.
    pub fn exit_initialization(&mut self) -> Status {
        let call = "fmi3ExitInitializationMode";
        if let Err(s) = self.check(call, EXIT_INITIALIZATION) {
            return s;
        }
        self.trace(|| format!("{call}()"));
        if let Err(e) = self.core.exit_initialization(call) {
            return self.fail(&e);
        }
        self.state = match self.interface() {
            Interface::CoSimulation if !self.flags.event_mode_used => StepMode,
            Interface::CoSimulation => {
                let t = self.core.time();
                let (model, store, log) = self.core.parts();
                match model.start_co_simulation_events(store, log, t) {
                    Ok(events) => self.model_events = events,
                    Err(e) => return self.fail(&format!("{call}: {e}")),
                }
                EventMode
            }
            _ => EventMode,
        };
        Status::Ok
    }

    /// fmi3EnterEventMode.
    pub fn enter_event_mode(&mut self) -> Status {
        let call = "fmi3EnterEventMode";
        if let Err(s) = self.check(call, ENTER_EVENT_MODE) {
            return s;
        }
        if self.interface() == Interface::CoSimulation && !self.flags.event_mode_used {
            return self.fail(&format!(
                "{call}: this co-simulation instance was instantiated with eventModeUsed = false"
            ));
        }
        self.trace(|| format!("{call}() at t = {}", self.time()));
        self.core.enter_event_mode();
        self.state = EventMode;
        Status::Ok
    }

    /// fmi3Terminate.
    pub fn terminate(&mut self) -> Status {
        let call = "fmi3Terminate";
        if let Err(s) = self.check(call, TERMINATE) {
            return s;
        }
        self.trace(|| format!("{call}()"));
        self.finish();
        self.state = Terminated;
        Status::Ok
    }

    fn finish(&mut self) {
        if !self.finished {
            self.core.terminate();
            self.finished = true;
        }
    }

    /// Called by fmi3FreeInstance: lets a model that ran flush.
    pub fn free(&mut self) {
        if self.state.running() || self.state == InitializationMode || self.errored {
            self.finish();
        }
    }

    /// fmi3Reset: back to Instantiated with start values.
    pub fn reset(&mut self) -> Status {
        let call = "fmi3Reset";
        if let Err(s) = self.check(call, ANY) {
            return s;
        }
        self.trace(|| format!("{call}()"));
        self.free();
        self.core.reset();
        self.state = Instantiated;
        self.model_events = false;
        self.errored = false;
        self.finished = false;
        Status::Ok
    }

    /// fmi3EnterConfigurationMode: these FMUs have no structural parameters.
    pub fn enter_configuration_mode(&mut self) -> Status {
        let call = "fmi3EnterConfigurationMode";
        let allowed = match self.interface() {
            Interface::ModelExchange => ENTER_CONFIGURATION_ME,
            _ => ENTER_CONFIGURATION_CS,
        };
        if let Err(s) = self.check(call, allowed) {
            return s;
        }
        self.fail(&format!(
            "{call}: {} has no structural parameters, so there is nothing to configure (the standard forbids the call)",
            M::INFO.name
        ))
    }

    /// A function this FMU does not provide: the state check, then fmi3Error with `why`.
    pub fn unsupported(&mut self, call: &str, allowed: Allowed, why: &str) -> Status {
        match self.check(call, allowed) {
            Err(s) => s,
            Ok(()) => self.fail(&format!("{call}: {why}")),
        }
    }

    // ---- Values

    /// The variables of `vrs`, each of type `ty`, and the number of values they hold.
    fn typed(&mut self, call: &str, ty: Ty, vrs: &[u32]) -> Result<usize, Status> {
        let mut n = 0;
        for &vr in vrs {
            let Some(v) = self.view.var(vr) else {
                return Err(self.fail(&format!("{call}: unknown value reference {vr}")));
            };
            let have = self.view.ty(v);
            if have != ty {
                let name = self.view.name(v);
                let kind = match v {
                    Var::Group(g) => group_ty(&self.view.groups()[g.0]).1,
                    _ => have.name(),
                };
                let article = if kind.starts_with(['A', 'E', 'I', 'O', 'U']) {
                    "an"
                } else {
                    "a"
                };
                return Err(self.fail(&format!(
                    "{call}: {name} (value reference {vr}) is {article} {kind} variable"
                )));
            }
            n += self.view.len(v);
        }
        Ok(n)
    }

    fn check_count(
        &mut self,
        call: &str,
        vrs: &[u32],
        want: usize,
        got: usize,
    ) -> Result<(), Status> {
        if want == got {
            Ok(())
        } else {
            Err(self.fail(&format!(
                "{call}: the {} value references hold {want} values, the call passes nValues = {got}",
                vrs.len()
            )))
        }
    }

    /// The common path of the getters: state and types checked, nValues the variables'
    /// total, values computed on demand refreshed, then `read` writes the values of each
    /// variable at its offset in `out`.
    fn get_values<T>(
        &mut self,
        call: &str,
        ty: Ty,
        vrs: &[u32],
        out: &mut [T],
        read: impl Fn(&Self, Var, &mut [T]),
    ) -> Status {
        if let Err(s) = self.check(call, GET) {
            return s;
        }
        let n = match self.typed(call, ty, vrs) {
            Ok(n) => n,
            Err(s) => return s,
        };
        if let Err(s) = self.check_count(call, vrs, n, out.len()) {
            return s;
        }
        // In Instantiated the values are the start values; after an error, the last ones.
        if self.state != Instantiated && !self.errored {
            let mut reads = Reads::default();
            for &vr in vrs {
                match self.view.var(vr) {
                    Some(Var::EventIndicators) => reads.lazy = true,
                    Some(Var::Group(g)) => {
                        let g = &self.view.groups()[g.0];
                        reads.lazy |= g.derivative_of.is_some();
                        reads.on_demand |= g.on_demand;
                    }
                    _ => {}
                }
            }
            let initializing = self.initializing();
            if let Err(e) = self.core.refresh(call, initializing, reads) {
                return self.fail(&e);
            }
        }
        let mut at = 0;
        for &vr in vrs {
            let v = self.view.var(vr).expect("checked");
            let len = self.view.len(v);
            read(self, v, &mut out[at..at + len]);
            at += len;
        }
        Status::Ok
    }

    /// The offset of a group's values in its typed array.
    fn offset(&self, v: Var) -> usize {
        match v {
            Var::Group(g) => self.layout().group_offset(g),
            _ => unreachable!("only groups are stored"),
        }
    }

    /// fmi3GetFloat64: Real groups, `time`, `event_indicators`.
    pub fn get_float64(&mut self, vrs: &[u32], out: &mut [f64]) -> Status {
        self.get_values(
            "fmi3GetFloat64",
            Ty::Float64,
            vrs,
            out,
            |i, v, out| match v {
                Var::Time => out[0] = i.core.time(),
                Var::EventIndicators => i.core.model().event_indicators(out),
                Var::Group(_) => {
                    let o = i.offset(v);
                    for (k, x) in out.iter_mut().enumerate() {
                        *x = i.store().real_at(o + k);
                    }
                }
            },
        )
    }
    /// fmi3GetInt32: Integer groups.
    pub fn get_int32(&mut self, vrs: &[u32], out: &mut [i32]) -> Status {
        self.get_values("fmi3GetInt32", Ty::Int32, vrs, out, |i, v, out| {
            let o = i.offset(v);
            for (k, x) in out.iter_mut().enumerate() {
                *x = i.store().integer_at(o + k);
            }
        })
    }
    /// fmi3GetInt64: Enumeration groups.
    pub fn get_int64(&mut self, vrs: &[u32], out: &mut [i64]) -> Status {
        self.get_values("fmi3GetInt64", Ty::Int64, vrs, out, |i, v, out| {
            let o = i.offset(v);
            for (k, x) in out.iter_mut().enumerate() {
                *x = i.store().integer_at(o + k) as i64;
            }
        })
    }
    /// fmi3GetBoolean (as bytes 0 and 1).
    pub fn get_boolean(&mut self, vrs: &[u32], out: &mut [u8]) -> Status {
        self.get_values("fmi3GetBoolean", Ty::Boolean, vrs, out, |i, v, out| {
            let o = i.offset(v);
            for (k, x) in out.iter_mut().enumerate() {
                *x = i.store().boolean_at(o + k) as u8;
            }
        })
    }
    /// fmi3GetString: pointers stay valid until the next call on this instance.
    pub fn get_string(&mut self, vrs: &[u32], out: &mut [*const core::ffi::c_char]) -> Status {
        self.get_values("fmi3GetString", Ty::String, vrs, out, |i, v, out| {
            let o = i.offset(v);
            for (k, x) in out.iter_mut().enumerate() {
                *x = i.store().string_at(o + k).as_ptr();
            }
        })
    }
    /// A getter of a type no variable of these FMUs has (Float32, Int8 … Binary): a value
    /// reference of another type is refused naming it; none at all is a valid empty call.
    pub fn get_none(&mut self, call: &str, ty: Ty, vrs: &[u32], n_values: usize) -> Status {
        if let Err(s) = self.check(call, GET) {
            return s;
        }
        self.no_values(call, ty, vrs, n_values)
    }

    fn no_values(&mut self, call: &str, ty: Ty, vrs: &[u32], n_values: usize) -> Status {
        match self.typed(call, ty, vrs) {
            Ok(n) => match self.check_count(call, vrs, n, n_values) {
                Ok(()) => Status::Ok,
                Err(s) => s,
            },
            Err(s) => s,
        }
    }

    /// The common path of the setters: state, types, settability and nValues checked, then
    /// every value checked (`check`, with its scalar index) before any is stored (`store`),
    /// so a refused call changes nothing.
    #[allow(clippy::too_many_arguments)]
    fn set_values<T>(
        &mut self,
        call: &str,
        allowed: Allowed,
        ty: Ty,
        vrs: &[u32],
        values: &[T],
        check: impl Fn(&Core<M>, u32, &T) -> Result<(), String>,
        store: impl Fn(&mut Core<M>, usize, &T),
    ) -> Status {
        if let Err(s) = self.check(call, allowed) {
            return s;
        }
        let n = match self.typed(call, ty, vrs) {
            Ok(n) => n,
            Err(s) => return s,
        };
        if let Err(s) = self.check_count(call, vrs, n, values.len()) {
            return s;
        }
        let phase = self.phase();
        let mut tuning = false;
        let mut at = 0;
        for &vr in vrs {
            let v = self.view.var(vr).expect("checked");
            let g = match v {
                Var::Group(g) => g,
                _ => {
                    let name = self.view.name(v);
                    return self.fail(&format!(
                        "{call}: {name} (value reference {vr}) is computed by the FMU; it cannot be set"
                    ));
                }
            };
            let group = self.view.groups()[g.0];
            if !group.settable(phase) {
                let name = self.view.name(v);
                return self.fail(&not_settable(call, &name, &group, self.state.name()));
            }
            tuning |= Core::<M>::tunes(&group, phase);
            let first = self.layout().first_vr(g);
            for k in 0..group.len {
                if let Err(e) = check(&self.core, first + k as u32, &values[at + k]) {
                    return self.fail(&e);
                }
            }
            at += group.len;
        }
        // A tunable parameter set while the model runs reaches the model at the next step
        // or read (`Model::tune`); if it refuses, the values before come back.
        if tuning {
            self.core.stage_tuning();
        }
        let mut at = 0;
        for &vr in vrs {
            let v = self.view.var(vr).expect("checked");
            let o = self.offset(v);
            for k in 0..self.view.len(v) {
                store(&mut self.core, o + k, &values[at + k]);
            }
            at += self.view.len(v);
        }
        let initializing = matches!(self.state, Instantiated | InitializationMode);
        self.core.invalidate(initializing);
        Status::Ok
    }

    /// fmi3SetFloat64.
    pub fn set_float64(&mut self, vrs: &[u32], values: &[f64]) -> Status {
        let call = "fmi3SetFloat64";
        self.set_values(
            call,
            SET_FLOAT,
            Ty::Float64,
            vrs,
            values,
            |c, s, v| c.check_value(call, s, *v),
            |c, i, v| c.store_real(i, *v),
        )
    }
    /// fmi3SetInt32.
    pub fn set_int32(&mut self, vrs: &[u32], values: &[i32]) -> Status {
        let call = "fmi3SetInt32";
        self.set_values(
            call,
            SET,
            Ty::Int32,
            vrs,
            values,
            |c, s, v| c.check_value(call, s, *v as f64),
            |c, i, v| c.store_integer(i, *v),
        )
    }
    /// fmi3SetInt64: Enumeration values (items 1 …).
    pub fn set_int64(&mut self, vrs: &[u32], values: &[i64]) -> Status {
        let call = "fmi3SetInt64";
        self.set_values(
            call,
            SET,
            Ty::Int64,
            vrs,
            values,
            |c, s, v| c.check_value(call, s, *v as f64),
            |c, i, v| c.store_integer(i, *v as i32),
        )
    }
    /// fmi3SetBoolean (any nonzero byte is true).
    pub fn set_boolean(&mut self, vrs: &[u32], values: &[u8]) -> Status {
        self.set_values(
            "fmi3SetBoolean",
            SET,
            Ty::Boolean,
            vrs,
            values,
            |_, _, _| Ok(()),
            |c, i, v| c.store_boolean(i, *v != 0),
        )
    }
    /// fmi3SetString (a NULL string is refused).
    pub fn set_string(&mut self, vrs: &[u32], values: &[Option<CString>]) -> Status {
        let call = "fmi3SetString";
        self.set_values(
            call,
            SET,
            Ty::String,
            vrs,
            values,
            |c, s, v| match v {
                Some(_) => Ok(()),
                None => Err(format!(
                    "{call}: {} = NULL rejected; the value is unchanged",
                    c.layout().name(s)
                )),
            },
            |c, i, v| c.store_string(i, v.clone().expect("checked")),
        )
    }
    /// A setter of a type no variable of these FMUs has.
    pub fn set_none(
        &mut self,
        call: &str,
        allowed: Allowed,
        ty: Ty,
        vrs: &[u32],
        n_values: usize,
    ) -> Status {
        if let Err(s) = self.check(call, allowed) {
            return s;
        }
        self.no_values(call, ty, vrs, n_values)
    }

    /// fmi3GetClock, fmi3SetClock and the interval and shift functions: these FMUs have no
    /// clocks, so only an empty call succeeds.
    pub fn clocks(&mut self, call: &str, allowed: Allowed, vrs: &[u32]) -> Status {
        if let Err(s) = self.check(call, allowed) {
            return s;
        }
        match vrs.first() {
            None => Status::Ok,
            Some(vr) => {
                let what = match self.view.var(*vr) {
                    Some(v) => format!("{} is not a Clock", self.view.name(v)),
                    None => format!("unknown value reference {vr}"),
                };
                self.fail(&format!("{call}: {what}: {} has no clocks", M::INFO.name))
            }
        }
    }

    // ---- Variable dependencies

    /// fmi3GetNumberOfVariableDependencies and fmi3GetVariableDependencies: the dependencies
    /// of a variable, element by element (before fmi3ExitInitializationMode those of
    /// initialization).
    pub fn dependencies(&mut self, call: &str, vr: u32) -> Result<Vec<Dependency>, Status> {
        self.check(call, DEPENDENCIES)?;
        let Some(v) = self.view.var(vr) else {
            return Err(self.fail(&format!("{call}: unknown value reference {vr}")));
        };
        let initial = matches!(self.state, Instantiated | InitializationMode);
        Ok(dependencies::of(&self.view, self.core.layout(), v, initial))
    }

    // ---- Partial derivatives

    /// The scalar indices of the table the variables of `vrs` hold, in order.
    fn scalars(&mut self, call: &str, vrs: &[u32]) -> Result<Vec<u32>, Status> {
        let mut out = Vec::new();
        for &vr in vrs {
            match self.view.var(vr) {
                Some(Var::Group(g)) => {
                    let first = self.layout().first_vr(g);
                    out.extend((0..self.view.groups()[g.0].len as u32).map(|k| first + k));
                }
                Some(v) => {
                    let name = self.view.name(v);
                    return Err(self.fail(&format!(
                        "{call}: {name} (value reference {vr}) has no partial derivatives here"
                    )));
                }
                None => return Err(self.fail(&format!("{call}: unknown value reference {vr}"))),
            }
        }
        Ok(out)
    }

    /// The scalars of the unknowns and the knowns of a derivative call, after the state check
    /// and the check of nSeed and nSensitivity: the knowns' and the unknowns' values for the
    /// directional derivative, the other way round for the adjoint.
    fn derivative_args(
        &mut self,
        call: &str,
        unknowns: &[u32],
        knowns: &[u32],
        (n_seed, n_sensitivity): (usize, usize),
        adjoint: bool,
    ) -> Result<(Vec<u32>, Vec<u32>), Status> {
        self.check(call, DERIVATIVES)?;
        let u = self.scalars(call, unknowns)?;
        let k = self.scalars(call, knowns)?;
        let ((seed, a), (sensitivity, b)) = if adjoint {
            ((u.len(), "unknowns"), (k.len(), "knowns"))
        } else {
            ((k.len(), "knowns"), (u.len(), "unknowns"))
        };
        for (want, got, what) in [
            (seed, n_seed, (a, "nSeed")),
            (sensitivity, n_sensitivity, (b, "nSensitivity")),
        ] {
            if want != got {
                return Err(self.fail(&format!(
                    "{call}: the {} ({}) hold {want} values, the call passes {got}",
                    what.0, what.1
                )));
            }
        }
        Ok((u, k))
    }

    /// fmi3GetDirectionalDerivative: `sensitivity` = ∂unknowns/∂knowns · `seed`.
    pub fn directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> Status {
        let call = "fmi3GetDirectionalDerivative";
        let lengths = (seed.len(), sensitivity.len());
        let (u, k) = match self.derivative_args(call, unknowns, knowns, lengths, false) {
            Ok(x) => x,
            Err(s) => return s,
        };
        let initializing = self.initializing();
        let r = self
            .core
            .directional_derivative(call, &u, &k, seed, sensitivity, initializing);
        self.done(r)
    }

    /// fmi3GetAdjointDerivative: `sensitivity` = `seed`ᵀ · ∂unknowns/∂knowns, one column of
    /// the Jacobian per known from the model's directional derivatives.
    pub fn adjoint_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> Status {
        let call = "fmi3GetAdjointDerivative";
        let lengths = (seed.len(), sensitivity.len());
        let (u, k) = match self.derivative_args(call, unknowns, knowns, lengths, true) {
            Ok(x) => x,
            Err(s) => return s,
        };
        if let Some(j) = seed.iter().position(|v| !v.is_finite()) {
            return self.fail(&format!("{call}: seed[{j}] = {} is not finite", seed[j]));
        }
        let initializing = self.initializing();
        let mut unit = vec![0.0; 1];
        let mut column = vec![0.0; u.len()];
        for (j, s) in k.iter().zip(sensitivity.iter_mut()) {
            unit[0] = 1.0;
            let r = self.core.directional_derivative(
                call,
                &u,
                std::slice::from_ref(j),
                &unit,
                &mut column,
                initializing,
            );
            if let Err(e) = r {
                return self.fail(&e);
            }
            *s = seed.iter().zip(&column).map(|(a, b)| a * b).sum();
        }
        Status::Ok
    }

    // ---- Event mode (model exchange and co-simulation)

    /// fmi3UpdateDiscreteStates: one event iteration. In co-simulation a model that does not
    /// update discrete states in event mode only reports its next time event.
    pub fn update_discrete_states(&mut self) -> Result<EventInfo, Status> {
        let call = "fmi3UpdateDiscreteStates";
        self.check(call, EVENT)?;
        self.trace(|| format!("{call}() at t = {}", self.time()));
        if self.interface() == Interface::ModelExchange || self.model_events {
            return self.core.event_update(call).map_err(|e| self.fail(&e));
        }
        let t = self.core.time();
        Ok(EventInfo {
            next_event_time: self.core.model().next_time_event(t),
            ..EventInfo::default()
        })
    }

    /// fmi3EvaluateDiscreteStates: providesEvaluateDiscreteStates is false, so the standard
    /// has the call ignored (fmi3UpdateDiscreteStates does the work).
    pub fn evaluate_discrete_states(&mut self) -> Status {
        match self.check("fmi3EvaluateDiscreteStates", EVENT) {
            Ok(()) => Status::Ok,
            Err(s) => s,
        }
    }

    // ---- Model exchange

    /// fmi3EnterContinuousTimeMode.
    pub fn enter_continuous_time_mode(&mut self) -> Status {
        let call = "fmi3EnterContinuousTimeMode";
        if let Err(s) = self.check(call, ENTER_CONTINUOUS_TIME_MODE) {
            return s;
        }
        self.trace(|| format!("{call}()"));
        self.state = ContinuousTimeMode;
        Status::Ok
    }

    /// fmi3SetTime: a time before the last event or completed integrator step is refused.
    pub fn set_time(&mut self, t: f64) -> Status {
        let call = "fmi3SetTime";
        if let Err(s) = self.check(call, CONTINUOUS) {
            return s;
        }
        self.trace(|| format!("{call}(time={t})"));
        let r = self.core.set_time(call, t);
        self.done(r)
    }

    /// fmi3SetContinuousStates: every value finite, or nothing changes.
    pub fn set_continuous_states(&mut self, x: &[f64]) -> Status {
        let call = "fmi3SetContinuousStates";
        if let Err(s) = self.check(call, CONTINUOUS) {
            return s;
        }
        let r = self.core.set_continuous_states(call, x);
        self.done(r)
    }

    /// fmi3GetContinuousStates, fmi3GetContinuousStateDerivatives, fmi3GetEventIndicators,
    /// fmi3GetNominalsOfContinuousStates.
    pub fn get_me_vector(&mut self, which: MeVector, out: &mut [f64]) -> Status {
        let call = match which {
            MeVector::States => "fmi3GetContinuousStates",
            MeVector::Derivatives => "fmi3GetContinuousStateDerivatives",
            MeVector::EventIndicators => "fmi3GetEventIndicators",
            MeVector::Nominals => "fmi3GetNominalsOfContinuousStates",
        };
        if let Err(s) = self.check(call, ME_GET) {
            return s;
        }
        let (initializing, errored) = (self.initializing(), self.errored);
        let r = self.core.me_vector(call, which, out, initializing, errored);
        self.done(r)
    }

    /// fmi3GetNumberOfContinuousStates (`indicators` false) and
    /// fmi3GetNumberOfEventIndicators (true).
    pub fn number_of(&mut self, indicators: bool) -> Result<usize, Status> {
        let call = if indicators {
            "fmi3GetNumberOfEventIndicators"
        } else {
            "fmi3GetNumberOfContinuousStates"
        };
        self.check(call, ME_NUMBER)?;
        Ok(if indicators {
            self.core.indicators_len()
        } else {
            self.core.states_len()
        })
    }

    /// fmi3CompletedIntegratorStep: (enterEventMode, terminateSimulation).
    pub fn completed_integrator_step(&mut self) -> Result<(bool, bool), Status> {
        let call = "fmi3CompletedIntegratorStep";
        self.check(call, CONTINUOUS)?;
        self.trace(|| format!("{call}() at t = {}", self.time()));
        match self.core.completed_step(call) {
            Ok(enter) => Ok((enter, false)),
            Err(e) => Err(self.fail(&e)),
        }
    }

    // ---- Co-simulation

    /// fmi3EnterStepMode.
    pub fn enter_step_mode(&mut self) -> Status {
        let call = "fmi3EnterStepMode";
        if let Err(s) = self.check(call, ENTER_STEP_MODE) {
            return s;
        }
        self.trace(|| format!("{call}()"));
        self.state = StepMode;
        Status::Ok
    }

    /// fmi3DoStep from t towards t + h. With earlyReturnAllowed the step ends at the model's
    /// next time event inside it, or at its first state event (a stop contact) before that;
    /// with eventModeUsed it raises eventHandlingNeeded when the step reached (or passed)
    /// that time event, or when the model reports a step event.
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<StepResult, Status> {
        let call = "fmi3DoStep";
        self.check(call, DO_STEP)?;
        self.trace(|| format!("{call}(currentCommunicationPoint={t}, communicationStepSize={h})"));
        if let Err(e) = self.core.check_step(call, t, h) {
            return Err(self.fail(&e));
        }
        let flags = self.flags;
        let event = if flags.early_return_allowed || flags.event_mode_used {
            self.core.model().next_time_event(t)
        } else {
            None
        };
        let tol = self.core.time_tolerance(t + h);
        // A step cut at an event (early return), or one that reaches it, ends exactly at the
        // event time (the time the model's event update then sees).
        let (run, end, early) = match event {
            Some(te) if flags.early_return_allowed && te > t + tol && te < t + h - tol => {
                (te - t, te, true)
            }
            Some(te) if (te - (t + h)).abs() <= tol => (h, te, false),
            _ => (h, t + h, false),
        };
        let result = if flags.early_return_allowed {
            self.core.do_step_until_event(call, t, run, end)
        } else {
            self.core.do_step_to(call, t, run, end).map(|()| end)
        };
        let reached_end = match result {
            Ok(x) => x,
            Err(e) => return Err(self.fail(&e)),
        };
        // A state event of the model (a stop contact) ended the step before `end`.
        let state_event = reached_end < end - tol;
        let early = early || state_event;
        let end = self.core.time();
        let reached = event.is_some_and(|te| te <= end + tol);
        let event_handling_needed =
            flags.event_mode_used && (reached || self.core.model().step_event());
        if early && self.core.log.wants("logEvents") {
            self.core.log.event(&format!(
                "t = {end}: early return from the step to {} at {} of the model",
                t + h,
                if state_event {
                    "a state event"
                } else {
                    "a time event"
                }
            ));
        }
        Ok(StepResult {
            event_handling_needed,
            early_return: early,
            last_successful_time: end,
        })
    }

    /// The time reached (for fmi3DoStep's lastSuccessfulTime on a failed step).
    pub fn last_successful_time(&self) -> f64 {
        self.core.time()
    }

    // ---- FMU state

    fn state_byte(&self) -> u8 {
        let mut b = self.state.code();
        if self.interface() == Interface::ModelExchange {
            b |= ME_BIT;
        }
        if self.errored {
            b |= ERRORED_BIT;
        }
        if self.model_events {
            b |= MODEL_EVENTS_BIT;
        }
        b
    }

    /// fmi3GetFMUState.
    pub fn snapshot(&mut self) -> Result<Snapshot<M>, Status> {
        self.check("fmi3GetFMUState", ANY)?;
        Ok(self.core.snapshot(SNAPSHOT_MAGIC, self.state_byte()))
    }

    /// fmi3SetFMUState.
    pub fn restore(&mut self, s: &Snapshot<M>) -> Status {
        let call = "fmi3SetFMUState";
        if let Err(st) = self.check(call, ANY) {
            return st;
        }
        let Some(state) = s
            .valid(SNAPSHOT_MAGIC)
            .then(|| State::from_code(s.state & 0x0f))
            .flatten()
        else {
            return self.fail(&format!("{call}: the state was not created by this FMU"));
        };
        let me = s.state & ME_BIT != 0;
        if state.running() && me != (self.interface() == Interface::ModelExchange) {
            return self.fail(&format!(
                "{call}: the state was saved in {} by an instance of the other interface",
                state.name()
            ));
        }
        let model_events = s.state & MODEL_EVENTS_BIT != 0;
        if !me && state == EventMode && !self.flags.event_mode_used {
            return self.fail(&format!(
                "{call}: the state was saved in EventMode by a co-simulation instance with eventModeUsed; this one was instantiated without"
            ));
        }
        self.state = state;
        self.errored = s.state & ERRORED_BIT != 0;
        self.model_events = model_events;
        self.finished = false;
        self.core.restore(s);
        Status::Ok
    }

    /// fmi3SerializeFMUState's bytes.
    pub fn serialize(&mut self, s: &Snapshot<M>) -> Result<Vec<u8>, Status> {
        self.check("fmi3SerializeFMUState", ANY)?;
        Ok(self.core.serialize(s))
    }

    /// fmi3DeserializeFMUState: a snapshot from bytes alone (see [`Core::deserialize`]).
    pub fn deserialize(&mut self, bytes: &[u8]) -> Result<Snapshot<M>, Status> {
        let call = "fmi3DeserializeFMUState";
        self.check(call, ANY)?;
        self.core
            .deserialize(
                bytes,
                SNAPSHOT_MAGIC,
                |b| State::from_code(b & 0x0f).is_some(),
                |b| {
                    !matches!(
                        State::from_code(b & 0x0f),
                        Some(Instantiated | InitializationMode)
                    )
                },
            )
            .map_err(|e| self.fail(&format!("{call}: {e}")))
    }
}

impl<M: Model> fmi2_export::guard::Guarded for Instance<M> {
    fn is_fatal(&self) -> bool {
        self.state == Fatal
    }
    fn refuse_fatal(&mut self, call: &str) {
        self.core.log.error(&format!(
            "{call}: the instance is in state Fatal; only fmi3FreeInstance is allowed"
        ));
    }
    fn fatal(&mut self, message: &str) -> Status {
        Instance::fatal(self, message)
    }
}
