//! The C ABI: the 44 FMI 2.0 functions (common, co-simulation and model exchange) as generic
//! Rust functions over a [`Model`], and the [`export_fmu!`](crate::export_fmu) macro that
//! exports them unmangled for one model.
//!
//! Every entry point validates its pointers and catches panics: a panic becomes fmi2Fatal
//! with a log message, never an abort of the host process.

use std::ffi::{CStr, CString, c_char};
use std::panic::{AssertUnwindSafe, catch_unwind};

use crate::ffi::*;
use crate::instance::{
    Allowed, CANCEL_STEP, FMU_STATE, INPUT_DERIVATIVES, Instance, Interface, OUTPUT_DERIVATIVES,
    STATUS, Snapshot, State, Status,
};

pub use crate::instance::MeVector;
use crate::logger::Logger;
use crate::model::Model;

fn panic_message(p: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = p.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = p.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic".into()
    }
}

unsafe fn cstr<'a>(p: *const c_char) -> Option<&'a str> {
    if p.is_null() {
        None
    } else {
        unsafe { CStr::from_ptr(p) }.to_str().ok()
    }
}

/// Runs `f` on the instance behind `c`, catching panics.
unsafe fn with<M: Model>(
    c: fmi2Component,
    call: &str,
    f: impl FnOnce(&mut Instance<M>) -> Status,
) -> fmi2Status {
    if c.is_null() {
        return fmi2Error;
    }
    let inst = unsafe { &mut *(c as *mut Instance<M>) };
    if inst.state() == State::Fatal {
        inst.log.error(&format!(
            "{call}: the instance is in state Fatal; only fmi2FreeInstance is allowed"
        ));
        return fmi2Error;
    }
    let result = catch_unwind(AssertUnwindSafe(|| f(&mut *inst)));
    match result {
        Ok(s) => s.code(),
        Err(p) => inst
            .fatal(&format!(
                "{call}: internal error (panic: {}); the instance is unusable",
                panic_message(&*p)
            ))
            .code(),
    }
}

unsafe fn slice<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        Some(&[])
    } else if p.is_null() {
        None
    } else {
        Some(unsafe { std::slice::from_raw_parts(p, n) })
    }
}

unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        Some(&mut [])
    } else if p.is_null() {
        None
    } else {
        Some(unsafe { std::slice::from_raw_parts_mut(p, n) })
    }
}

/// fmi2GetTypesPlatform.
pub fn get_types_platform() -> *const c_char {
    c"default".as_ptr()
}

/// fmi2GetVersion.
pub fn get_version() -> *const c_char {
    c"2.0".as_ptr()
}

/// fmi2Instantiate: NULL on a wrong GUID, an interface the model does not have, or a panic.
///
/// # Safety
/// Pointers as the FMI standard specifies (NULL-tolerant).
pub unsafe fn instantiate<M: Model>(
    name: fmi2String,
    fmu_type: fmi2Type,
    guid: fmi2String,
    _resources: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    let r = catch_unwind(|| {
        let callbacks = if functions.is_null() {
            None
        } else {
            Some(unsafe { *functions })
        };
        let logger = callbacks.and_then(|f| f.logger);
        let env = callbacks
            .map(|f| f.componentEnvironment)
            .unwrap_or(core::ptr::null_mut());
        let instance_name = unsafe { cstr(name) }.unwrap_or("");
        let log = Logger::new(
            logger,
            env,
            instance_name,
            logging_on != 0,
            M::INFO.log_categories,
        );
        if instance_name.is_empty() {
            log.error("fmi2Instantiate: instanceName must be a non-empty string");
            return core::ptr::null_mut();
        }
        let interface = match fmu_type {
            t if t == fmi2CoSimulation => Interface::CoSimulation,
            t if t == fmi2ModelExchange && M::INFO.model_exchange.is_some() => {
                Interface::ModelExchange
            }
            _ => {
                log.error(&format!(
                    "fmi2Instantiate: {} does not provide fmuType {fmu_type} ({})",
                    M::INFO.name,
                    if M::INFO.model_exchange.is_some() {
                        "0 = model exchange and 1 = co-simulation are"
                    } else {
                        "it is a co-simulation FMU"
                    }
                ));
                return core::ptr::null_mut();
            }
        };
        let got = unsafe { cstr(guid) };
        if got != Some(M::INFO.guid) {
            log.error(&format!(
                "fmi2Instantiate: GUID {:?} does not match {} ({}); is the modelDescription.xml from another build?",
                got.unwrap_or("NULL"),
                M::INFO.name,
                M::INFO.guid
            ));
            return core::ptr::null_mut();
        }
        Box::into_raw(Box::new(Instance::<M>::with_interface(log, interface))) as fmi2Component
    });
    r.unwrap_or(core::ptr::null_mut())
}

