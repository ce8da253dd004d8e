//! What an FMI 2.0 and an FMI 3.0 instance have in common, without any state machine: the
//! values, the model, the time, the preparation of the model in initialization mode, the
//! checks of a value before it is stored, the co-simulation step, the model-exchange calls
//! and the FMU-state snapshots. Each standard's instance (`Instance` here, `fmi3_export`'s
//! for FMI 3.0) checks its own state table first and then calls these; an `Err` is the whole
//! message to log (it names the call), and the caller decides which state follows.

use std::ffi::CString;

use crate::logger::Logger;
use crate::model::{EventInfo, Model};
use crate::snapshot::{Reader, Writer};
use crate::store::{Layout, Slot, Store};
use crate::variables::{Causality, Group, Phase, StoreKind, VarType};

/// Result of an FMI call: fmi2Status and fmi3Status have the same codes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// fmi2OK, fmi3OK.
    Ok,
    /// fmi2Warning, fmi3Warning.
    Warning,
    /// fmi2Discard, fmi3Discard.
    Discard,
    /// fmi2Error, fmi3Error.
    Error,
    /// fmi2Fatal, fmi3Fatal.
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

/// What a read needs computed first in co-simulation ([`Core::refresh`]).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Reads {
    /// A value [`Model::evaluate`] computes (a state derivative).
    pub lazy: bool,
    /// An output [`Model::on_demand`] computes.
    pub on_demand: bool,
}

impl Reads {
    /// Everything.
    pub const ALL: Reads = Reads {
        lazy: true,
        on_demand: true,
    };
}

/// Which interface an instance was instantiated for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Interface {
    /// Model exchange.
    ModelExchange,
    /// Co-simulation.
    CoSimulation,
    /// Scheduled execution (FMI 3.0; no model of this layer provides it: named in messages).
    ScheduledExecution,
}

impl Interface {
    /// The standard's name of the interface.
    pub fn name(self) -> &'static str {
        match self {
            Interface::ModelExchange => "model exchange",
            Interface::CoSimulation => "co-simulation",
            Interface::ScheduledExecution => "scheduled execution",
        }
    }
}

/// The vectors of model exchange an importer reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MeVector {
    /// fmi2GetContinuousStates, fmi3GetContinuousStates.
    States,
    /// fmi2GetDerivatives, fmi3GetContinuousStateDerivatives.
    Derivatives,
    /// fmi2GetEventIndicators, fmi3GetEventIndicators.
    EventIndicators,
    /// fmi2/fmi3GetNominalsOfContinuousStates.
    Nominals,
}

/// A saved FMU state (fmi2GetFMUstate, fmi3GetFMUState): everything an instance changes.
#[derive(Debug, Clone)]
pub struct Snapshot<M: Model> {
    magic: u64,
    /// The state of the standard's state machine (and any flags of its instance), coded by
    /// that standard.
    pub state: u8,
    time: f64,
    accepted_time: f64,
    stop_time: Option<f64>,
    prepared: bool,
    store: Store,
    model: M,
}

impl<M: Model> Snapshot<M> {
    /// Whether this is a snapshot of a layer of the given magic (FMI 2.0 or FMI 3.0).
    pub fn valid(&self, magic: u64) -> bool {
        self.magic == magic
    }
}

/// Version of the serialized FMU state (both standards).
const FORMAT_VERSION: u64 = 3;

/// The part of an instance both standards share.
pub struct Core<M: Model> {
    /// The master's logger.
    pub log: Logger,
    interface: Interface,
    layout: Layout,
    store: Store,
    model: M,
    time: f64,
    /// Model exchange: the time of the last event or completed integrator step, before
    /// which the time may not be set back.
    accepted_time: f64,
    start_time: f64,
    stop_time: Option<f64>,
    /// Whether `prepare` ran since the last change of a value.
    prepared: bool,
    /// Whether the values computed on demand ([`Model::evaluate`]) are stale.
    dirty: bool,
    /// Whether the outputs co-simulation computes when read ([`Model::on_demand`]) are
    /// stale: a step or a restored state since they were computed.
    outputs_stale: bool,
    /// Tunable parameters set while the model runs take effect together at the next step or
    /// read ([`Model::tune`]: one set call per type cannot change them at once): the values
    /// before the first of them, restored if the model refuses the new set.
    tuned_from: Option<Store>,
}

