//! One FMU instance: the FMI 2.0 state machine of co-simulation or of model exchange around a
//! [`Model`].
//!
//! Every operation checks that the standard allows it in the current state; a forbidden
//! call returns [`Status::Error`] and logs which call and which state. An fmi2Error moves the
//! instance to the Error state (values stay readable, fmi2SetFMUstate and fmi2Reset recover).
//! A co-simulation instance steps (StepComplete); a model-exchange instance alternates
//! between EventMode and ContinuousTimeMode while the importer integrates its states.

use std::ffi::CString;

use crate::common::Core;
pub use crate::common::{Interface, MeVector, Snapshot, Status};
use crate::logger::Logger;
use crate::model::{EventInfo, Model};
use crate::store::{Layout, Store};
use crate::variables::{Phase, StoreKind};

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
    /// `states` as a bit set (bit `State as u8`): the check of every call.
    mask: u16,
}

impl Allowed {
    const fn new(states: &'static [State], interface: Option<Interface>) -> Allowed {
        let mut mask = 0u16;
        let mut i = 0;
        while i < states.len() {
            mask |= 1 << states[i] as u8;
            i += 1;
        }
        Allowed {
            states,
            interface,
            mask,
        }
    }
    /// A function common to both interfaces, allowed in `states`.
    pub const fn both(states: &'static [State]) -> Allowed {
        Allowed::new(states, None)
    }
    /// A co-simulation function, allowed in `states`.
    pub const fn co_simulation(states: &'static [State]) -> Allowed {
        Allowed::new(states, Some(Interface::CoSimulation))
    }
    /// A model-exchange function, allowed in `states`.
    pub const fn model_exchange(states: &'static [State]) -> Allowed {
        Allowed::new(states, Some(Interface::ModelExchange))
    }
    /// Whether `state` is one of [`Allowed::states`].
    #[inline]
    pub fn allows(&self, state: State) -> bool {
        self.mask & (1 << state as u8) != 0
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

/// The magic of FMI 2.0 FMU states ("FMI2STAT").
pub const SNAPSHOT_MAGIC: u64 = 0x464d_4932_5354_4154;

/// An instance of model `M`: the FMI 2.0 state machine around the shared [`Core`].
pub struct Instance<M: Model> {
    core: Core<M>,
    state: State,
}

impl<M: Model> Instance<M> {
    /// A new co-simulation instance in state Instantiated.
    pub fn new(log: Logger) -> Instance<M> {
        Instance::with_interface(log, Interface::CoSimulation)
    }

    /// A new instance of the given interface in state Instantiated.
    pub fn with_interface(log: Logger, interface: Interface) -> Instance<M> {
        Instance {
            core: Core::new(log, interface),
            state: Instantiated,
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
    /// The layout.
    pub fn layout(&self) -> &Layout {
        self.core.layout()
    }
    /// The model (read-only).
    pub fn model(&self) -> &M {
        self.core.model()
    }

    /// Checks the state for `call`; logs and fails otherwise.
    #[inline]
    pub fn check(&mut self, call: &str, allowed: Allowed) -> Result<(), Status> {
        if allowed.allows(self.state) && allowed.interface.is_none_or(|i| i == self.interface()) {
            return Ok(());
        }
        self.refuse(call, allowed)
    }

    #[cold]
    fn refuse(&mut self, call: &str, allowed: Allowed) -> Result<(), Status> {
        if let Some(interface) = allowed.interface
            && interface != self.interface()
        {
            self.core.log.error(&format!(
                "{call} is a {} function; this instance was instantiated for {}",
                interface.name(),
                self.interface().name(),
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
            self.core.log.error(&format!(
                "{call} is not allowed in state {} ({allowed_in})",
                self.state.name(),
            ));
            // A call in the wrong state does not change the state, except in Fatal.
            Err(Status::Error)
        }
    }

    /// Logs an error and moves to the Error state.
    pub fn fail(&mut self, message: &str) -> Status {
        self.core.log.error(message);
        if self.state != Fatal {
            self.state = Error;
        }
        Status::Error
    }

    /// Marks the instance fatally broken (a panic was caught).
    pub fn fatal(&mut self, message: &str) -> Status {
        self.core
            .log
            .log(crate::logger::Level::Fatal, "logStatusError", message);
        self.state = Fatal;
        Status::Fatal
    }

    fn trace(&self, text: impl FnOnce() -> String) {
        if self.core.log.wants("logFmiCall") {
            self.core
                .log
                .log(crate::logger::Level::Info, "logFmiCall", &text());
        }
    }

    /// The status of a core operation: its error is logged and moves to Error.
    fn done(&mut self, r: Result<(), String>) -> Status {
        match r {
            Ok(()) => Status::Ok,
            Err(e) => self.fail(&e),
        }
    }

    /// fmi2SetDebugLogging.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[String]) -> Status {
        if let Err(s) = self.check("fmi2SetDebugLogging", ANY_BUT_FATAL) {
            return s;
        }
        match self.core.log.configure(on, categories) {
            Ok(()) => Status::Ok,
            Err(e) => {
                self.core.log.error(&format!("fmi2SetDebugLogging: {e}"));
                Status::Error
            }
        }
    }

    /// fmi2SetupExperiment.
    pub fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Status {
        const SETUP: Allowed = Allowed::both(&[Instantiated]);
        if let Err(s) = self.check("fmi2SetupExperiment", SETUP) {
            return s;
        }
        self.trace(|| format!("fmi2SetupExperiment(startTime={start}, stopTime={stop:?})"));
        let r = self.core.set_experiment("fmi2SetupExperiment", start, stop);
        self.done(r)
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

    /// fmi2ExitInitializationMode: validates the parameters (the model's `prepare`).
    pub fn exit_initialization(&mut self) -> Status {
        if let Err(s) = self.check(
            "fmi2ExitInitializationMode",
            Allowed::both(&[Initialization]),
        ) {
            return s;
        }
        self.trace(|| "fmi2ExitInitializationMode()".into());
        if let Err(e) = self.core.exit_initialization("fmi2ExitInitializationMode") {
            return self.fail(&e);
        }
        self.state = match self.interface() {
            Interface::ModelExchange => EventMode,
            _ => StepComplete,
        };
        Status::Ok
    }

    /// fmi2Terminate.
    pub fn terminate(&mut self) -> Status {
        if let Err(s) = self.check("fmi2Terminate", TERMINATE) {
            return s;
        }
        self.trace(|| "fmi2Terminate()".into());
        self.core.terminate();
        self.state = Terminated;
        Status::Ok
    }

    /// Called by fmi2FreeInstance: lets a running model flush.
    pub fn free(&mut self) {
        if matches!(
            self.state,
            StepComplete | StepFailed | Initialization | Error | EventMode | ContinuousTimeMode
        ) {
            self.core.terminate();
        }
    }

    /// fmi2Reset: back to Instantiated with start values.
    pub fn reset(&mut self) -> Status {
        if let Err(s) = self.check("fmi2Reset", ANY_BUT_FATAL) {
            return s;
        }
        self.trace(|| "fmi2Reset()".into());
        self.free();
        self.core.reset();
        self.state = Instantiated;
        Status::Ok
    }

    /// A value changed: outputs of initialization mode must be computed again, and the
    /// values computed on demand. (While stepping, inputs are read by the model at each step.)
    fn invalidate(&mut self) {
        let initializing = matches!(self.state, Instantiated | Initialization);
        self.core.invalidate(initializing);
    }

    /// Brings the values computed on demand up to date for `reads`.
    fn refresh(&mut self, call: &str, reads: crate::common::Reads) -> Status {
        let initializing = self.state == Initialization;
        let r = self.core.refresh(call, initializing, reads);
        self.done(r)
    }

    fn phase(&self) -> Phase {
        match self.state {
            Instantiated => Phase::BeforeInitialization,
            Initialization => Phase::Initialization,
            _ => Phase::Simulation,
        }
    }

    /// Reads values of one storage kind into `out` through `read`, or through `bulk` (from
    /// an index, as many as `out` holds) when `vrs` are a [`crate::store::Span`].
    fn get<T>(
        &mut self,
        call: &str,
        kind: StoreKind,
        vrs: &[u32],
        out: &mut [T],
        read: impl Fn(&Store, usize) -> T,
        bulk: impl Fn(&Store, usize, &mut [T]),
    ) -> Status {
        if let Err(s) = self.check(call, GET) {
            return s;
        }
        // Consecutive value references of one typed array (a vector variable, as masters
        // read them every step): one classification, then a copy.
        let span = (out.len() == vrs.len())
            .then(|| self.layout().span(vrs))
            .flatten()
            .filter(|s| s.kind == kind);
        if self.state != Error {
            let reads = match span {
                Some(s) => crate::common::Reads {
                    lazy: s.lazy,
                    on_demand: s.on_demand,
                },
                None => self.core.reads(vrs),
            };
            let st = self.refresh(call, reads);
            if st != Status::Ok {
                return st;
            }
        }
        if let Some(s) = span {
            bulk(self.core.store(), s.index, out);
            return Status::Ok;
        }
        for (vr, o) in vrs.iter().zip(out.iter_mut()) {
            match self.layout().slot(*vr) {
                Some(slot) if slot.kind == kind => *o = read(self.core.store(), slot.index),
                Some(slot) => {
                    let name = self.layout().name(*vr);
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
        self.get(
            "fmi2GetReal",
            StoreKind::Real,
            vrs,
            out,
            |s, i| s.real_at(i),
            |s, i, out| s.reals_into(i, out),
        )
    }
    /// fmi2GetInteger.
    pub fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> Status {
        self.get(
            "fmi2GetInteger",
            StoreKind::Integer,
            vrs,
            out,
            |s, i| s.integer_at(i),
            |s, i, out| s.integers_into(i, out),
        )
    }
    /// fmi2GetBoolean.
    pub fn get_boolean(&mut self, vrs: &[u32], out: &mut [i32]) -> Status {
        self.get(
            "fmi2GetBoolean",
            StoreKind::Boolean,
            vrs,
            out,
            |s, i| s.boolean_at(i) as i32,
            |s, i, out| s.booleans_into(i, out),
        )
    }
    /// fmi2GetString: pointers stay valid until the next call on this instance.
    pub fn get_string(&mut self, vrs: &[u32], out: &mut [*const core::ffi::c_char]) -> Status {
        let one = |s: &Store, i: usize| s.string_at(i).as_ptr();
        self.get(
            "fmi2GetString",
            StoreKind::String,
            vrs,
            out,
            one,
            |s, i, out: &mut [*const core::ffi::c_char]| {
                for (o, k) in out.iter_mut().zip(i..) {
                    *o = one(s, k);
                }
            },
        )
    }

    /// The common path of the setters: state check, then every value checked (`check`)
    /// before any is stored (`store`), so a refused call changes nothing. A value `plain`
    /// accepts for a plain input ([`crate::store::Slot::plain_input`]: finite Reals) needs no
    /// other check.
    #[allow(clippy::too_many_arguments)]
    fn set<T>(
        &mut self,
        call: &str,
        allowed: Allowed,
        kind: StoreKind,
        vrs: &[u32],
        values: &[T],
        plain: impl Fn(&T) -> bool,
        check: impl Fn(&Core<M>, u32, &T) -> Result<(), String>,
        store: impl Fn(&mut Core<M>, usize, &T),
    ) -> Status {
        if let Err(s) = self.check(call, allowed) {
            return s;
        }
        let phase = self.phase();
        let mut tuning = false;
        for (vr, v) in vrs.iter().zip(values) {
            if self
                .layout()
                .slot(*vr)
                .is_some_and(|s| s.plain_input && s.kind == kind && plain(v))
            {
                continue;
            }
            let r = self
                .core
                .settable(call, kind, *vr, phase, self.state.name(), StoreKind::name)
                .and_then(|slot| {
                    tuning |= Core::<M>::tunes(&self.layout().groups()[slot.group.0], phase);
                    check(&self.core, *vr, v)
                });
            if let Err(e) = r {
                return self.fail(&e);
            }
        }
        // A tunable parameter set while the model runs reaches the model at the next step
        // or read (`Model::tune`); if it refuses, the values before come back.
        if tuning {
            self.core.stage_tuning();
        }
        for (vr, v) in vrs.iter().zip(values) {
            let i = self.layout().slot(*vr).expect("checked").index;
            store(&mut self.core, i, v);
        }
        self.invalidate();
        Status::Ok
    }

    /// fmi2SetReal.
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Status {
        let call = "fmi2SetReal";
        // Consecutive plain inputs (a vector input, as masters set it every step), every
        // value finite: stored at once.
        if values.len() == vrs.len()
            && let Some(s) = self.layout().span(vrs)
            && s.kind == StoreKind::Real
            && s.plain_input
            && values.iter().all(|v| v.is_finite())
        {
            if let Err(st) = self.check(call, SET_REAL) {
                return st;
            }
            self.core.store_reals(s.index, values);
            self.invalidate();
            return Status::Ok;
        }
        self.set(
            call,
            SET_REAL,
            StoreKind::Real,
            vrs,
            values,
            |v| v.is_finite(),
            |c, vr, v| c.check_value(call, vr, *v),
            |c, i, v| c.store_real(i, *v),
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
            |_| false,
            |c, vr, v| c.check_value(call, vr, *v as f64),
            |c, i, v| c.store_integer(i, *v),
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
            |_| false,
            |_, _, _| Ok(()),
            |c, i, v| c.store_boolean(i, *v != 0),
        )
    }

    /// fmi2SetString (a NULL string is refused).
    pub fn set_string(&mut self, vrs: &[u32], values: &[Option<CString>]) -> Status {
        let call = "fmi2SetString";
        let not_null = |c: &Core<M>, vr: u32, v: &Option<CString>| match v {
            Some(_) => Ok(()),
            None => Err(format!(
                "{call}: {} = NULL rejected; the value is unchanged",
                c.layout().name(vr)
            )),
        };
        self.set(
            call,
            SET,
            StoreKind::String,
            vrs,
            values,
            |_| false,
            not_null,
            |c, i, v| c.store_string(i, v.clone().expect("checked")),
        )
    }

    /// fmi2DoStep.
    pub fn do_step(&mut self, t: f64, h: f64) -> Status {
        let call = "fmi2DoStep";
        const DO_STEP: Allowed = Allowed::co_simulation(&[StepComplete]);
        if let Err(s) = self.check(call, DO_STEP) {
            return s;
        }
        self.trace(|| {
            format!("fmi2DoStep(currentCommunicationPoint={t}, communicationStepSize={h})")
        });
        let r = self
            .core
            .check_step(call, t, h)
            .and_then(|()| self.core.do_step(call, t, h));
        self.done(r)
    }

    // ---- Model exchange

    /// fmi2SetTime: a time before the last event or completed integrator step is refused.
    pub fn set_time(&mut self, t: f64) -> Status {
        if let Err(s) = self.check("fmi2SetTime", SET_TIME) {
            return s;
        }
        self.trace(|| format!("fmi2SetTime(time={t})"));
        let r = self.core.set_time("fmi2SetTime", t);
        self.done(r)
    }

    /// fmi2SetContinuousStates: every value finite, or nothing changes.
    pub fn set_continuous_states(&mut self, x: &[f64]) -> Status {
        let call = "fmi2SetContinuousStates";
        if let Err(s) = self.check(call, CONTINUOUS) {
            return s;
        }
        let r = self.core.set_continuous_states(call, x);
        self.done(r)
    }

    /// fmi2GetContinuousStates, fmi2GetDerivatives, fmi2GetEventIndicators,
    /// fmi2GetNominalsOfContinuousStates.
    pub fn get_me_vector(&mut self, which: MeVector, out: &mut [f64]) -> Status {
        let (call, allowed) = match which {
            MeVector::States => ("fmi2GetContinuousStates", ME_GET),
            MeVector::Derivatives => ("fmi2GetDerivatives", ME_GET),
            MeVector::EventIndicators => ("fmi2GetEventIndicators", ME_GET),
            MeVector::Nominals => ("fmi2GetNominalsOfContinuousStates", NOMINALS),
        };
        if let Err(s) = self.check(call, allowed) {
            return s;
        }
        let (initializing, errored) = (self.state == Initialization, self.state == Error);
        let r = self.core.me_vector(call, which, out, initializing, errored);
        self.done(r)
    }

    /// fmi2EnterEventMode.
    pub fn enter_event_mode(&mut self) -> Status {
        if let Err(s) = self.check("fmi2EnterEventMode", ENTER_EVENT_MODE) {
            return s;
        }
        self.trace(|| "fmi2EnterEventMode()".into());
        self.state = EventMode;
        self.core.enter_event_mode();
        Status::Ok
    }

    /// fmi2NewDiscreteStates: one event iteration.
    pub fn new_discrete_states(&mut self) -> Result<EventInfo, Status> {
        self.check("fmi2NewDiscreteStates", EVENT)?;
        self.trace(|| format!("fmi2NewDiscreteStates() at t = {}", self.time()));
        self.core
            .event_update("fmi2NewDiscreteStates")
            .map_err(|e| self.fail(&e))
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
        self.trace(|| format!("fmi2CompletedIntegratorStep() at t = {}", self.time()));
        match self.core.completed_step("fmi2CompletedIntegratorStep") {
            Ok(enter) => Ok((enter, false)),
            Err(e) => Err(self.fail(&e)),
        }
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
        let initializing = self.state == Initialization;
        let r = self
            .core
            .directional_derivative(call, unknowns, knowns, seed, out, initializing);
        self.done(r)
    }

    /// fmi2GetRealStatus(fmi2LastSuccessfulTime) and friends.
    pub fn last_successful_time(&mut self) -> Result<f64, Status> {
        self.check("fmi2GetRealStatus", STATUS)?;
        Ok(self.time())
    }

    /// fmi2GetFMUstate.
    pub fn snapshot(&mut self) -> Result<Snapshot<M>, Status> {
        self.check("fmi2GetFMUstate", FMU_STATE)?;
        Ok(self.core.snapshot(SNAPSHOT_MAGIC, self.state.byte()))
    }

    /// fmi2SetFMUstate.
    pub fn restore(&mut self, s: &Snapshot<M>) -> Status {
        if let Err(st) = self.check("fmi2SetFMUstate", FMU_STATE) {
            return st;
        }
        let Some(state) = s
            .valid(SNAPSHOT_MAGIC)
            .then(|| State::from_byte(s.state))
            .flatten()
        else {
            return self.fail("fmi2SetFMUstate: the state was not created by this FMU");
        };
        if matches!(state, StepComplete | StepFailed)
            != (self.interface() == Interface::CoSimulation)
            && matches!(
                state,
                StepComplete | StepFailed | EventMode | ContinuousTimeMode
            )
        {
            return self.fail(&format!(
                "fmi2SetFMUstate: the state was saved in {} by an instance of the other interface",
                state.name()
            ));
        }
        self.state = state;
        self.core.restore(s);
        Status::Ok
    }

    /// fmi2SerializeFMUstate's bytes.
    pub fn serialize(&mut self, s: &Snapshot<M>) -> Result<Vec<u8>, Status> {
        self.check("fmi2SerializeFMUstate", FMU_STATE)?;
        Ok(self.core.serialize(s))
    }

    /// fmi2DeSerializeFMUstate: rebuilds a snapshot from bytes alone: the values (parameters
    /// included) come from the bytes, the model is prepared from those parameters, then its
    /// dynamic state is loaded.
    pub fn deserialize(&mut self, bytes: &[u8]) -> Result<Snapshot<M>, Status> {
        self.check("fmi2DeSerializeFMUstate", FMU_STATE)?;
        self.core
            .deserialize(
                bytes,
                SNAPSHOT_MAGIC,
                |b| State::from_byte(b).is_some(),
                |b| !matches!(State::from_byte(b), Some(Instantiated | Initialization)),
            )
            .map_err(|e| self.fail(&format!("fmi2DeSerializeFMUstate: {e}")))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_tables_bit_set_is_its_list_of_states() {
        let all: Vec<State> = (0..=u8::MAX).filter_map(State::from_byte).collect();
        assert_eq!(all.len(), 9);
        for (n, table) in [
            GET,
            DIRECTIONAL,
            SET_REAL,
            SET,
            INPUT_DERIVATIVES,
            STATUS,
            OUTPUT_DERIVATIVES,
            CANCEL_STEP,
            FMU_STATE,
            ANY_BUT_FATAL,
            TERMINATE,
            SET_TIME,
            ENTER_EVENT_MODE,
            EVENT,
            CONTINUOUS,
            ME_GET,
            NOMINALS,
        ]
        .iter()
        .enumerate()
        {
            for &s in &all {
                assert_eq!(
                    table.allows(s),
                    table.states.contains(&s),
                    "table {n}, {}",
                    s.name()
                );
            }
        }
    }
}