/// fmi2FreeInstance.
///
/// # Safety
/// `c` is NULL or came from [`instantiate`] of the same model and is not used afterwards.
pub unsafe fn free_instance<M: Model>(c: fmi2Component) {
    if c.is_null() {
        return;
    }
    let _ = catch_unwind(|| {
        let mut inst = unsafe { Box::from_raw(c as *mut Instance<M>) };
        if inst.state() != State::Fatal {
            let _ = catch_unwind(AssertUnwindSafe(|| inst.free()));
        }
        drop(inst);
    });
}

/// fmi2SetDebugLogging.
///
/// # Safety
/// FMI pointer rules.
pub unsafe fn set_debug_logging<M: Model>(
    c: fmi2Component,
    on: fmi2Boolean,
    n: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2SetDebugLogging", |inst| {
            let Some(cats) = slice(categories, n) else {
                return inst.fail("fmi2SetDebugLogging: categories is NULL but nCategories > 0");
            };
            let names: Vec<String> = cats
                .iter()
                .map(|p| cstr(*p).unwrap_or("").to_string())
                .collect();
            inst.set_debug_logging(on != 0, &names)
        })
    }
}

/// fmi2SetupExperiment.
///
/// # Safety
/// FMI pointer rules.
pub unsafe fn setup_experiment<M: Model>(
    c: fmi2Component,
    _tol_defined: fmi2Boolean,
    _tol: f64,
    start: f64,
    stop_defined: fmi2Boolean,
    stop: f64,
) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2SetupExperiment", |inst| {
            inst.setup_experiment(start, (stop_defined != 0).then_some(stop))
        })
    }
}

/// fmi2EnterInitializationMode.
///
/// # Safety
/// FMI pointer rules.
pub unsafe fn enter_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2EnterInitializationMode", |inst| {
            inst.enter_initialization()
        })
    }
}

/// fmi2ExitInitializationMode.
///
/// # Safety
/// FMI pointer rules.
pub unsafe fn exit_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2ExitInitializationMode", |inst| {
            inst.exit_initialization()
        })
    }
}

/// fmi2Terminate.
///
/// # Safety
/// FMI pointer rules.
pub unsafe fn terminate<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe { with::<M>(c, "fmi2Terminate", |inst| inst.terminate()) }
}

/// fmi2Reset.
///
/// # Safety
/// FMI pointer rules.
pub unsafe fn reset<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe { with::<M>(c, "fmi2Reset", |inst| inst.reset()) }
}

macro_rules! getter {
    ($fn:ident, $call:literal, $t:ty, $method:ident) => {
        #[doc = concat!($call, ".")]
        ///
        /// # Safety
        /// FMI pointer rules.
        pub unsafe fn $fn<M: Model>(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            n: usize,
            value: *mut $t,
        ) -> fmi2Status {
            unsafe {
                with::<M>(c, $call, |inst| match (slice(vr, n), slice_mut(value, n)) {
                    (Some(vr), Some(out)) => inst.$method(vr, out),
                    _ => inst.fail(concat!($call, ": NULL array with nvr > 0")),
                })
            }
        }
    };
}

getter!(get_real, "fmi2GetReal", fmi2Real, get_real);
getter!(get_integer, "fmi2GetInteger", fmi2Integer, get_integer);
getter!(get_boolean, "fmi2GetBoolean", fmi2Boolean, get_boolean);
getter!(get_string, "fmi2GetString", fmi2String, get_string);

