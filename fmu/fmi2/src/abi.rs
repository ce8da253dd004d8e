//! The C ABI: the 44 FMI 2.0 functions (common, co-simulation and model exchange), each
//! written once in [`export_fmu!`](crate::export_fmu) — its C signature and its body, which
//! converts the C arguments (the guard of [`crate::guard`]: NULL pointers, panics) and calls
//! the [`Instance`] — plus the helpers those bodies share.
//!
//! Every entry point validates its pointers and catches panics: a panic becomes fmi2Fatal
//! with a log message, never an abort of the host process.

use std::ffi::{CStr, CString};

use crate::Status;
use crate::ffi::*;
use crate::guard::{self, Guarded, cstr};
use crate::instance::{Allowed, FMU_STATE, Instance, Interface, SNAPSHOT_MAGIC, Snapshot, State};
use crate::logger::Logger;
use crate::model::Model;
use crate::states::{FmuStates, Names};

impl<M: Model> FmuStates for Instance<M> {
    type M = M;
    const MAGIC: u64 = SNAPSHOT_MAGIC;
    const NAMES: Names = Names {
        get: "fmi2GetFMUstate",
        free: "fmi2FreeFMUstate",
        deserialize: "fmi2DeSerializeFMUstate",
        state: "FMUstate",
    };
    fn snapshot(&mut self) -> Result<Snapshot<M>, Status> {
        Instance::snapshot(self)
    }
    fn serialize(&mut self, s: &Snapshot<M>) -> Result<Vec<u8>, Status> {
        Instance::serialize(self, s)
    }
    fn deserialize(&mut self, bytes: &[u8]) -> Result<Snapshot<M>, Status> {
        Instance::deserialize(self, bytes)
    }
    fn check_free(&mut self) -> Result<(), Status> {
        self.check("fmi2FreeFMUstate", FMU_STATE)
    }
    fn fail(&mut self, message: &str) -> Status {
        Instance::fail(self, message)
    }
}

impl<M: Model> Guarded for Instance<M> {
    fn is_fatal(&self) -> bool {
        self.state() == State::Fatal
    }
    fn refuse_fatal(&mut self, call: &str) {
        self.log().error(&format!(
            "{call}: the instance is in state Fatal; only fmi2FreeInstance is allowed"
        ));
    }
    fn fatal(&mut self, message: &str) -> Status {
        Instance::fatal(self, message)
    }
}

/// Runs `f` on the FMI 2.0 instance behind `c` (see [`guard::with`]).
///
/// # Safety
/// `c` is NULL or came from fmi2Instantiate of model `M`.
pub unsafe fn with<M: Model>(
    c: fmi2Component,
    call: &str,
    f: impl FnOnce(&mut Instance<M>) -> Status,
) -> fmi2Status {
    unsafe { guard::with::<Instance<M>>(c, call, f) }
}

