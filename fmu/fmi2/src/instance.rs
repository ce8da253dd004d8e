//! One FMU instance: the FMI 2.0 state machine of co-simulation or of model exchange around a
//! [`Model`].
//!
//! Every operation checks that the standard allows it in the current state; a forbidden
//! call returns [`Status::Error`] and logs which call and which state. An fmi2Error moves the
//! instance to the Error state (values stay readable, fmi2SetFMUstate and fmi2Reset recover).
//! A co-simulation instance steps (StepComplete); a model-exchange instance alternates
//! between EventMode and ContinuousTimeMode while the importer integrates its states.

use std::ffi::CString;

use crate::logger::Logger;
use crate::model::{EventInfo, Model};
use crate::snapshot::{Reader, Writer};
use crate::store::{Layout, Store};
use crate::variables::{Phase, StoreKind, VarType};

/// Result of an FMI call (fmi2Status).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// fmi2OK.
    Ok,
    /// fmi2Warning.
    Warning,
    /// fmi2Discard.
    Discard,
    /// fmi2Error.
    Error,
    /// fmi2Fatal.
    Fatal,
}

impl Status {
    /// As the C enum value.
    pub fn code(self) -> u32 {
        match self {
            Status::Ok => 0,
            Status::Warning => 1,
            Status::Discard => 2,
            Status::Error => 3,
            Status::Fatal => 4,
        }
    }
}

/// Which interface an instance was instantiated for (fmi2Instantiate's fmuType).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Interface {
    /// fmi2ModelExchange.
    ModelExchange,
    /// fmi2CoSimulation.
    CoSimulation,
}

impl Interface {
    /// The standard's name of the interface.
    pub fn name(self) -> &'static str {
        match self {
            Interface::ModelExchange => "model exchange",
            Interface::CoSimulation => "co-simulation",
        }
    }
}

/// The states of FMI 2.0 co-simulation (figure 4.1 of the standard) and of model exchange
/// (figure 3.1).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum State {
    /// After fmi2Instantiate or fmi2Reset.
    Instantiated,
    /// Between fmi2EnterInitializationMode and fmi2ExitInitializationMode.
    Initialization,
    /// Ready for fmi2DoStep.
    StepComplete,
    /// A step was discarded.
    StepFailed,
    /// After fmi2Terminate.
    Terminated,
    /// After an fmi2Error.
    Error,
    /// After an fmi2Fatal (only fmi2FreeInstance is allowed).
    Fatal,
    /// Model exchange: discrete states and time events are handled.
    EventMode,
    /// Model exchange: the importer integrates the continuous states.
    ContinuousTimeMode,
}

impl State {
    /// The name used in log messages.
    pub fn name(self) -> &'static str {
        match self {
            State::Instantiated => "Instantiated",
            State::Initialization => "InitializationMode",
            State::StepComplete => "StepComplete",
            State::StepFailed => "StepFailed",
            State::Terminated => "Terminated",
            State::Error => "Error",
            State::Fatal => "Fatal",
            State::EventMode => "EventMode",
            State::ContinuousTimeMode => "ContinuousTimeMode",
        }
    }
    fn byte(self) -> u8 {
        self as u8
    }
    fn from_byte(b: u8) -> Option<State> {
        Some(match b {
            0 => State::Instantiated,
            1 => State::Initialization,
            2 => State::StepComplete,
            3 => State::StepFailed,
            4 => State::Terminated,
            5 => State::Error,
            6 => State::Fatal,
            7 => State::EventMode,
            8 => State::ContinuousTimeMode,
            _ => return None,
        })
    }
}

use State::*;

/// Which states allow a call, and for which interface it exists.
#[derive(Debug, Clone, Copy)]
pub struct Allowed {
    /// The states in which the call is allowed.
    pub states: &'static [State],
    /// The interface the call belongs to (None: common to both).
    pub interface: Option<Interface>,
}

impl Allowed {
    /// A function common to both interfaces, allowed in `states`.
    pub const fn both(states: &'static [State]) -> Allowed {
        Allowed {
            states,
            interface: None,
        }
    }
    /// A co-simulation function, allowed in `states`.
    pub const fn co_simulation(states: &'static [State]) -> Allowed {
        Allowed {
            states,
            interface: Some(Interface::CoSimulation),
        }
    }
    /// A model-exchange function, allowed in `states`.
    pub const fn model_exchange(states: &'static [State]) -> Allowed {
        Allowed {
            states,
            interface: Some(Interface::ModelExchange),
        }
    }
}

// The tables below are the state tables of FMI 2.0 co-simulation (section 4.2.4) and model
// exchange (section 3.2.3), restricted to the states this layer has: fmi2DoStep never
// returns fmi2Pending, so StepInProgress and StepCanceled never occur. A co-simulation
// instance is never in EventMode or ContinuousTimeMode, a model-exchange one never in
// StepComplete or StepFailed, so one table per function serves both; a function of one
// interface alone is refused on an instance of the other, whatever its state.