macro_rules! setter {
    ($fn:ident, $call:literal, $t:ty, $method:ident) => {
        #[doc = concat!($call, ".")]
        ///
        /// # Safety
        /// FMI pointer rules.
        pub unsafe fn $fn<M: Model>(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            n: usize,
            value: *const $t,
        ) -> fmi2Status {
            unsafe {
                with::<M>(c, $call, |inst| match (slice(vr, n), slice(value, n)) {
                    (Some(vr), Some(v)) => inst.$method(vr, v),
                    _ => inst.fail(concat!($call, ": NULL array with nvr > 0")),
                })
            }
        }
    };
}

setter!(set_real, "fmi2SetReal", fmi2Real, set_real);
setter!(set_integer, "fmi2SetInteger", fmi2Integer, set_integer);
setter!(set_boolean, "fmi2SetBoolean", fmi2Boolean, set_boolean);

/// fmi2SetString.
///
/// # Safety
/// FMI pointer rules.
pub unsafe fn set_string<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *const fmi2String,
) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2SetString", |inst| {
            match (slice(vr, n), slice(value, n)) {
                (Some(vr), Some(v)) => {
                    let owned: Vec<Option<CString>> = v
                        .iter()
                        .map(|p| {
                            if p.is_null() {
                                None
                            } else {
                                Some(CStr::from_ptr(*p).to_owned())
                            }
                        })
                        .collect();
                    inst.set_string(vr, &owned)
                }
                _ => inst.fail("fmi2SetString: NULL array with nvr > 0"),
            }
        })
    }
}

unsafe fn snapshot_ref<'a, M: Model>(p: fmi2FMUstate) -> Option<&'a mut Snapshot<M>> {
    if p.is_null() {
        return None;
    }
    let s = unsafe { &mut *(p as *mut Snapshot<M>) };
    s.valid().then_some(s)
}

/// fmi2GetFMUstate.
///
/// # Safety
/// FMI pointer rules.
pub unsafe fn get_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2GetFMUstate", |inst| {
            if state.is_null() {
                return inst.fail("fmi2GetFMUstate: FMUstate pointer is NULL");
            }
            let snap = match inst.snapshot() {
                Ok(s) => s,
                Err(st) => return st,
            };
            if (*state).is_null() {
                *state = Box::into_raw(Box::new(snap)) as fmi2FMUstate;
            } else {
                match snapshot_ref::<M>(*state) {
                    Some(existing) => *existing = snap,
                    None => {
                        return inst.fail("fmi2GetFMUstate: *FMUstate is not a state of this FMU");
                    }
                }
            }
            Status::Ok
        })
    }
}

/// fmi2SetFMUstate.
///
/// # Safety
/// FMI pointer rules.
pub unsafe fn set_fmu_state<M: Model>(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2SetFMUstate", |inst| {
            match snapshot_ref::<M>(state) {
                Some(s) => {
                    let s = s.clone();
                    inst.restore(&s)
                }
                None => inst.fail("fmi2SetFMUstate: FMUstate is NULL or not a state of this FMU"),
            }
        })
    }
}

/// fmi2FreeFMUstate.
///
/// # Safety
/// FMI pointer rules.
pub unsafe fn free_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2FreeFMUstate", |inst| {
            if let Err(s) = inst.check("fmi2FreeFMUstate", FMU_STATE) {
                return s;
            }
            if state.is_null() || (*state).is_null() {
                return Status::Ok;
            }
            if snapshot_ref::<M>(*state).is_none() {
                return inst.fail("fmi2FreeFMUstate: *FMUstate is not a state of this FMU");
            }
            drop(Box::from_raw(*state as *mut Snapshot<M>));
            *state = core::ptr::null_mut();
            Status::Ok
        })
    }
}

/// fmi2SerializedFMUstateSize.
///
/// # Safety
/// FMI pointer rules.
pub unsafe fn serialized_fmu_state_size<M: Model>(
    c: fmi2Component,
    state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2SerializedFMUstateSize", |inst| {
            let Some(s) = snapshot_ref::<M>(state) else {
                return inst.fail(
                    "fmi2SerializedFMUstateSize: FMUstate is NULL or not a state of this FMU",
                );
            };
            if size.is_null() {
                return inst.fail("fmi2SerializedFMUstateSize: size is NULL");
            }
            let s = s.clone();
            match inst.serialize(&s) {
                Ok(bytes) => {
                    *size = bytes.len();
                    Status::Ok
                }
                Err(st) => st,
            }
        })
    }
}