/// fmi2Instantiate: NULL on a wrong GUID, an interface the model does not have, or a panic.
///
/// # Safety
/// Pointers as the FMI standard specifies (NULL-tolerant).
pub unsafe fn instantiate<M: Model>(
    name: fmi2String,
    fmu_type: fmi2Type,
    guid: fmi2String,
    functions: *const fmi2CallbackFunctions,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    let r = std::panic::catch_unwind(|| {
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

/// Reads the values of `n` value references with `get` (NULL arrays refused).
///
/// # Safety
/// FMI pointer rules.
pub unsafe fn get<M: Model, T>(
    c: fmi2Component,
    call: &'static str,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *mut T,
    get: impl FnOnce(&mut Instance<M>, &[u32], &mut [T]) -> Status,
) -> fmi2Status {
    unsafe {
        with::<M>(c, call, |inst| {
            match (guard::slice(vr, n), guard::slice_mut(value, n)) {
                (Some(vr), Some(out)) => get(inst, vr, out),
                _ => inst.fail(&format!("{call}: NULL array with nvr > 0")),
            }
        })
    }
}

/// Sets the values of `n` value references with `set` (NULL arrays refused).
///
/// # Safety
/// FMI pointer rules.
pub unsafe fn set<M: Model, T>(
    c: fmi2Component,
    call: &'static str,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *const T,
    set: impl FnOnce(&mut Instance<M>, &[u32], &[T]) -> Status,
) -> fmi2Status {
    unsafe {
        with::<M>(c, call, |inst| {
            match (guard::slice(vr, n), guard::slice(value, n)) {
                (Some(vr), Some(v)) => set(inst, vr, v),
                _ => inst.fail(&format!("{call}: NULL array with nvr > 0")),
            }
        })
    }
}

/// fmi2SetString's values, copied (NULL entries kept as None, refused by the instance).
///
/// # Safety
/// Every non-NULL entry is a NUL-terminated string.
pub unsafe fn owned_strings(v: &[fmi2String]) -> Vec<Option<CString>> {
    v.iter()
        .map(|p| (!p.is_null()).then(|| unsafe { CStr::from_ptr(*p) }.to_owned()))
        .collect()
}

/// A function this layer does not provide: fmi2Error, with the state machine's message when
/// the call is not allowed in the current state, else with `why`.
pub fn unsupported<M: Model>(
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

/// A status query (fmi2GetStatus and friends) allowed now: `answer` gives the status.
pub fn status_query<M: Model>(
    inst: &mut Instance<M>,
    call: &str,
    answer: impl FnOnce(&mut Instance<M>) -> Status,
) -> Status {
    match inst.check(call, crate::instance::STATUS) {
        Err(s) => s,
        Ok(()) => answer(inst),
    }
}

/// Exports the 44 FMI 2.0 functions (common, co-simulation, model exchange), unmangled, for
/// one model: each function's C signature and body, once.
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
            use $crate::abi::{self, with};
            use $crate::ffi::*;
            use $crate::guard::{slice, slice_mut, strings};
            use $crate::states;
            use $crate::instance::{self as i, MeVector};
            use $crate::Status;
            use ::core::ffi::c_char;

            type M = $model;

            // ---- Common functions

            #[unsafe(no_mangle)]
            pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
                c"default".as_ptr()
            }
            #[unsafe(no_mangle)]
            pub extern "C" fn fmi2GetVersion() -> *const c_char {
                c"2.0".as_ptr()
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetDebugLogging(
                c: fmi2Component,
                on: fmi2Boolean,
                n: usize,
                categories: *const fmi2String,
            ) -> fmi2Status {
                unsafe {
                    with::<M>(c, "fmi2SetDebugLogging", |inst| match slice(categories, n) {
                        Some(cats) => inst.set_debug_logging(on != 0, &strings(cats)),
                        None => inst.fail("fmi2SetDebugLogging: categories is NULL but nCategories > 0"),
                    })
                }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2Instantiate(
                name: fmi2String,
                ty: fmi2Type,
                guid: fmi2String,
                _resources: fmi2String,
                functions: *const fmi2CallbackFunctions,
                _visible: fmi2Boolean,
                logging_on: fmi2Boolean,
            ) -> fmi2Component {
                unsafe { abi::instantiate::<M>(name, ty, guid, functions, logging_on) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
                unsafe { $crate::guard::free::<$crate::Instance<M>>(c, |inst| inst.free()) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetupExperiment(
                c: fmi2Component,
                _tolerance_defined: fmi2Boolean,
                _tolerance: fmi2Real,
                start: fmi2Real,
                stop_defined: fmi2Boolean,
                stop: fmi2Real,
            ) -> fmi2Status {
                unsafe {
                    with::<M>(c, "fmi2SetupExperiment", |inst| {
                        inst.setup_experiment(start, (stop_defined != 0).then_some(stop))
                    })
                }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
                unsafe { with::<M>(c, "fmi2EnterInitializationMode", |inst| inst.enter_initialization()) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
                unsafe { with::<M>(c, "fmi2ExitInitializationMode", |inst| inst.exit_initialization()) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
                unsafe { with::<M>(c, "fmi2Terminate", |inst| inst.terminate()) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
                unsafe { with::<M>(c, "fmi2Reset", |inst| inst.reset()) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetReal(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *mut fmi2Real,
            ) -> fmi2Status {
                unsafe { abi::get::<M, _>(c, "fmi2GetReal", vr, n, v, |i, vr, out| i.get_real(vr, out)) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetInteger(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *mut fmi2Integer,
            ) -> fmi2Status {
                unsafe { abi::get::<M, _>(c, "fmi2GetInteger", vr, n, v, |i, vr, out| i.get_integer(vr, out)) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetBoolean(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *mut fmi2Boolean,
            ) -> fmi2Status {
                unsafe { abi::get::<M, _>(c, "fmi2GetBoolean", vr, n, v, |i, vr, out| i.get_boolean(vr, out)) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetString(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *mut fmi2String,
            ) -> fmi2Status {
                unsafe { abi::get::<M, _>(c, "fmi2GetString", vr, n, v, |i, vr, out| i.get_string(vr, out)) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetReal(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *const fmi2Real,
            ) -> fmi2Status {
                unsafe { abi::set::<M, _>(c, "fmi2SetReal", vr, n, v, |i, vr, v| i.set_real(vr, v)) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetInteger(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *const fmi2Integer,
            ) -> fmi2Status {
                unsafe { abi::set::<M, _>(c, "fmi2SetInteger", vr, n, v, |i, vr, v| i.set_integer(vr, v)) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetBoolean(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *const fmi2Boolean,
            ) -> fmi2Status {
                unsafe { abi::set::<M, _>(c, "fmi2SetBoolean", vr, n, v, |i, vr, v| i.set_boolean(vr, v)) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetString(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *const fmi2String,
            ) -> fmi2Status {
                unsafe {
                    abi::set::<M, _>(c, "fmi2SetString", vr, n, v, |i, vr, v| {
                        i.set_string(vr, &abi::owned_strings(v))
                    })
                }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetFMUstate(
                c: fmi2Component,
                s: *mut fmi2FMUstate,
            ) -> fmi2Status {
                unsafe { with::<M>(c, "fmi2GetFMUstate", |inst| states::get(inst, s)) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetFMUstate(
                c: fmi2Component,
                s: fmi2FMUstate,
            ) -> fmi2Status {
                unsafe {
                    with::<M>(c, "fmi2SetFMUstate", |inst| match states::cloned(inst, "fmi2SetFMUstate", s) {
                        Ok(s) => inst.restore(&s),
                        Err(st) => st,
                    })
                }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2FreeFMUstate(
                c: fmi2Component,
                s: *mut fmi2FMUstate,
            ) -> fmi2Status {
                unsafe { with::<M>(c, "fmi2FreeFMUstate", |inst| states::free(inst, s)) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
                c: fmi2Component,
                s: fmi2FMUstate,
                size: *mut usize,
            ) -> fmi2Status {
                let call = "fmi2SerializedFMUstateSize";
                unsafe {
                    with::<M>(c, call, |inst| {
                        if states::snapshot_ref::<$crate::Instance<M>>(s).is_some() && size.is_null() {
                            return inst.fail("fmi2SerializedFMUstateSize: size is NULL");
                        }
                        match states::serialized(inst, call, s) {
                            Ok(bytes) => {
                                *size = bytes.len();
                                Status::Ok
                            }
                            Err(st) => st,
                        }
                    })
                }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SerializeFMUstate(
                c: fmi2Component,
                s: fmi2FMUstate,
                out: *mut fmi2Byte,
                size: usize,
            ) -> fmi2Status {
                let call = "fmi2SerializeFMUstate";
                unsafe {
                    with::<M>(c, call, |inst| match states::serialized(inst, call, s) {
                        Ok(bytes) if size >= bytes.len() && !out.is_null() => {
                            ::std::ptr::copy_nonoverlapping(bytes.as_ptr(), out as *mut u8, bytes.len());
                            Status::Ok
                        }
                        Ok(bytes) => inst.fail(&format!(
                            "{call}: buffer of {size} bytes, {} needed",
                            bytes.len()
                        )),
                        Err(st) => st,
                    })
                }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
                c: fmi2Component,
                bytes: *const fmi2Byte,
                size: usize,
                s: *mut fmi2FMUstate,
            ) -> fmi2Status {
                unsafe {
                    with::<M>(c, "fmi2DeSerializeFMUstate", |inst| {
                        states::deserialize(inst, bytes as *const u8, size, s)
                    })
                }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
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
                        match (
                            slice(unknown, n_unknown),
                            slice(known, n_known),
                            slice(dv_known, n_known),
                            slice_mut(dv_unknown, n_unknown),
                        ) {
                            (Some(u), Some(k), Some(seed), Some(out)) => {
                                inst.directional_derivative(u, k, seed, out)
                            }
                            _ => inst.fail("fmi2GetDirectionalDerivative: NULL array with a length > 0"),
                        }
                    })
                }
            }

            // ---- Model exchange

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2EnterEventMode(c: fmi2Component) -> fmi2Status {
                unsafe { with::<M>(c, "fmi2EnterEventMode", |inst| inst.enter_event_mode()) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2NewDiscreteStates(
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
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2EnterContinuousTimeMode(c: fmi2Component) -> fmi2Status {
                unsafe { with::<M>(c, "fmi2EnterContinuousTimeMode", |inst| inst.enter_continuous_time_mode()) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2CompletedIntegratorStep(
                c: fmi2Component,
                _no_set_prior: fmi2Boolean,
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
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetTime(c: fmi2Component, t: fmi2Real) -> fmi2Status {
                unsafe { with::<M>(c, "fmi2SetTime", |inst| inst.set_time(t)) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetContinuousStates(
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
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetDerivatives(
                c: fmi2Component,
                dx: *mut fmi2Real,
                nx: usize,
            ) -> fmi2Status {
                unsafe { abi::me_vector::<M>(c, MeVector::Derivatives, "fmi2GetDerivatives", dx, nx) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetEventIndicators(
                c: fmi2Component,
                z: *mut fmi2Real,
                ni: usize,
            ) -> fmi2Status {
                unsafe { abi::me_vector::<M>(c, MeVector::EventIndicators, "fmi2GetEventIndicators", z, ni) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetContinuousStates(
                c: fmi2Component,
                x: *mut fmi2Real,
                nx: usize,
            ) -> fmi2Status {
                unsafe { abi::me_vector::<M>(c, MeVector::States, "fmi2GetContinuousStates", x, nx) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetNominalsOfContinuousStates(
                c: fmi2Component,
                x: *mut fmi2Real,
                nx: usize,
            ) -> fmi2Status {
                unsafe {
                    abi::me_vector::<M>(c, MeVector::Nominals, "fmi2GetNominalsOfContinuousStates", x, nx)
                }
            }

            // ---- Co-simulation

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
                c: fmi2Component,
                _vr: *const fmi2ValueReference,
                _n: usize,
                _order: *const fmi2Integer,
                _v: *const fmi2Real,
            ) -> fmi2Status {
                let call = "fmi2SetRealInputDerivatives";
                unsafe {
                    with::<M>(c, call, |inst| {
                        abi::unsupported(
                            inst,
                            call,
                            i::INPUT_DERIVATIVES,
                            "inputs are held constant over a step (canInterpolateInputs = false)",
                        )
                    })
                }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
                c: fmi2Component,
                _vr: *const fmi2ValueReference,
                _n: usize,
                _order: *const fmi2Integer,
                _v: *mut fmi2Real,
            ) -> fmi2Status {
                let call = "fmi2GetRealOutputDerivatives";
                unsafe {
                    with::<M>(c, call, |inst| {
                        abi::unsupported(inst, call, i::OUTPUT_DERIVATIVES, "not provided (maxOutputDerivativeOrder = 0)")
                    })
                }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2DoStep(
                c: fmi2Component,
                t: fmi2Real,
                h: fmi2Real,
                _no_set_prior: fmi2Boolean,
            ) -> fmi2Status {
                unsafe { with::<M>(c, "fmi2DoStep", |inst| inst.do_step(t, h)) }
            }
            /// Steps are synchronous: there is never a step to cancel.
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
                unsafe {
                    with::<M>(c, "fmi2CancelStep", |inst| {
                        inst.check("fmi2CancelStep", i::CANCEL_STEP)
                            .map_or_else(|s| s, |_| Status::Error)
                    })
                }
            }
            /// fmi2DoStep never returns fmi2Pending: the only status is that of the last step.
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetStatus(
                c: fmi2Component,
                kind: fmi2StatusKind,
                value: *mut fmi2Status,
            ) -> fmi2Status {
                unsafe {
                    with::<M>(c, "fmi2GetStatus", |inst| {
                        abi::status_query(inst, "fmi2GetStatus", |_| {
                            if !value.is_null() && kind == fmi2DoStepStatus {
                                *value = fmi2OK;
                                return Status::Ok;
                            }
                            Status::Discard
                        })
                    })
                }
            }
            /// fmi2LastSuccessfulTime.
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetRealStatus(
                c: fmi2Component,
                kind: fmi2StatusKind,
                value: *mut fmi2Real,
            ) -> fmi2Status {
                unsafe {
                    with::<M>(c, "fmi2GetRealStatus", |inst| {
                        abi::status_query(inst, "fmi2GetRealStatus", |inst| {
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
                    })
                }
            }
            /// No integer status kinds exist.
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetIntegerStatus(
                c: fmi2Component,
                _kind: fmi2StatusKind,
                _value: *mut fmi2Integer,
            ) -> fmi2Status {
                unsafe {
                    with::<M>(c, "fmi2GetIntegerStatus", |inst| {
                        abi::status_query(inst, "fmi2GetIntegerStatus", |_| Status::Discard)
                    })
                }
            }
            /// fmi2Terminated is always false (the FMU never asks to stop).
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetBooleanStatus(
                c: fmi2Component,
                kind: fmi2StatusKind,
                value: *mut fmi2Boolean,
            ) -> fmi2Status {
                unsafe {
                    with::<M>(c, "fmi2GetBooleanStatus", |inst| {
                        abi::status_query(inst, "fmi2GetBooleanStatus", |_| {
                            if kind == fmi2Terminated && !value.is_null() {
                                *value = 0;
                                return Status::Ok;
                            }
                            Status::Discard
                        })
                    })
                }
            }
            /// No pending steps, nothing to report.
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetStringStatus(
                c: fmi2Component,
                _kind: fmi2StatusKind,
                _value: *mut fmi2String,
            ) -> fmi2Status {
                unsafe {
                    with::<M>(c, "fmi2GetStringStatus", |inst| {
                        abi::status_query(inst, "fmi2GetStringStatus", |_| Status::Discard)
                    })
                }
            }
        }
        pub use __fmi2_exports::*;
    };
}

/// fmi2GetContinuousStates, fmi2GetDerivatives, fmi2GetEventIndicators,
/// fmi2GetNominalsOfContinuousStates into a C array.
///
/// # Safety
/// FMI pointer rules.
pub unsafe fn me_vector<M: Model>(
    c: fmi2Component,
    which: crate::instance::MeVector,
    call: &str,
    out: *mut fmi2Real,
    n: usize,
) -> fmi2Status {
    unsafe {
        with::<M>(c, call, |inst| match guard::slice_mut(out, n) {
            Some(out) => inst.get_me_vector(which, out),
            None => inst.fail(&format!("{call}: the array is NULL but its length is {n}")),
        })
    }
}