/// fmi2GetReal/Integer/Boolean/String.
pub const GET: Allowed = Allowed::both(&[
    Initialization,
    StepComplete,
    StepFailed,
    EventMode,
    ContinuousTimeMode,
    Terminated,
    Error,
]);
/// fmi2GetDirectionalDerivative.
pub const DIRECTIONAL: Allowed = GET;
/// fmi2SetReal (in ContinuousTimeMode: continuous inputs only).
pub const SET_REAL: Allowed = Allowed::both(&[
    Instantiated,
    Initialization,
    StepComplete,
    EventMode,
    ContinuousTimeMode,
]);
/// fmi2SetInteger/Boolean/String.
pub const SET: Allowed = Allowed::both(&[Instantiated, Initialization, StepComplete, EventMode]);
/// fmi2SetRealInputDerivatives.
pub const INPUT_DERIVATIVES: Allowed =
    Allowed::co_simulation(&[Instantiated, Initialization, StepComplete]);
/// fmi2GetStatus, fmi2GetRealStatus, fmi2GetIntegerStatus, fmi2GetBooleanStatus,
/// fmi2GetStringStatus (neither in initialization mode nor after an fmi2Error).
pub const STATUS: Allowed = Allowed::co_simulation(&[StepComplete, StepFailed, Terminated]);
/// fmi2GetRealOutputDerivatives.
pub const OUTPUT_DERIVATIVES: Allowed =
    Allowed::co_simulation(&[StepComplete, StepFailed, Terminated, Error]);
/// fmi2CancelStep: only while an asynchronous step is in progress, which never happens here.
pub const CANCEL_STEP: Allowed = Allowed::co_simulation(&[]);
/// fmi2GetFMUstate, fmi2SetFMUstate, fmi2FreeFMUstate and the serialization functions.
pub const FMU_STATE: Allowed = Allowed::both(&[
    Instantiated,
    Initialization,
    StepComplete,
    StepFailed,
    EventMode,
    ContinuousTimeMode,
    Terminated,
    Error,
]);
/// fmi2Reset and fmi2SetDebugLogging.
pub const ANY_BUT_FATAL: Allowed = FMU_STATE;
/// fmi2Terminate.
pub const TERMINATE: Allowed =
    Allowed::both(&[StepComplete, StepFailed, EventMode, ContinuousTimeMode]);
/// fmi2SetTime; fmi2EnterEventMode.
pub const SET_TIME: Allowed = Allowed::model_exchange(&[EventMode, ContinuousTimeMode]);
/// fmi2EnterEventMode.
pub const ENTER_EVENT_MODE: Allowed = SET_TIME;
/// fmi2NewDiscreteStates, fmi2EnterContinuousTimeMode.
pub const EVENT: Allowed = Allowed::model_exchange(&[EventMode]);
/// fmi2SetContinuousStates, fmi2CompletedIntegratorStep.
pub const CONTINUOUS: Allowed = Allowed::model_exchange(&[ContinuousTimeMode]);
/// fmi2GetContinuousStates, fmi2GetDerivatives, fmi2GetEventIndicators.
pub const ME_GET: Allowed = Allowed::model_exchange(&[
    Initialization,
    EventMode,
    ContinuousTimeMode,
    Terminated,
    Error,
]);
/// fmi2GetNominalsOfContinuousStates.
pub const NOMINALS: Allowed = Allowed::model_exchange(&[
    Instantiated,
    Initialization,
    EventMode,
    ContinuousTimeMode,
    Terminated,
    Error,
]);

/// The vectors of model exchange an importer reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MeVector {
    /// fmi2GetContinuousStates.
    States,
    /// fmi2GetDerivatives.
    Derivatives,
    /// fmi2GetEventIndicators.
    EventIndicators,
    /// fmi2GetNominalsOfContinuousStates.
    Nominals,
}

/// A snapshot for fmi2GetFMUstate.
#[derive(Debug, Clone)]
pub struct Snapshot<M: Model> {
    magic: u64,
    state: State,
    time: f64,
    accepted_time: f64,
    stop_time: Option<f64>,
    prepared: bool,
    store: Store,
    model: M,
}

const SNAPSHOT_MAGIC: u64 = 0x464d_4932_5354_4154; // "FMI2STAT"
const FORMAT_VERSION: u64 = 2;

impl<M: Model> Snapshot<M> {
    /// Whether this really is a snapshot of this model type.
    pub fn valid(&self) -> bool {
        self.magic == SNAPSHOT_MAGIC
    }
}