/// fmi2SerializeFMUstate.
///
/// # Safety
/// FMI pointer rules.
pub unsafe fn serialize_fmu_state<M: Model>(
    c: fmi2Component,
    state: fmi2FMUstate,
    out: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2SerializeFMUstate", |inst| {
            let Some(s) = snapshot_ref::<M>(state) else {
                return inst
                    .fail("fmi2SerializeFMUstate: FMUstate is NULL or not a state of this FMU");
            };
            let s = s.clone();
            let bytes = match inst.serialize(&s) {
                Ok(b) => b,
                Err(st) => return st,
            };
            if size < bytes.len() || out.is_null() {
                return inst.fail(&format!(
                    "fmi2SerializeFMUstate: buffer of {size} bytes, {} needed",
                    bytes.len()
                ));
            }
            std::ptr::copy_nonoverlapping(bytes.as_ptr(), out as *mut u8, bytes.len());
            Status::Ok
        })
    }
}

/// fmi2DeSerializeFMUstate.
///
/// # Safety
/// FMI pointer rules.
pub unsafe fn deserialize_fmu_state<M: Model>(
    c: fmi2Component,
    bytes: *const fmi2Byte,
    size: usize,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2DeSerializeFMUstate", |inst| {
            let Some(b) = slice(bytes as *const u8, size) else {
                return inst.fail("fmi2DeSerializeFMUstate: serializedState is NULL");
            };
            if state.is_null() {
                return inst.fail("fmi2DeSerializeFMUstate: FMUstate pointer is NULL");
            }
            let snap = match inst.deserialize(b) {
                Ok(s) => s,
                Err(st) => return st,
            };
            match snapshot_ref::<M>(*state) {
                Some(existing) => *existing = snap,
                None => *state = Box::into_raw(Box::new(snap)) as fmi2FMUstate,
            }
            Status::Ok
        })
    }
}

/// A function this layer does not provide: fmi2Error, with the state machine's message when
/// the call is not allowed in the current state, else with `why`.
fn unsupported<M: Model>(
    inst: &mut Instance<M>,
    call: &str,
    allowed: Allowed,
    why: &str,
) -> Status {
    match inst.check(call, allowed) {
        Err(s) => s,
        Ok(()) => inst.fail(&format!("{call}: {why}")),
    }
}

/// fmi2GetDirectionalDerivative.
///
/// # Safety
/// FMI pointer rules.
pub unsafe fn get_directional_derivative<M: Model>(
    c: fmi2Component,
    unknown: *const fmi2ValueReference,
    n_unknown: usize,
    known: *const fmi2ValueReference,
    n_known: usize,
    dv_known: *const fmi2Real,
    dv_unknown: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2GetDirectionalDerivative", |inst| {
            let (Some(u), Some(k), Some(seed), Some(out)) = (
                slice(unknown, n_unknown),
                slice(known, n_known),
                slice(dv_known, n_known),
                slice_mut(dv_unknown, n_unknown),
            ) else {
                return inst.fail("fmi2GetDirectionalDerivative: NULL array with a length > 0");
            };
            inst.directional_derivative(u, k, seed, out)
        })
    }
}

/// fmi2SetTime.
///
/// # Safety
/// FMI pointer rules.
pub unsafe fn set_time<M: Model>(c: fmi2Component, t: fmi2Real) -> fmi2Status {
    unsafe { with::<M>(c, "fmi2SetTime", |inst| inst.set_time(t)) }
}

/// fmi2SetContinuousStates.
///
/// # Safety
/// FMI pointer rules.
pub unsafe fn set_continuous_states<M: Model>(
    c: fmi2Component,
    x: *const fmi2Real,
    nx: usize,
) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2SetContinuousStates", |inst| match slice(x, nx) {
            Some(x) => inst.set_continuous_states(x),
            None => inst.fail("fmi2SetContinuousStates: x is NULL but nx > 0"),
        })
    }
}

