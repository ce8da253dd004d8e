//! One FMU instance: the FMI 2.0 co-simulation state machine around a [`Model`].
//!
//! Every operation checks that the standard allows it in the current state; a forbidden
//! call returns [`Status::Error`] and logs which call and which state. An fmi2Error moves the
//! instance to the Error state (values stay readable, fmi2SetFMUstate and fmi2Reset recover).

use std::ffi::CString;

use crate::logger::Logger;
use crate::model::Model;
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

/// The states of FMI 2.0 co-simulation (figure 4.1 of the standard).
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
            _ => return None,
        })
    }
}

use State::*;

/// Which states allow a call.
#[derive(Debug, Clone, Copy)]
pub struct Allowed(pub &'static [State]);

// The tables below are the co-simulation state table of FMI 2.0 (section 4.2.4), restricted
// to the states this layer has: fmi2DoStep never returns fmi2Pending, so StepInProgress and
// StepCanceled never occur.

/// fmi2GetReal/Integer/Boolean/String; fmi2GetDirectionalDerivative.
pub const GET: Allowed = Allowed(&[Initialization, StepComplete, StepFailed, Terminated, Error]);
/// fmi2SetReal/Integer/Boolean/String; fmi2SetRealInputDerivatives.
pub const SET: Allowed = Allowed(&[Instantiated, Initialization, StepComplete]);
/// fmi2GetStatus, fmi2GetRealStatus, fmi2GetIntegerStatus, fmi2GetBooleanStatus,
/// fmi2GetStringStatus (neither in initialization mode nor after an fmi2Error).
pub const STATUS: Allowed = Allowed(&[StepComplete, StepFailed, Terminated]);
/// fmi2GetRealOutputDerivatives.
pub const OUTPUT_DERIVATIVES: Allowed = Allowed(&[StepComplete, StepFailed, Terminated, Error]);
/// fmi2CancelStep: only while an asynchronous step is in progress, which never happens here.
pub const CANCEL_STEP: Allowed = Allowed(&[]);
/// fmi2GetFMUstate, fmi2SetFMUstate, fmi2FreeFMUstate and the serialization functions.
pub const FMU_STATE: Allowed = Allowed(&[
    Instantiated,
    Initialization,
    StepComplete,
    StepFailed,
    Terminated,
    Error,
]);
/// fmi2Reset and fmi2SetDebugLogging.
pub const ANY_BUT_FATAL: Allowed = Allowed(&[
    Instantiated,
    Initialization,
    StepComplete,
    StepFailed,
    Terminated,
    Error,
]);

/// A snapshot for fmi2GetFMUstate.
#[derive(Debug, Clone)]
pub struct Snapshot<M: Model> {
    magic: u64,
    state: State,
    time: f64,
    stop_time: Option<f64>,
    prepared: bool,
    store: Store,
    model: M,
}

const SNAPSHOT_MAGIC: u64 = 0x464d_4932_5354_4154; // "FMI2STAT"
const FORMAT_VERSION: u64 = 1;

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
    layout: Layout,
    store: Store,
    model: M,
    state: State,
    time: f64,
    start_time: f64,
    stop_time: Option<f64>,
    /// Whether `prepare` ran since the last change of a value.
    prepared: bool,
}

impl<M: Model> Instance<M> {
    /// A new instance in state Instantiated.
    pub fn new(log: Logger) -> Instance<M> {
        let layout = Layout::new(M::variables());
        let store = Store::new(&layout);
        Instance {
            log,
            layout,
            store,
            model: M::new(),
            state: Instantiated,
            time: 0.0,
            start_time: 0.0,
            stop_time: None,
            prepared: false,
        }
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
        if allowed.0.contains(&self.state) {
            Ok(())
        } else {
            let names: Vec<_> = allowed.0.iter().map(|s| s.name()).collect();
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
        if let Err(s) = self.check("fmi2SetupExperiment", Allowed(&[Instantiated])) {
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
        if let Err(s) = self.check("fmi2EnterInitializationMode", Allowed(&[Instantiated])) {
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
        if let Err(s) = self.check("fmi2ExitInitializationMode", Allowed(&[Initialization])) {
            return s;
        }
        self.trace(|| "fmi2ExitInitializationMode()".into());
        let st = self.prepare("fmi2ExitInitializationMode");
        if st == Status::Ok {
            self.state = StepComplete;
            self.time = self.start_time;
        }
        st
    }

    /// fmi2Terminate.
    pub fn terminate(&mut self) -> Status {
        if let Err(s) = self.check("fmi2Terminate", Allowed(&[StepComplete, StepFailed])) {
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
            StepComplete | StepFailed | Initialization | Error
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
        self.start_time = 0.0;
        self.stop_time = None;
        self.invalidate();
        Status::Ok
    }

    /// A value changed: outputs of initialization mode must be computed again. (While
    /// stepping, inputs are read by the model at each step; nothing is invalidated.)
    fn invalidate(&mut self) {
        if matches!(self.state, Instantiated | Initialization) {
            self.prepared = false;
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
        if self.state == Initialization {
            let st = self.prepare(call);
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
    fn set<T>(
        &mut self,
        call: &str,
        kind: StoreKind,
        vrs: &[u32],
        values: &[T],
        check: impl Fn(&mut Self, u32, &T) -> Result<(), Status>,
        store: impl Fn(&mut Store, usize, &T),
    ) -> Status {
        if let Err(s) = self.check(call, SET) {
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
        self.set(call, StoreKind::String, vrs, values, not_null, |s, i, v| {
            s.set_string_at(i, v.clone().expect("checked"))
        })
    }

    /// fmi2DoStep.
    pub fn do_step(&mut self, t: f64, h: f64) -> Status {
        if let Err(s) = self.check("fmi2DoStep", Allowed(&[StepComplete])) {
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
                Status::Ok
            }
            Err(e) => self.fail(&format!(
                "fmi2DoStep at t = {t}: {e}; the state is unchanged"
            )),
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
        self.state = s.state;
        self.time = s.time;
        self.stop_time = s.stop_time;
        self.prepared = s.prepared;
        self.store = s.store.clone();
        self.model = s.model.clone();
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
                stop_time: has_stop.then_some(stop),
                prepared,
                store,
                model,
            })
        })();
        parsed.map_err(|e| self.fail(&format!("fmi2DeSerializeFMUstate: {e}")))
    }
}