/// An instance of model `M`.
pub struct Instance<M: Model> {
    /// The master's logger.
    pub log: Logger,
    interface: Interface,
    layout: Layout,
    store: Store,
    model: M,
    state: State,
    time: f64,
    /// Model exchange: the time of the last event or completed integrator step, before
    /// which fmi2SetTime may not go.
    accepted_time: f64,
    start_time: f64,
    stop_time: Option<f64>,
    /// Whether `prepare` ran since the last change of a value.
    prepared: bool,
    /// Whether the values computed on demand ([`Model::evaluate`]) are stale.
    dirty: bool,
}

impl<M: Model> Instance<M> {
    /// A new co-simulation instance in state Instantiated.
    pub fn new(log: Logger) -> Instance<M> {
        Instance::with_interface(log, Interface::CoSimulation)
    }

    /// A new instance of the given interface in state Instantiated.
    pub fn with_interface(log: Logger, interface: Interface) -> Instance<M> {
        let layout = Layout::new(M::variables());
        let store = Store::new(&layout);
        Instance {
            log,
            interface,
            layout,
            store,
            model: M::new(),
            state: Instantiated,
            time: 0.0,
            accepted_time: 0.0,
            start_time: 0.0,
            stop_time: None,
            prepared: false,
            dirty: true,
        }
    }

    /// The interface it was instantiated for.
    pub fn interface(&self) -> Interface {
        self.interface
    }

    /// Current state.
    pub fn state(&self) -> State {
        self.state
    }
    /// Current time.
    pub fn time(&self) -> f64 {
        self.time
    }
    /// The values (read-only).
    pub fn store(&self) -> &Store {
        &self.store
    }
    /// The layout.
    pub fn layout(&self) -> &Layout {
        &self.layout
    }
    /// The model (read-only).
    pub fn model(&self) -> &M {
        &self.model
    }

    /// Checks the state for `call`; logs and fails otherwise.
    pub fn check(&mut self, call: &str, allowed: Allowed) -> Result<(), Status> {
        if let Some(interface) = allowed.interface
            && interface != self.interface
        {
            self.log.error(&format!(
                "{call} is a {} function; this instance was instantiated for {}",
                interface.name(),
                self.interface.name(),
            ));
            return Err(Status::Error);
        }
        if allowed.states.contains(&self.state) {
            Ok(())
        } else {
            let names: Vec<_> = allowed.states.iter().map(|s| s.name()).collect();
            let allowed_in = if names.is_empty() {
                "only while an asynchronous step is in progress, and fmi2DoStep never returns fmi2Pending".to_string()
            } else {
                format!("allowed in: {}", names.join(", "))
            };
            self.log.error(&format!(
                "{call} is not allowed in state {} ({allowed_in})",
                self.state.name(),
            ));
            // A call in the wrong state does not change the state, except in Fatal.
            Err(Status::Error)
        }
    }

    /// Logs an error and moves to the Error state.
    pub fn fail(&mut self, message: &str) -> Status {
        self.log.error(message);
        if self.state != Fatal {
            self.state = Error;
        }
        Status::Error
    }

    /// Marks the instance fatally broken (a panic was caught).
    pub fn fatal(&mut self, message: &str) -> Status {
        self.log
            .log(crate::logger::Level::Fatal, "logStatusError", message);
        self.state = Fatal;
        Status::Fatal
    }

    fn trace(&self, text: impl FnOnce() -> String) {
        if self.log.wants("logFmiCall") {
            self.log
                .log(crate::logger::Level::Info, "logFmiCall", &text());
        }
    }