/// fmi2GetContinuousStates, fmi2GetDerivatives, fmi2GetEventIndicators,
/// fmi2GetNominalsOfContinuousStates.
///
/// # Safety
/// FMI pointer rules.
pub unsafe fn get_me_vector<M: Model>(
    c: fmi2Component,
    which: MeVector,
    call: &str,
    out: *mut fmi2Real,
    n: usize,
) -> fmi2Status {
    unsafe {
        with::<M>(c, call, |inst| match slice_mut(out, n) {
            Some(out) => inst.get_me_vector(which, out),
            None => inst.fail(&format!("{call}: the array is NULL but its length is {n}")),
        })
    }
}

/// fmi2EnterEventMode.
///
/// # Safety
/// FMI pointer rules.
pub unsafe fn enter_event_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe { with::<M>(c, "fmi2EnterEventMode", |inst| inst.enter_event_mode()) }
}

/// fmi2NewDiscreteStates.
///
/// # Safety
/// FMI pointer rules.
pub unsafe fn new_discrete_states<M: Model>(
    c: fmi2Component,
    info: *mut fmi2EventInfo,
) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2NewDiscreteStates", |inst| {
            if info.is_null() {
                return inst.fail("fmi2NewDiscreteStates: fmi2EventInfo pointer is NULL");
            }
            match inst.new_discrete_states() {
                Ok(e) => {
                    *info = fmi2EventInfo {
                        newDiscreteStatesNeeded: e.new_discrete_states_needed as fmi2Boolean,
                        terminateSimulation: e.terminate_simulation as fmi2Boolean,
                        nominalsOfContinuousStatesChanged: e.nominals_changed as fmi2Boolean,
                        valuesOfContinuousStatesChanged: e.values_changed as fmi2Boolean,
                        nextEventTimeDefined: e.next_event_time.is_some() as fmi2Boolean,
                        nextEventTime: e.next_event_time.unwrap_or(0.0),
                    };
                    Status::Ok
                }
                Err(s) => s,
            }
        })
    }
}

/// fmi2EnterContinuousTimeMode.
///
/// # Safety
/// FMI pointer rules.
pub unsafe fn enter_continuous_time_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2EnterContinuousTimeMode", |inst| {
            inst.enter_continuous_time_mode()
        })
    }
}

/// fmi2CompletedIntegratorStep.
///
/// # Safety
/// FMI pointer rules.
pub unsafe fn completed_integrator_step<M: Model>(
    c: fmi2Component,
    enter_event_mode: *mut fmi2Boolean,
    terminate: *mut fmi2Boolean,
) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2CompletedIntegratorStep", |inst| {
            if enter_event_mode.is_null() || terminate.is_null() {
                return inst.fail(
                    "fmi2CompletedIntegratorStep: enterEventMode or terminateSimulation is NULL",
                );
            }
            match inst.completed_integrator_step() {
                Ok((enter, stop)) => {
                    *enter_event_mode = enter as fmi2Boolean;
                    *terminate = stop as fmi2Boolean;
                    Status::Ok
                }
                Err(s) => s,
            }
        })
    }
}

/// fmi2SetRealInputDerivatives (not supported).
///
/// # Safety
/// FMI pointer rules.
pub unsafe fn set_real_input_derivatives<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2SetRealInputDerivatives", |inst| {
            unsupported(
                inst,
                "fmi2SetRealInputDerivatives",
                INPUT_DERIVATIVES,
                "inputs are held constant over a step (canInterpolateInputs = false)",
            )
        })
    }
}

/// fmi2GetRealOutputDerivatives (not supported).
///
/// # Safety
/// FMI pointer rules.
pub unsafe fn get_real_output_derivatives<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2GetRealOutputDerivatives", |inst| {
            unsupported(
                inst,
                "fmi2GetRealOutputDerivatives",
                OUTPUT_DERIVATIVES,
                "not provided (maxOutputDerivativeOrder = 0)",
            )
        })
    }
}