impl<M: Model> Core<M> {
    /// A new instance of the given interface, at the start values.
    pub fn new(log: Logger, interface: Interface) -> Core<M> {
        let layout = Layout::new(M::variables());
        let store = Store::new(&layout);
        Core {
            log,
            interface,
            layout,
            store,
            model: M::new(),
            time: 0.0,
            accepted_time: 0.0,
            start_time: 0.0,
            stop_time: None,
            prepared: false,
            dirty: true,
            outputs_stale: false,
            tuned_from: None,
        }
    }

    /// The interface it was instantiated for.
    pub fn interface(&self) -> Interface {
        self.interface
    }
    /// Current time.
    pub fn time(&self) -> f64 {
        self.time
    }
    /// The start time.
    pub fn start_time(&self) -> f64 {
        self.start_time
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
    /// The model (for the hooks a standard's layer calls itself).
    pub fn model_mut(&mut self) -> &mut M {
        &mut self.model
    }
    /// The model and the values, for the model's hooks.
    pub fn parts(&mut self) -> (&mut M, &mut Store, &Logger) {
        (&mut self.model, &mut self.store, &self.log)
    }

    /// Back to the start values, time 0 (fmi2Reset, fmi3Reset; the instance lets a running model
    /// flush first, [`crate::Instance::free`]).
    pub fn reset(&mut self) {
        self.store = Store::new(&self.layout);
        self.model = M::new();
        self.time = 0.0;
        self.accepted_time = 0.0;
        self.start_time = 0.0;
        self.stop_time = None;
        self.prepared = false;
        self.dirty = true;
        self.outputs_stale = false;
        self.tuned_from = None;
    }

    /// Start and stop time (fmi2SetupExperiment, fmi3EnterInitializationMode).
    pub fn set_experiment(
        &mut self,
        call: &str,
        start: f64,
        stop: Option<f64>,
    ) -> Result<(), String> {
        if !start.is_finite() {
            return Err(format!("{call}: startTime must be finite, got {start}"));
        }
        if let Some(stop) = stop
            && (stop.is_nan() || stop < start)
        {
            return Err(format!(
                "{call}: stopTime {stop} is before startTime {start}"
            ));
        }
        self.start_time = start;
        self.time = start;
        self.stop_time = stop;
        Ok(())
    }

    /// Runs the model's `prepare` on copies (a refusal changes nothing), once per change of
    /// the values.
    pub fn prepare(&mut self, call: &str) -> Result<(), String> {
        if self.prepared {
            return Ok(());
        }
        let mut store = self.store.clone();
        let mut model = self.model.clone();
        model
            .prepare(&mut store, &self.log, self.start_time)
            .map_err(|e| format!("{call}: {e}"))?;
        self.store = store;
        self.model = model;
        self.prepared = true;
        Ok(())
    }

    /// A value changed: before the simulation (`initializing`) the outputs of
    /// initialization mode must be computed again; always the values computed on demand.
    pub fn invalidate(&mut self, initializing: bool) {
        if initializing {
            self.prepared = false;
        }
        self.dirty = true;
    }

    /// Brings the values computed on demand up to date: prepares the model in
    /// initialization mode (`initializing`), then [`Model::evaluate`] if anything changed. In
    /// co-simulation only what is read: [`Model::evaluate`] when `reads.lazy` (a state
    /// derivative), [`Model::on_demand`] when `reads.on_demand`, so that reading the other
    /// outputs after a step costs nothing more.
    pub fn refresh(&mut self, call: &str, initializing: bool, reads: Reads) -> Result<(), String> {
        self.apply_tuned(call)?;
        if initializing {
            self.prepare(call)?;
        }
        if self.interface == Interface::CoSimulation {
            if reads.on_demand && self.outputs_stale {
                let t = self.time;
                self.model.on_demand(&mut self.store, &self.log, t);
                self.outputs_stale = false;
            }
            if !reads.lazy {
                return Ok(());
            }
        }
        if !self.dirty {
            return Ok(());
        }
        let t = self.time;
        self.model
            .evaluate(&mut self.store, t)
            .map_err(|e| format!("{call} at t = {t}: {e}"))?;
        self.dirty = false;
        Ok(())
    }

    /// What reading these scalars of the table (1-based scalar indices) needs computed in
    /// co-simulation.
    pub fn reads(&self, scalars: &[u32]) -> Reads {
        let mut r = Reads::default();
        for s in scalars.iter().filter_map(|&vr| self.layout.slot(vr)) {
            r.lazy |= s.lazy;
            r.on_demand |= s.on_demand;
        }
        r
    }

    /// Whether a value of `group` set in `phase` tunes the model: a parameter set while the
    /// model runs (a tunable one: the variable table allows no other).
    pub fn tunes(group: &Group, phase: Phase) -> bool {
        group.causality == Causality::Parameter && phase == Phase::Simulation
    }

    /// Called before tunable values are stored ([`Core::tunes`]): keeps the values before
    /// them, once until [`Core::apply_tuned`], so that a refusal can restore them.
    pub fn stage_tuning(&mut self) {
        if self.tuned_from.is_none() {
            self.tuned_from = Some(self.store.clone());
        }
    }

    /// Hands the tunable parameters set since the last step or read to the model
    /// ([`Model::tune`]), all at once; if it refuses them, every value set since comes back.
    #[inline]
    pub fn apply_tuned(&mut self, call: &str) -> Result<(), String> {
        if self.tuned_from.is_none() {
            return Ok(()); // every step and read: nothing to hand over
        }
        self.hand_over_tuned(call)
    }

    #[cold]
    fn hand_over_tuned(&mut self, call: &str) -> Result<(), String> {
        let Some(before) = self.tuned_from.take() else {
            return Ok(());
        };
        let t = self.time;
        self.outputs_stale = true;
        self.model
            .tune(&mut self.store, &self.log, t)
            .map_err(|e| {
                self.store = before;
                format!(
                    "{call} at t = {t}: the tunable parameters set since the last step were refused: {e}; the values before them are back"
                )
            })
    }

    /// The end of initialization (fmi2ExitInitializationMode, fmi3ExitInitializationMode):
    /// the model is prepared from the parameters (their checks), the time is the start time,
    /// and a model-exchange instance starts its model exchange.
    pub fn exit_initialization(&mut self, call: &str) -> Result<(), String> {
        self.prepare(call)?;
        self.time = self.start_time;
        self.accepted_time = self.start_time;
        self.dirty = true;
        if self.interface == Interface::ModelExchange {
            let t = self.time;
            self.model
                .start_model_exchange(&mut self.store, &self.log, t)
                .map_err(|e| format!("{call}: {e}"))?;
        }
        Ok(())
    }

    /// fmi2Terminate, fmi3Terminate: the model flushes and closes.
    pub fn terminate(&mut self) {
        self.model.terminate(&mut self.store, &self.log);
    }

    /// The step's arguments are checked: a step size > 0, the current time, the stop time.
    #[inline]
    pub fn check_step(&self, call: &str, t: f64, h: f64) -> Result<(), String> {
        let tol = self.time_tolerance(t);
        let fits = self.stop_time.is_none_or(|stop| t + h <= stop + tol);
        if h > 0.0 && h.is_finite() && t.is_finite() && (t - self.time).abs() <= tol && fits {
            return Ok(());
        }
        self.refuse_step(call, t, h)
    }

    #[cold]
    fn refuse_step(&self, call: &str, t: f64, h: f64) -> Result<(), String> {
        if h.is_nan() || h <= 0.0 || !h.is_finite() {
            return Err(format!(
                "{call}: communicationStepSize must be > 0 and finite, got {h}"
            ));
        }
        let tol = self.time_tolerance(t);
        if !t.is_finite() || (t - self.time).abs() > tol {
            return Err(format!(
                "{call}: currentCommunicationPoint {t} differs from the FMU time {}",
                self.time
            ));
        }
        if let Some(stop) = self.stop_time
            && t + h > stop + tol
        {
            return Err(format!(
                "{call}: the step to {} goes past stopTime {stop}",
                t + h
            ));
        }
        Ok(())
    }

    /// The tolerance of time comparisons around t.
    pub fn time_tolerance(&self, t: f64) -> f64 {
        1e-9 * 1f64.max(t.abs()).max(self.time.abs())
    }

    /// One co-simulation step from t to t + h (arguments checked by [`Core::check_step`]);
    /// a failing step leaves the time and the values unchanged.
    pub fn do_step(&mut self, call: &str, t: f64, h: f64) -> Result<(), String> {
        self.do_step_to(call, t, h, t + h)
    }

    /// [`Core::do_step`] that ends exactly at `end` (= t + h up to rounding: an event time
    /// the step was cut at).
    pub fn do_step_to(&mut self, call: &str, t: f64, h: f64, end: f64) -> Result<(), String> {
        self.apply_tuned(call)?;
        self.model
            .do_step(&mut self.store, &self.log, t, h)
            .map_err(|e| format!("{call} at t = {t}: {e}; the state is unchanged"))?;
        self.time = end;
        self.dirty = true;
        self.outputs_stale = true;
        Ok(())
    }

    /// As [`Core::do_step_to`], ending early at the model's first state event inside the step
    /// ([`Model::do_step_until_event`]); returns the time reached (`end` for a whole step).
    pub fn do_step_until_event(
        &mut self,
        call: &str,
        t: f64,
        h: f64,
        end: f64,
    ) -> Result<f64, String> {
        self.apply_tuned(call)?;
        let reached = self
            .model
            .do_step_until_event(&mut self.store, &self.log, t, h)
            .map_err(|e| format!("{call} at t = {t}: {e}; the state is unchanged"))?;
        self.time = if reached < t + h { reached } else { end };
        self.dirty = true;
        self.outputs_stale = true;
        Ok(self.time)
    }

    // ---- Values

    /// Checks one value before a set: the slot exists, has the storage kind, and may be set
    /// in `phase`; returns the slot. `kind_name` names the standard's type of `kind`
    /// (Real, Float64 …), `state` the state for the message.
    pub fn settable(
        &self,
        call: &str,
        kind: StoreKind,
        vr: u32,
        phase: Phase,
        state: &str,
        kind_name: impl Fn(StoreKind) -> &'static str,
    ) -> Result<Slot, String> {
        let Some(slot) = self.layout.slot(vr) else {
            return Err(format!("{call}: unknown value reference {vr}"));
        };
        let g = &self.layout.groups()[slot.group.0];
        if slot.kind != kind {
            return Err(format!(
                "{call}: {} (value reference {vr}) is a {} variable",
                self.layout.name(vr),
                kind_name(slot.kind)
            ));
        }
        if !g.settable(phase) {
            return Err(not_settable(call, &self.layout.name(vr), g, state));
        }
        Ok(slot)
    }

    /// A Real or Integer value is finite, within the variable's range and, for a choice, one
    /// of its items.
    pub fn check_value(&self, call: &str, vr: u32, v: f64) -> Result<(), String> {
        let slot = self.layout.slot(vr).expect("checked");
        let g = &self.layout.groups()[slot.group.0];
        // The common case first: an unbounded finite Real (the inputs at every step).
        if v.is_finite() && g.min.is_none() && g.max.is_none() && g.ty == VarType::Real {
            return Ok(());
        }
        let name = self.layout.display(vr);
        if !v.is_finite() {
            return Err(format!(
                "{call}: {name} = {v} rejected: values must be finite; the value is unchanged"
            ));
        }
        if let Some(min) = g.min
            && v < min
        {
            return Err(format!(
                "{call}: {name} = {v} is below its minimum {min}; the value is unchanged"
            ));
        }
        if let Some(max) = g.max
            && v > max
        {
            return Err(format!(
                "{call}: {name} = {v} is above its maximum {max}; the value is unchanged"
            ));
        }
        if let VarType::Enumeration(e) = g.ty
            && e.name_of(v as i32).is_none()
        {
            return Err(format!(
                "{call}: {name} = {v} is not an item of {} (1 … {}); the value is unchanged",
                e.name,
                e.items.len()
            ));
        }
        Ok(())
    }

    /// Stores consecutive Reals from `index` in the typed array (a [`crate::store::Span`]).
    #[inline]
    pub fn store_reals(&mut self, index: usize, values: &[f64]) {
        self.store.set_reals_at(index, values);
    }
    /// Stores a Real at its index in the typed array.
    pub fn store_real(&mut self, index: usize, v: f64) {
        self.store.set_real_at(index, v);
    }
    /// Stores an Integer.
    pub fn store_integer(&mut self, index: usize, v: i32) {
        self.store.set_integer_at(index, v);
    }
    /// Stores a Boolean.
    pub fn store_boolean(&mut self, index: usize, v: bool) {
        self.store.set_boolean_at(index, v);
    }
    /// Stores a String.
    pub fn store_string(&mut self, index: usize, v: CString) {
        self.store.set_string_at(index, v);
    }

    // ---- Model exchange

    /// Number of continuous states.
    pub fn states_len(&self) -> usize {
        M::INFO.model_exchange.map_or(0, |m| m.states)
    }
    /// Number of event indicators.
    pub fn indicators_len(&self) -> usize {
        M::INFO.model_exchange.map_or(0, |m| m.event_indicators)
    }

    /// The length of a vector argument is the model's.
    pub fn check_len(&self, call: &str, what: &str, got: usize, want: usize) -> Result<(), String> {
        if got == want {
            Ok(())
        } else {
            Err(format!(
                "{call}: {} has {want} {what}, the call passes {got}",
                M::INFO.name
            ))
        }
    }

    /// fmi2SetTime, fmi3SetTime: a time before the last event or completed integrator step
    /// is refused.
    pub fn set_time(&mut self, call: &str, t: f64) -> Result<(), String> {
        if !t.is_finite() {
            return Err(format!("{call}: time must be finite, got {t}"));
        }
        let tol = 1e-12 * 1f64.max(self.accepted_time.abs());
        if t < self.accepted_time - tol {
            return Err(format!(
                "{call}: time {t} goes back before {}, the last event or completed integrator step",
                self.accepted_time
            ));
        }
        // No check against stopTime: a solver's steps may reach past it and interpolate back.
        self.time = t;
        self.dirty = true;
        Ok(())
    }

    /// fmi2SetContinuousStates, fmi3SetContinuousStates: every value finite, or nothing
    /// changes.
    pub fn set_continuous_states(&mut self, call: &str, x: &[f64]) -> Result<(), String> {
        self.check_len(call, "continuous states", x.len(), self.states_len())?;
        if let Some(k) = x.iter().position(|v| !v.is_finite()) {
            return Err(format!(
                "{call}: state {} = {} rejected: states must be finite; the states are unchanged",
                k + 1,
                x[k]
            ));
        }
        self.model
            .set_states(x)
            .map_err(|e| format!("{call}: {e}"))?;
        self.dirty = true;
        Ok(())
    }

    /// The continuous states, their derivatives, the event indicators or the nominals into
    /// `out` (of the model's length). `initializing`: in initialization mode (the model is
    /// prepared first); `errored`: after an error (the last values, nothing computed).
    pub fn me_vector(
        &mut self,
        call: &str,
        which: MeVector,
        out: &mut [f64],
        initializing: bool,
        errored: bool,
    ) -> Result<(), String> {
        let (what, n) = match which {
            MeVector::EventIndicators => ("event indicators", self.indicators_len()),
            _ => ("continuous states", self.states_len()),
        };
        self.check_len(call, what, out.len(), n)?;
        if which == MeVector::Nominals {
            self.model.nominals(out);
            return Ok(());
        }
        if !errored && which != MeVector::States {
            self.refresh(call, initializing, Reads::ALL)?;
        } else if initializing {
            self.prepare(call)?;
        }
        match which {
            MeVector::States => self.model.states(out),
            MeVector::Derivatives => self.model.derivatives(out),
            _ => self.model.event_indicators(out),
        }
        Ok(())
    }

    /// The importer enters event mode: time may not go back before now.
    pub fn enter_event_mode(&mut self) {
        self.accepted_time = self.time;
    }

    /// One event iteration at the current time (fmi2NewDiscreteStates,
    /// fmi3UpdateDiscreteStates).
    pub fn event_update(&mut self, call: &str) -> Result<EventInfo, String> {
        let t = self.time;
        let info = self
            .model
            .event_update(&mut self.store, &self.log, t)
            .map_err(|e| format!("{call} at t = {t}: {e}"))?;
        self.dirty = true;
        self.accepted_time = t;
        Ok(info)
    }

    /// The integrator accepted a step (fmi2/fmi3CompletedIntegratorStep): whether the model
    /// asks for an event.
    pub fn completed_step(&mut self, call: &str) -> Result<bool, String> {
        self.refresh(call, false, Reads::ALL)?;
        self.accepted_time = self.time;
        let t = self.time;
        Ok(self.model.completed_step(&mut self.store, &self.log, t))
    }

    /// ∂unknowns/∂knowns · seed at the current point (scalar indices of the table); every
    /// index known, every seed finite. `initializing`: the model is prepared first.
    pub fn directional_derivative(
        &mut self,
        call: &str,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        out: &mut [f64],
        initializing: bool,
    ) -> Result<(), String> {
        if !M::INFO.directional_derivatives {
            return Err(format!(
                "{call}: {} does not provide directional derivatives (providesDirectionalDerivative=\"false\")",
                M::INFO.name
            ));
        }
        for vr in unknowns.iter().chain(knowns) {
            if self.layout.slot(*vr).is_none() {
                return Err(format!("{call}: unknown value reference {vr}"));
            }
        }
        if let Some(k) = seed.iter().position(|v| !v.is_finite()) {
            return Err(format!("{call}: dvKnown[{k}] = {} is not finite", seed[k]));
        }
        if initializing {
            self.prepare(call)?;
        }
        let t = self.time;
        self.model
            .directional_derivative(&mut self.store, t, unknowns, knowns, seed, out)
            .map_err(|e| format!("{call}: {e}"))
    }

    // ---- FMU state

    /// A snapshot of everything (fmi2GetFMUstate, fmi3GetFMUState).
    pub fn snapshot(&self, magic: u64, state: u8) -> Snapshot<M> {
        Snapshot {
            magic,
            state,
            time: self.time,
            accepted_time: self.accepted_time,
            stop_time: self.stop_time,
            prepared: self.prepared,
            store: self.store.clone(),
            model: self.model.clone(),
        }
    }

    /// Restores a snapshot (the caller has checked that it belongs to this layer and may be
    /// restored by this instance).
    pub fn restore(&mut self, s: &Snapshot<M>) {
        self.time = s.time;
        self.accepted_time = s.accepted_time;
        self.stop_time = s.stop_time;
        self.prepared = s.prepared;
        self.store = s.store.clone();
        self.model = s.model.clone();
        self.dirty = true;
        self.outputs_stale = true;
        self.tuned_from = None;
    }

    /// The bytes of a snapshot.
    pub fn serialize(&self, s: &Snapshot<M>) -> Vec<u8> {
        let mut w = Writer::default();
        w.u64(s.magic);
        w.u64(FORMAT_VERSION);
        w.bytes(M::INFO.guid.as_bytes());
        w.u8(s.state);
        w.f64(s.time);
        w.f64(s.accepted_time);
        w.bool(s.stop_time.is_some());
        w.f64(s.stop_time.unwrap_or(0.0));
        w.bool(s.prepared);
        s.store.write(&mut w);
        s.model.save(&mut w);
        w.buf
    }

    /// Rebuilds a snapshot from bytes alone: the values (parameters included) come from the
    /// bytes, the model is prepared from those parameters (when the state was saved after
    /// preparation: `simulating(state)` or the prepared flag), then its dynamic state is
    /// loaded. `valid_state` tells the standard's state codes.
    pub fn deserialize(
        &self,
        bytes: &[u8],
        magic: u64,
        valid_state: impl Fn(u8) -> bool,
        simulating: impl Fn(u8) -> bool,
    ) -> Result<Snapshot<M>, String> {
        let mut r = Reader::new(bytes);
        if r.u64()? != magic {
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
        let state = r.u8()?;
        if !valid_state(state) {
            return Err("invalid state byte".into());
        }
        let time = r.f64()?;
        let accepted_time = r.f64()?;
        let has_stop = r.bool()?;
        let stop = r.f64()?;
        let prepared = r.bool()?;
        let mut store = self.store.clone();
        store.read(&mut r)?;
        let mut model = M::new();
        if prepared || simulating(state) {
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
            magic,
            state,
            time,
            accepted_time,
            stop_time: has_stop.then_some(stop),
            prepared,
            store,
            model,
        })
    }
}

/// The message of a variable that may not be set now (both standards).
pub fn not_settable(call: &str, name: &str, g: &Group, state: &str) -> String {
    format!(
        "{call}: {name} has causality {} and variability {}; it cannot be set in state {state}",
        g.causality.xml(),
        g.variability.xml(),
    )
}