    /// fmi2SetDebugLogging.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[String]) -> Status {
        if let Err(s) = self.check("fmi2SetDebugLogging", ANY_BUT_FATAL) {
            return s;
        }
        match self.log.configure(on, categories) {
            Ok(()) => Status::Ok,
            Err(e) => {
                self.log.error(&format!("fmi2SetDebugLogging: {e}"));
                Status::Error
            }
        }
    }

    /// fmi2SetupExperiment.
    pub fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Status {
        if let Err(s) = self.check("fmi2SetupExperiment", Allowed::both(&[Instantiated])) {
            return s;
        }
        self.trace(|| format!("fmi2SetupExperiment(startTime={start}, stopTime={stop:?})"));
        if !start.is_finite() {
            return self.fail(&format!(
                "fmi2SetupExperiment: startTime must be finite, got {start}"
            ));
        }
        if let Some(stop) = stop
            && (stop.is_nan() || stop < start)
        {
            return self.fail(&format!(
                "fmi2SetupExperiment: stopTime {stop} is before startTime {start}"
            ));
        }
        self.start_time = start;
        self.time = start;
        self.stop_time = stop;
        Status::Ok
    }

    /// fmi2EnterInitializationMode.
    pub fn enter_initialization(&mut self) -> Status {
        if let Err(s) = self.check(
            "fmi2EnterInitializationMode",
            Allowed::both(&[Instantiated]),
        ) {
            return s;
        }
        self.trace(|| "fmi2EnterInitializationMode()".into());
        self.state = Initialization;
        self.invalidate();
        Status::Ok
    }

    fn prepare(&mut self, call: &str) -> Status {
        if self.prepared {
            return Status::Ok;
        }
        let mut store = self.store.clone();
        let mut model = self.model.clone();
        match model.prepare(&mut store, &self.log, self.start_time) {
            Ok(()) => {
                self.store = store;
                self.model = model;
                self.prepared = true;
                Status::Ok
            }
            Err(e) => self.fail(&format!("{call}: {e}")),
        }
    }

    /// fmi2ExitInitializationMode: validates the parameters (the model's `prepare`).
    pub fn exit_initialization(&mut self) -> Status {
        if let Err(s) = self.check(
            "fmi2ExitInitializationMode",
            Allowed::both(&[Initialization]),
        ) {
            return s;
        }
        self.trace(|| "fmi2ExitInitializationMode()".into());
        let st = self.prepare("fmi2ExitInitializationMode");
        if st != Status::Ok {
            return st;
        }
        self.time = self.start_time;
        self.accepted_time = self.start_time;
        self.dirty = true;
        match self.interface {
            Interface::CoSimulation => self.state = StepComplete,
            Interface::ModelExchange => {
                let t = self.time;
                if let Err(e) = self
                    .model
                    .start_model_exchange(&mut self.store, &self.log, t)
                {
                    return self.fail(&format!("fmi2ExitInitializationMode: {e}"));
                }
                self.state = EventMode;
            }
        }
        Status::Ok
    }

    /// fmi2Terminate.
    pub fn terminate(&mut self) -> Status {
        if let Err(s) = self.check("fmi2Terminate", TERMINATE) {
            return s;
        }
        self.trace(|| "fmi2Terminate()".into());
        self.model.terminate(&mut self.store, &self.log);
        self.state = Terminated;
        Status::Ok
    }

    /// Called by fmi2FreeInstance: lets a running model flush.
    pub fn free(&mut self) {
        if matches!(
            self.state,
            StepComplete | StepFailed | Initialization | Error | EventMode | ContinuousTimeMode
        ) {
            self.model.terminate(&mut self.store, &self.log);
        }
    }

    /// fmi2Reset: back to Instantiated with start values.
    pub fn reset(&mut self) -> Status {
        if let Err(s) = self.check("fmi2Reset", ANY_BUT_FATAL) {
            return s;
        }
        self.trace(|| "fmi2Reset()".into());
        self.free();
        self.store = Store::new(&self.layout);
        self.model = M::new();
        self.state = Instantiated;
        self.time = 0.0;
        self.accepted_time = 0.0;
        self.start_time = 0.0;
        self.stop_time = None;
        self.dirty = true;
        self.invalidate();
        Status::Ok
    }

    /// A value changed: outputs of initialization mode must be computed again, and the
    /// values computed on demand. (While stepping, inputs are read by the model at each step.)
    fn invalidate(&mut self) {
        if matches!(self.state, Instantiated | Initialization) {
            self.prepared = false;
        }
        self.dirty = true;
    }

    /// Brings the values computed on demand up to date: prepares the model in
    /// initialization mode, then [`Model::evaluate`] if anything changed. In co-simulation
    /// only when one of `vrs` is computed on demand (a state derivative), so that reading
    /// the outputs after a step costs nothing more.
    fn refresh(&mut self, call: &str, vrs: Option<&[u32]>) -> Status {
        if self.state == Initialization {
            let st = self.prepare(call);
            if st != Status::Ok {
                return st;
            }
        }
        if !self.dirty {
            return Status::Ok;
        }
        if self.interface == Interface::CoSimulation {
            let lazy = vrs.is_some_and(|vrs| {
                vrs.iter().any(|vr| {
                    self.layout
                        .slot(*vr)
                        .is_some_and(|s| self.layout.groups()[s.group.0].derivative_of.is_some())
                })
            });
            if !lazy {
                return Status::Ok;
            }
        }
        let t = self.time;
        match self.model.evaluate(&mut self.store, t) {
            Ok(()) => {
                self.dirty = false;
                Status::Ok
            }
            Err(e) => self.fail(&format!("{call} at t = {t}: {e}")),
        }
    }

    fn phase(&self) -> Phase {
        match self.state {
            Instantiated => Phase::BeforeInitialization,
            Initialization => Phase::Initialization,
            _ => Phase::Simulation,
        }
    }

    /// Reads values of one storage kind into `out` through `read`.
    fn get<T>(
        &mut self,
        call: &str,
        kind: StoreKind,
        vrs: &[u32],
        out: &mut [T],
        read: impl Fn(&Store, usize) -> T,
    ) -> Status {
        if let Err(s) = self.check(call, GET) {
            return s;
        }
        if self.state != Error {
            let st = self.refresh(call, Some(vrs));
            if st != Status::Ok {
                return st;
            }
        }
        for (vr, o) in vrs.iter().zip(out.iter_mut()) {
            match self.layout.slot(*vr) {
                Some(slot) if slot.kind == kind => *o = read(&self.store, slot.index),
                Some(slot) => {
                    let name = self.layout.name(*vr);
                    return self.fail(&format!(
                        "{call}: {name} (value reference {vr}) is a {} variable",
                        slot.kind.name()
                    ));
                }
                None => return self.fail(&format!("{call}: unknown value reference {vr}")),
            }
        }
        Status::Ok
    }

    /// fmi2GetReal.
    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Status {
        self.get("fmi2GetReal", StoreKind::Real, vrs, out, |s, i| {
            s.real_at(i)
        })
    }
    /// fmi2GetInteger.
    pub fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> Status {
        self.get("fmi2GetInteger", StoreKind::Integer, vrs, out, |s, i| {
            s.integer_at(i)
        })
    }
    /// fmi2GetBoolean.
    pub fn get_boolean(&mut self, vrs: &[u32], out: &mut [i32]) -> Status {
        self.get("fmi2GetBoolean", StoreKind::Boolean, vrs, out, |s, i| {
            s.boolean_at(i) as i32
        })
    }
    /// fmi2GetString: pointers stay valid until the next call on this instance.
    pub fn get_string(&mut self, vrs: &[u32], out: &mut [*const core::ffi::c_char]) -> Status {
        self.get("fmi2GetString", StoreKind::String, vrs, out, |s, i| {
            s.string_at(i).as_ptr()
        })
    }

    /// Checks one value before a set: the slot exists, has the kind, may be set now.
    fn settable(&mut self, call: &str, kind: StoreKind, vr: u32) -> Result<usize, Status> {
        let Some(slot) = self.layout.slot(vr) else {
            return Err(self.fail(&format!("{call}: unknown value reference {vr}")));
        };
        if slot.kind != kind {
            let name = self.layout.name(vr);
            return Err(self.fail(&format!(
                "{call}: {name} (value reference {vr}) is a {} variable",
                slot.kind.name()
            )));
        }
        let g = &self.layout.groups()[slot.group.0];
        if !g.settable(self.phase()) {
            let name = self.layout.name(vr);
            return Err(self.fail(&format!(
                "{call}: {name} has causality {} and variability {}; it cannot be set in state {}",
                g.causality.xml(),
                g.variability.xml(),
                self.state.name()
            )));
        }
        Ok(slot.index)
    }

    fn check_range(&mut self, call: &str, vr: u32, v: f64) -> Result<(), Status> {
        let slot = self.layout.slot(vr).expect("checked");
        let g = self.layout.groups()[slot.group.0];
        let name = self.layout.display(vr);
        if !v.is_finite() {
            return Err(self.fail(&format!(
                "{call}: {name} = {v} rejected: values must be finite; the value is unchanged"
            )));
        }
        if let Some(min) = g.min
            && v < min
        {
            return Err(self.fail(&format!(
                "{call}: {name} = {v} is below its minimum {min}; the value is unchanged"
            )));
        }
        if let Some(max) = g.max
            && v > max
        {
            return Err(self.fail(&format!(
                "{call}: {name} = {v} is above its maximum {max}; the value is unchanged"
            )));
        }
        if let VarType::Enumeration(e) = g.ty
            && e.name_of(v as i32).is_none()
        {
            return Err(self.fail(&format!(
                "{call}: {name} = {v} is not an item of {} (1 … {}); the value is unchanged",
                e.name,
                e.items.len()
            )));
        }
        Ok(())
    }

    /// The common path of the setters: state check, then every value checked (`check`)
    /// before any is stored (`store`), so a refused call changes nothing.
    #[allow(clippy::too_many_arguments)]
    fn set<T>(
        &mut self,
        call: &str,
        allowed: Allowed,
        kind: StoreKind,
        vrs: &[u32],
        values: &[T],
        check: impl Fn(&mut Self, u32, &T) -> Result<(), Status>,
        store: impl Fn(&mut Store, usize, &T),
    ) -> Status {
        if let Err(s) = self.check(call, allowed) {
            return s;
        }
        for (vr, v) in vrs.iter().zip(values) {
            if let Err(s) = self
                .settable(call, kind, *vr)
                .and_then(|_| check(self, *vr, v))
            {
                return s;
            }
        }
        for (vr, v) in vrs.iter().zip(values) {
            let i = self.layout.slot(*vr).expect("checked").index;
            store(&mut self.store, i, v);
        }
        self.invalidate();
        Status::Ok
    }

    /// fmi2SetReal.
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Status {
        let call = "fmi2SetReal";
        self.set(
            call,
            SET_REAL,
            StoreKind::Real,
            vrs,
            values,
            |i, vr, v| i.check_range(call, vr, *v),
            |s, i, v| s.set_real_at(i, *v),
        )
    }

    /// fmi2SetInteger (coded choices included).
    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Status {
        let call = "fmi2SetInteger";
        self.set(
            call,
            SET,
            StoreKind::Integer,
            vrs,
            values,
            |i, vr, v| i.check_range(call, vr, *v as f64),
            |s, i, v| s.set_integer_at(i, *v),
        )
    }

    /// fmi2SetBoolean.
    pub fn set_boolean(&mut self, vrs: &[u32], values: &[i32]) -> Status {
        self.set(
            "fmi2SetBoolean",
            SET,
            StoreKind::Boolean,
            vrs,
            values,
            |_, _, _| Ok(()),
            |s, i, v| s.set_boolean_at(i, *v != 0),
        )
    }

    /// fmi2SetString (a NULL string is refused).
    pub fn set_string(&mut self, vrs: &[u32], values: &[Option<CString>]) -> Status {
        let call = "fmi2SetString";
        let not_null = |i: &mut Self, vr: u32, v: &Option<CString>| match v {
            Some(_) => Ok(()),
            None => {
                let name = i.layout.name(vr);
                Err(i.fail(&format!(
                    "{call}: {name} = NULL rejected; the value is unchanged"
                )))
            }
        };
        self.set(
            call,
            SET,
            StoreKind::String,
            vrs,
            values,
            not_null,
            |s, i, v| s.set_string_at(i, v.clone().expect("checked")),
        )
    }

    /// fmi2DoStep.
    pub fn do_step(&mut self, t: f64, h: f64) -> Status {
        if let Err(s) = self.check("fmi2DoStep", Allowed::co_simulation(&[StepComplete])) {
            return s;
        }
        self.trace(|| {
            format!("fmi2DoStep(currentCommunicationPoint={t}, communicationStepSize={h})")
        });
        if h.is_nan() || h <= 0.0 || !h.is_finite() {
            return self.fail(&format!(
                "fmi2DoStep: communicationStepSize must be > 0 and finite, got {h}"
            ));
        }
        let tol = 1e-9 * 1f64.max(t.abs()).max(self.time.abs());
        if !t.is_finite() || (t - self.time).abs() > tol {
            return self.fail(&format!(
                "fmi2DoStep: currentCommunicationPoint {t} differs from the FMU time {}",
                self.time
            ));
        }
        if let Some(stop) = self.stop_time
            && t + h > stop + tol
        {
            return self.fail(&format!(
                "fmi2DoStep: the step to {} goes past stopTime {stop}",
                t + h
            ));
        }
        match self.model.do_step(&mut self.store, &self.log, t, h) {
            Ok(()) => {
                self.time = t + h;
                self.dirty = true;
                Status::Ok
            }
            Err(e) => self.fail(&format!(
                "fmi2DoStep at t = {t}: {e}; the state is unchanged"
            )),
        }
    }

    // ---- Model exchange

    fn states_len(&self) -> usize {
        M::INFO.model_exchange.map_or(0, |m| m.states)
    }
    fn indicators_len(&self) -> usize {
        M::INFO.model_exchange.map_or(0, |m| m.event_indicators)
    }

    fn check_len(&mut self, call: &str, what: &str, got: usize, want: usize) -> Result<(), Status> {
        if got == want {
            Ok(())
        } else {
            Err(self.fail(&format!(
                "{call}: {M_NAME} has {want} {what}, the call passes {got}",
                M_NAME = M::INFO.name
            )))
        }
    }

    /// fmi2SetTime: a time before the last event or completed integrator step is refused.
    pub fn set_time(&mut self, t: f64) -> Status {
        if let Err(s) = self.check("fmi2SetTime", SET_TIME) {
            return s;
        }
        self.trace(|| format!("fmi2SetTime(time={t})"));
        if !t.is_finite() {
            return self.fail(&format!("fmi2SetTime: time must be finite, got {t}"));
        }
        let tol = 1e-12 * 1f64.max(self.accepted_time.abs());
        if t < self.accepted_time - tol {
            return self.fail(&format!(
                "fmi2SetTime: time {t} goes back before {}, the last event or completed integrator step",
                self.accepted_time
            ));
        }
        // No check against stopTime: a solver's steps may reach past it and interpolate back.
        self.time = t;
        self.dirty = true;
        Status::Ok
    }

    /// fmi2SetContinuousStates: every value finite, or nothing changes.
    pub fn set_continuous_states(&mut self, x: &[f64]) -> Status {
        let call = "fmi2SetContinuousStates";
        if let Err(s) = self.check(call, CONTINUOUS) {
            return s;
        }
        let n = self.states_len();
        if let Err(s) = self.check_len(call, "continuous states", x.len(), n) {
            return s;
        }
        if let Some(k) = x.iter().position(|v| !v.is_finite()) {
            return self.fail(&format!(
                "{call}: state {} = {} rejected: states must be finite; the states are unchanged",
                k + 1,
                x[k]
            ));
        }
        match self.model.set_states(x) {
            Ok(()) => {
                self.dirty = true;
                Status::Ok
            }
            Err(e) => self.fail(&format!("{call}: {e}")),
        }
    }

    /// fmi2GetContinuousStates, fmi2GetDerivatives, fmi2GetEventIndicators,
    /// fmi2GetNominalsOfContinuousStates.
    pub fn get_me_vector(&mut self, which: MeVector, out: &mut [f64]) -> Status {
        let (call, allowed, what, n) = match which {
            MeVector::States => (
                "fmi2GetContinuousStates",
                ME_GET,
                "continuous states",
                self.states_len(),
            ),
            MeVector::Derivatives => (
                "fmi2GetDerivatives",
                ME_GET,
                "continuous states",
                self.states_len(),
            ),
            MeVector::EventIndicators => (
                "fmi2GetEventIndicators",
                ME_GET,
                "event indicators",
                self.indicators_len(),
            ),
            MeVector::Nominals => (
                "fmi2GetNominalsOfContinuousStates",
                NOMINALS,
                "continuous states",
                self.states_len(),
            ),
        };
        if let Err(s) = self.check(call, allowed) {
            return s;
        }
        if let Err(s) = self.check_len(call, what, out.len(), n) {
            return s;
        }
        if which == MeVector::Nominals {
            self.model.nominals(out);
            return Status::Ok;
        }
        if self.state != Error && which != MeVector::States {
            let st = self.refresh(call, None);
            if st != Status::Ok {
                return st;
            }
        } else if self.state == Initialization {
            let st = self.prepare(call);
            if st != Status::Ok {
                return st;
            }
        }
        match which {
            MeVector::States => self.model.states(out),
            MeVector::Derivatives => self.model.derivatives(out),
            _ => self.model.event_indicators(out),
        }
        Status::Ok
    }

    /// fmi2EnterEventMode.
    pub fn enter_event_mode(&mut self) -> Status {
        if let Err(s) = self.check("fmi2EnterEventMode", ENTER_EVENT_MODE) {
            return s;
        }
        self.trace(|| "fmi2EnterEventMode()".into());
        self.state = EventMode;
        self.accepted_time = self.time;
        Status::Ok
    }

    /// fmi2NewDiscreteStates: one event iteration.
    pub fn new_discrete_states(&mut self) -> Result<EventInfo, Status> {
        self.check("fmi2NewDiscreteStates", EVENT)?;
        self.trace(|| format!("fmi2NewDiscreteStates() at t = {}", self.time));
        let t = self.time;
        match self.model.event_update(&mut self.store, &self.log, t) {
            Ok(info) => {
                self.dirty = true;
                self.accepted_time = t;
                Ok(info)
            }
            Err(e) => Err(self.fail(&format!("fmi2NewDiscreteStates at t = {t}: {e}"))),
        }
    }

    /// fmi2EnterContinuousTimeMode.
    pub fn enter_continuous_time_mode(&mut self) -> Status {
        if let Err(s) = self.check("fmi2EnterContinuousTimeMode", EVENT) {
            return s;
        }
        self.trace(|| "fmi2EnterContinuousTimeMode()".into());
        self.state = ContinuousTimeMode;
        Status::Ok
    }

    /// fmi2CompletedIntegratorStep: (enterEventMode, terminateSimulation).
    pub fn completed_integrator_step(&mut self) -> Result<(bool, bool), Status> {
        self.check("fmi2CompletedIntegratorStep", CONTINUOUS)?;
        self.trace(|| format!("fmi2CompletedIntegratorStep() at t = {}", self.time));
        if self.refresh("fmi2CompletedIntegratorStep", None) != Status::Ok {
            return Err(Status::Error);
        }
        self.accepted_time = self.time;
        let t = self.time;
        let enter = self.model.completed_step(&mut self.store, &self.log, t);
        Ok((enter, false))
    }

    /// fmi2GetDirectionalDerivative: `out` = ∂unknowns/∂knowns · `seed`.
    pub fn directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        out: &mut [f64],
    ) -> Status {
        let call = "fmi2GetDirectionalDerivative";
        if let Err(s) = self.check(call, DIRECTIONAL) {
            return s;
        }
        if !M::INFO.directional_derivatives {
            return self.fail(&format!(
                "{call}: {} does not provide directional derivatives (providesDirectionalDerivative=\"false\")",
                M::INFO.name
            ));
        }
        for vr in unknowns.iter().chain(knowns) {
            if self.layout.slot(*vr).is_none() {
                return self.fail(&format!("{call}: unknown value reference {vr}"));
            }
        }
        if let Some(k) = seed.iter().position(|v| !v.is_finite()) {
            return self.fail(&format!("{call}: dvKnown[{k}] = {} is not finite", seed[k]));
        }
        if self.state == Initialization {
            let st = self.prepare(call);
            if st != Status::Ok {
                return st;
            }
        }
        let t = self.time;
        match self
            .model
            .directional_derivative(&mut self.store, t, unknowns, knowns, seed, out)
        {
            Ok(()) => Status::Ok,
            Err(e) => self.fail(&format!("{call}: {e}")),
        }
    }

    /// fmi2GetRealStatus(fmi2LastSuccessfulTime) and friends.
    pub fn last_successful_time(&mut self) -> Result<f64, Status> {
        self.check("fmi2GetRealStatus", STATUS)?;
        Ok(self.time)
    }

    /// fmi2GetFMUstate.
    pub fn snapshot(&mut self) -> Result<Snapshot<M>, Status> {
        self.check("fmi2GetFMUstate", FMU_STATE)?;
        Ok(Snapshot {
            magic: SNAPSHOT_MAGIC,
            state: self.state,
            time: self.time,
            accepted_time: self.accepted_time,
            stop_time: self.stop_time,
            prepared: self.prepared,
            store: self.store.clone(),
            model: self.model.clone(),
        })
    }

    /// fmi2SetFMUstate.
    pub fn restore(&mut self, s: &Snapshot<M>) -> Status {
        if let Err(st) = self.check("fmi2SetFMUstate", FMU_STATE) {
            return st;
        }
        if !s.valid() {
            return self.fail("fmi2SetFMUstate: the state was not created by this FMU");
        }
        if matches!(s.state, StepComplete | StepFailed)
            != (self.interface == Interface::CoSimulation)
            && matches!(
                s.state,
                StepComplete | StepFailed | EventMode | ContinuousTimeMode
            )
        {
            return self.fail(&format!(
                "fmi2SetFMUstate: the state was saved in {} by an instance of the other interface",
                s.state.name()
            ));
        }
        self.state = s.state;
        self.time = s.time;
        self.accepted_time = s.accepted_time;
        self.stop_time = s.stop_time;
        self.prepared = s.prepared;
        self.store = s.store.clone();
        self.model = s.model.clone();
        self.dirty = true;
        Status::Ok
    }

    /// fmi2SerializeFMUstate's bytes.
    pub fn serialize(&mut self, s: &Snapshot<M>) -> Result<Vec<u8>, Status> {
        self.check("fmi2SerializeFMUstate", FMU_STATE)?;
        let mut w = Writer::default();
        w.u64(SNAPSHOT_MAGIC);
        w.u64(FORMAT_VERSION);
        w.bytes(M::INFO.guid.as_bytes());
        w.u8(s.state.byte());
        w.f64(s.time);
        w.f64(s.accepted_time);
        w.bool(s.stop_time.is_some());
        w.f64(s.stop_time.unwrap_or(0.0));
        w.bool(s.prepared);
        s.store.write(&mut w);
        s.model.save(&mut w);
        Ok(w.buf)
    }

    /// fmi2DeSerializeFMUstate: rebuilds a snapshot from bytes alone: the values (parameters
    /// included) come from the bytes, the model is prepared from those parameters, then its
    /// dynamic state is loaded.
    pub fn deserialize(&mut self, bytes: &[u8]) -> Result<Snapshot<M>, Status> {
        self.check("fmi2DeSerializeFMUstate", FMU_STATE)?;
        let parsed = (|| -> Result<Snapshot<M>, String> {
            let mut r = Reader::new(bytes);
            if r.u64()? != SNAPSHOT_MAGIC {
                return Err("not a serialized FMU state of this layer".into());
            }
            let v = r.u64()?;
            if v != FORMAT_VERSION {
                return Err(format!(
                    "serialized state format {v}, expected {FORMAT_VERSION}"
                ));
            }
            if r.bytes()? != M::INFO.guid.as_bytes() {
                return Err(format!(
                    "serialized state belongs to another FMU (GUID differs from {})",
                    M::INFO.guid
                ));
            }
            let state = State::from_byte(r.u8()?).ok_or("invalid state byte")?;
            let time = r.f64()?;
            let accepted_time = r.f64()?;
            let has_stop = r.bool()?;
            let stop = r.f64()?;
            let prepared = r.bool()?;
            let mut store = self.store.clone();
            store.read(&mut r)?;
            let mut model = M::new();
            if prepared || !matches!(state, Instantiated | Initialization) {
                let mut scratch = store.clone();
                model.prepare(&mut scratch, &self.log, self.start_time)?;
            }
            model.load(&mut r)?;

            if r.remaining() != 0 {
                return Err(format!(
                    "{} unexpected bytes after the state",
                    r.remaining()
                ));
            }
            Ok(Snapshot {
                magic: SNAPSHOT_MAGIC,
                state,
                time,
                accepted_time,
                stop_time: has_stop.then_some(stop),
                prepared,
                store,
                model,
            })
        })();
        parsed.map_err(|e| self.fail(&format!("fmi2DeSerializeFMUstate: {e}")))
    }
}