/// fmi2DoStep.
///
/// # Safety
/// FMI pointer rules.
pub unsafe fn do_step<M: Model>(
    c: fmi2Component,
    t: f64,
    h: f64,
    _no_set_prior: fmi2Boolean,
) -> fmi2Status {
    unsafe { with::<M>(c, "fmi2DoStep", |inst| inst.do_step(t, h)) }
}

/// fmi2CancelStep (steps are synchronous: nothing to cancel).
///
/// # Safety
/// FMI pointer rules.
pub unsafe fn cancel_step<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2CancelStep", |inst| {
            inst.check("fmi2CancelStep", CANCEL_STEP)
                .map_or_else(|s| s, |_| Status::Error)
        })
    }
}

/// fmi2GetStatus: fmi2DoStep never returns fmi2Pending, so there is no status to query.
///
/// # Safety
/// FMI pointer rules.
pub unsafe fn get_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Status,
) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2GetStatus", |inst| {
            if let Err(s) = inst.check("fmi2GetStatus", STATUS) {
                return s;
            }
            if !value.is_null() && kind == fmi2DoStepStatus {
                *value = fmi2OK;
                return Status::Ok;
            }
            Status::Discard
        })
    }
}

/// fmi2GetRealStatus: fmi2LastSuccessfulTime.
///
/// # Safety
/// FMI pointer rules.
pub unsafe fn get_real_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2GetRealStatus", |inst| {
            if let Err(s) = inst.check("fmi2GetRealStatus", STATUS) {
                return s;
            }
            if kind != fmi2LastSuccessfulTime || value.is_null() {
                return Status::Discard;
            }
            match inst.last_successful_time() {
                Ok(t) => {
                    *value = t;
                    Status::Ok
                }
                Err(s) => s,
            }
        })
    }
}

/// fmi2GetIntegerStatus: no integer status kinds exist.
///
/// # Safety
/// FMI pointer rules.
pub unsafe fn get_integer_status<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2GetIntegerStatus", |inst| {
            inst.check("fmi2GetIntegerStatus", STATUS)
                .map_or_else(|s| s, |_| Status::Discard)
        })
    }
}

/// fmi2GetBooleanStatus: fmi2Terminated is always false (the FMU never asks to stop).
///
/// # Safety
/// FMI pointer rules.
pub unsafe fn get_boolean_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2GetBooleanStatus", |inst| {
            if let Err(s) = inst.check("fmi2GetBooleanStatus", STATUS) {
                return s;
            }
            if kind == fmi2Terminated && !value.is_null() {
                *value = 0;
                return Status::Ok;
            }
            Status::Discard
        })
    }
}

/// fmi2GetStringStatus: no pending steps, nothing to report.
///
/// # Safety
/// FMI pointer rules.
pub unsafe fn get_string_status<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe {
        with::<M>(c, "fmi2GetStringStatus", |inst| {
            inst.check("fmi2GetStringStatus", STATUS)
                .map_or_else(|s| s, |_| Status::Discard)
        })
    }
}

/// Exports the 44 FMI 2.0 functions (common, co-simulation, model exchange), unmangled, for
/// one model.
///
/// ```text
/// fmi2_export::export_fmu!(PumaPlant);
/// ```
#[macro_export]
macro_rules! export_fmu {
    ($model:ty) => {
        mod __fmi2_exports {
            #![allow(non_snake_case, clippy::missing_safety_doc)]
            use super::*;
            use $crate::abi;
            use $crate::ffi::*;

            #[unsafe(no_mangle)]
            pub extern "C" fn fmi2GetTypesPlatform() -> *const ::core::ffi::c_char {
                abi::get_types_platform()
            }
            #[unsafe(no_mangle)]
            pub extern "C" fn fmi2GetVersion() -> *const ::core::ffi::c_char {
                abi::get_version()
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetDebugLogging(
                c: fmi2Component,
                on: fmi2Boolean,
                n: usize,
                cats: *const fmi2String,
            ) -> fmi2Status {
                unsafe { abi::set_debug_logging::<$model>(c, on, n, cats) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2Instantiate(
                name: fmi2String,
                ty: fmi2Type,
                guid: fmi2String,
                resources: fmi2String,
                functions: *const fmi2CallbackFunctions,
                visible: fmi2Boolean,
                logging_on: fmi2Boolean,
            ) -> fmi2Component {
                unsafe {
                    abi::instantiate::<$model>(
                        name, ty, guid, resources, functions, visible, logging_on,
                    )
                }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
                unsafe { abi::free_instance::<$model>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetupExperiment(
                c: fmi2Component,
                td: fmi2Boolean,
                tol: fmi2Real,
                start: fmi2Real,
                sd: fmi2Boolean,
                stop: fmi2Real,
            ) -> fmi2Status {
                unsafe { abi::setup_experiment::<$model>(c, td, tol, start, sd, stop) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
                unsafe { abi::enter_initialization_mode::<$model>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
                unsafe { abi::exit_initialization_mode::<$model>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
                unsafe { abi::terminate::<$model>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
                unsafe { abi::reset::<$model>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetReal(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *mut fmi2Real,
            ) -> fmi2Status {
                unsafe { abi::get_real::<$model>(c, vr, n, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetInteger(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *mut fmi2Integer,
            ) -> fmi2Status {
                unsafe { abi::get_integer::<$model>(c, vr, n, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetBoolean(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *mut fmi2Boolean,
            ) -> fmi2Status {
                unsafe { abi::get_boolean::<$model>(c, vr, n, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetString(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *mut fmi2String,
            ) -> fmi2Status {
                unsafe { abi::get_string::<$model>(c, vr, n, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetReal(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *const fmi2Real,
            ) -> fmi2Status {
                unsafe { abi::set_real::<$model>(c, vr, n, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetInteger(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *const fmi2Integer,
            ) -> fmi2Status {
                unsafe { abi::set_integer::<$model>(c, vr, n, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetBoolean(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *const fmi2Boolean,
            ) -> fmi2Status {
                unsafe { abi::set_boolean::<$model>(c, vr, n, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetString(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *const fmi2String,
            ) -> fmi2Status {
                unsafe { abi::set_string::<$model>(c, vr, n, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetFMUstate(
                c: fmi2Component,
                s: *mut fmi2FMUstate,
            ) -> fmi2Status {
                unsafe { abi::get_fmu_state::<$model>(c, s) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetFMUstate(
                c: fmi2Component,
                s: fmi2FMUstate,
            ) -> fmi2Status {
                unsafe { abi::set_fmu_state::<$model>(c, s) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2FreeFMUstate(
                c: fmi2Component,
                s: *mut fmi2FMUstate,
            ) -> fmi2Status {
                unsafe { abi::free_fmu_state::<$model>(c, s) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
                c: fmi2Component,
                s: fmi2FMUstate,
                size: *mut usize,
            ) -> fmi2Status {
                unsafe { abi::serialized_fmu_state_size::<$model>(c, s, size) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SerializeFMUstate(
                c: fmi2Component,
                s: fmi2FMUstate,
                b: *mut fmi2Byte,
                size: usize,
            ) -> fmi2Status {
                unsafe { abi::serialize_fmu_state::<$model>(c, s, b, size) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
                c: fmi2Component,
                b: *const fmi2Byte,
                size: usize,
                s: *mut fmi2FMUstate,
            ) -> fmi2Status {
                unsafe { abi::deserialize_fmu_state::<$model>(c, b, size, s) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
                c: fmi2Component,
                u: *const fmi2ValueReference,
                nu: usize,
                k: *const fmi2ValueReference,
                nk: usize,
                dk: *const fmi2Real,
                du: *mut fmi2Real,
            ) -> fmi2Status {
                unsafe { abi::get_directional_derivative::<$model>(c, u, nu, k, nk, dk, du) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2EnterEventMode(c: fmi2Component) -> fmi2Status {
                unsafe { abi::enter_event_mode::<$model>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2NewDiscreteStates(
                c: fmi2Component,
                info: *mut fmi2EventInfo,
            ) -> fmi2Status {
                unsafe { abi::new_discrete_states::<$model>(c, info) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2EnterContinuousTimeMode(c: fmi2Component) -> fmi2Status {
                unsafe { abi::enter_continuous_time_mode::<$model>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2CompletedIntegratorStep(
                c: fmi2Component,
                _no_set_prior: fmi2Boolean,
                enter: *mut fmi2Boolean,
                stop: *mut fmi2Boolean,
            ) -> fmi2Status {
                unsafe { abi::completed_integrator_step::<$model>(c, enter, stop) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetTime(c: fmi2Component, t: fmi2Real) -> fmi2Status {
                unsafe { abi::set_time::<$model>(c, t) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetContinuousStates(
                c: fmi2Component,
                x: *const fmi2Real,
                nx: usize,
            ) -> fmi2Status {
                unsafe { abi::set_continuous_states::<$model>(c, x, nx) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetDerivatives(
                c: fmi2Component,
                dx: *mut fmi2Real,
                nx: usize,
            ) -> fmi2Status {
                unsafe {
                    abi::get_me_vector::<$model>(
                        c,
                        abi::MeVector::Derivatives,
                        "fmi2GetDerivatives",
                        dx,
                        nx,
                    )
                }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetEventIndicators(
                c: fmi2Component,
                z: *mut fmi2Real,
                ni: usize,
            ) -> fmi2Status {
                unsafe {
                    abi::get_me_vector::<$model>(
                        c,
                        abi::MeVector::EventIndicators,
                        "fmi2GetEventIndicators",
                        z,
                        ni,
                    )
                }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetContinuousStates(
                c: fmi2Component,
                x: *mut fmi2Real,
                nx: usize,
            ) -> fmi2Status {
                unsafe {
                    abi::get_me_vector::<$model>(
                        c,
                        abi::MeVector::States,
                        "fmi2GetContinuousStates",
                        x,
                        nx,
                    )
                }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetNominalsOfContinuousStates(
                c: fmi2Component,
                x: *mut fmi2Real,
                nx: usize,
            ) -> fmi2Status {
                unsafe {
                    abi::get_me_vector::<$model>(
                        c,
                        abi::MeVector::Nominals,
                        "fmi2GetNominalsOfContinuousStates",
                        x,
                        nx,
                    )
                }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
                c: fmi2Component,
                _vr: *const fmi2ValueReference,
                _n: usize,
                _order: *const fmi2Integer,
                _v: *const fmi2Real,
            ) -> fmi2Status {
                unsafe { abi::set_real_input_derivatives::<$model>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
                c: fmi2Component,
                _vr: *const fmi2ValueReference,
                _n: usize,
                _order: *const fmi2Integer,
                _v: *mut fmi2Real,
            ) -> fmi2Status {
                unsafe { abi::get_real_output_derivatives::<$model>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2DoStep(
                c: fmi2Component,
                t: fmi2Real,
                h: fmi2Real,
                no_prior: fmi2Boolean,
            ) -> fmi2Status {
                unsafe { abi::do_step::<$model>(c, t, h, no_prior) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
                unsafe { abi::cancel_step::<$model>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetStatus(
                c: fmi2Component,
                k: fmi2StatusKind,
                v: *mut fmi2Status,
            ) -> fmi2Status {
                unsafe { abi::get_status::<$model>(c, k, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetRealStatus(
                c: fmi2Component,
                k: fmi2StatusKind,
                v: *mut fmi2Real,
            ) -> fmi2Status {
                unsafe { abi::get_real_status::<$model>(c, k, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetIntegerStatus(
                c: fmi2Component,
                _k: fmi2StatusKind,
                _v: *mut fmi2Integer,
            ) -> fmi2Status {
                unsafe { abi::get_integer_status::<$model>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetBooleanStatus(
                c: fmi2Component,
                k: fmi2StatusKind,
                v: *mut fmi2Boolean,
            ) -> fmi2Status {
                unsafe { abi::get_boolean_status::<$model>(c, k, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetStringStatus(
                c: fmi2Component,
                _k: fmi2StatusKind,
                _v: *mut fmi2String,
            ) -> fmi2Status {
                unsafe { abi::get_string_status::<$model>(c) }
            }
        }
        pub use __fmi2_exports::*;
    };
}
