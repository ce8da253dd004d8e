//! The C ABI: every function of `fmi3Functions.h` (FMI 3.0.2, 75 functions), each written
//! once in [`export_fmu3!`](crate::export_fmu3) — its C signature and its body, which
//! converts the C arguments and calls the [`Instance`] — plus the helpers those bodies
//! share. The guard of every entry point (NULL instance, state Fatal, panics) is the one of
//! `fmi2_export::guard`.
//!
//! Functions for what these FMUs do not have (scheduled execution, clocks, structural
//! parameters, output derivatives, values of types no variable has) are exported too: they
//! check the state like the others and return fmi3Error with a logged reason (an empty
//! call on a type without variables is fmi3OK).

use std::ffi::{CStr, CString};

use fmi2_export::guard::{self, cstr};
use fmi2_export::states::{FmuStates, Names};
use fmi2_export::{Interface, Logger, Model, Snapshot, Status};

use crate::ffi::*;
use crate::instance::{ANY, CoSimulationFlags, Instance, SNAPSHOT_MAGIC};

impl<M: Model> FmuStates for Instance<M> {
    type M = M;
    const MAGIC: u64 = SNAPSHOT_MAGIC;
    const NAMES: Names = Names {
        get: "fmi3GetFMUState",
        free: "fmi3FreeFMUState",
        deserialize: "fmi3DeserializeFMUState",
        state: "FMUState",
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
        self.check("fmi3FreeFMUState", ANY)
    }
    fn fail(&mut self, message: &str) -> Status {
        Instance::fail(self, message)
    }
}

/// Runs `f` on the FMI 3.0 instance behind `c` (see `fmi2_export::guard::with`).
///
/// # Safety
/// `c` is NULL or came from fmi3Instantiate… of model `M`.
pub unsafe fn with<M: Model>(
    c: fmi3Instance,
    call: &str,
    f: impl FnOnce(&mut Instance<M>) -> Status,
) -> fmi3Status {
    unsafe { guard::with::<Instance<M>>(c, call, f) }
}

/// fmi3InstantiateModelExchange and fmi3InstantiateCoSimulation: NULL on an empty instance
/// name, a wrong instantiationToken, an interface the model does not have, intermediate
/// variables (providesIntermediateUpdate is false) or a panic. The resource path is not
/// used (the archives have no resources): a path with or without its trailing separator
/// and NULL are all accepted.
///
/// # Safety
/// Pointers as the FMI standard specifies (NULL-tolerant).
#[allow(clippy::too_many_arguments)]
pub unsafe fn instantiate<M: Model>(
    call: &str,
    interface: Interface,
    name: fmi3String,
    token: fmi3String,
    logging_on: fmi3Boolean,
    env: fmi3InstanceEnvironment,
    log_message: fmi3LogMessageCallback,
    flags: CoSimulationFlags,
    n_intermediate: usize,
) -> fmi3Instance {
    let r = std::panic::catch_unwind(|| {
        let instance_name = unsafe { cstr(name) }.unwrap_or("");
        let log = Logger::fmi3(
            log_message,
            env,
            instance_name,
            logging_on,
            M::INFO.log_categories,
        );
        if instance_name.trim().is_empty() {
            log.error(&format!("{call}: instanceName must be a non-empty string"));
            return core::ptr::null_mut();
        }
        if interface == Interface::ModelExchange && M::INFO.model_exchange.is_none() {
            log.error(&format!(
                "{call}: {} has no model-exchange interface",
                M::INFO.name
            ));
            return core::ptr::null_mut();
        }
        let got = unsafe { cstr(token) };
        if got != Some(M::INFO.guid) {
            log.error(&format!(
                "{call}: instantiationToken {:?} does not match {} ({}); is the modelDescription.xml from another build?",
                got.unwrap_or("NULL"),
                M::INFO.name,
                M::INFO.guid
            ));
            return core::ptr::null_mut();
        }
        if n_intermediate > 0 {
            log.error(&format!(
                "{call}: {n_intermediate} requiredIntermediateVariables given, but {} has no variable with intermediateUpdate (providesIntermediateUpdate = false)",
                M::INFO.name
            ));
            return core::ptr::null_mut();
        }
        Box::into_raw(Box::new(Instance::<M>::new(log, interface, flags))) as fmi3Instance
    });
    r.unwrap_or(core::ptr::null_mut())
}

/// fmi3InstantiateScheduledExecution: these FMUs do not provide it (no
/// `<ScheduledExecution>`): NULL, with the reason through the logger.
///
/// # Safety
/// Pointers as the FMI standard specifies.
pub unsafe fn instantiate_scheduled_execution<M: Model>(
    name: fmi3String,
    env: fmi3InstanceEnvironment,
    log_message: fmi3LogMessageCallback,
) -> fmi3Instance {
    let _ = std::panic::catch_unwind(|| {
        let instance_name = unsafe { cstr(name) }.unwrap_or("");
        let log = Logger::fmi3(log_message, env, instance_name, false, &[]);
        log.error(&format!(
            "fmi3InstantiateScheduledExecution: {} does not provide scheduled execution (its modelDescription.xml has no <ScheduledExecution>)",
            M::INFO.name
        ));
    });
    core::ptr::null_mut()
}

/// Reads values with `get`: `nvr` value references, `n` values (NULL arrays refused).
///
/// # Safety
/// FMI pointer rules.
pub unsafe fn get<M: Model, T>(
    c: fmi3Instance,
    call: &'static str,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *mut T,
    n: usize,
    get: impl FnOnce(&mut Instance<M>, &[u32], &mut [T]) -> Status,
) -> fmi3Status {
    unsafe {
        with::<M>(c, call, |inst| {
            match (guard::slice(vr, nvr), guard::slice_mut(values, n)) {
                (Some(vr), Some(out)) => get(inst, vr, out),
                _ => inst.fail(&format!(
                    "{call}: NULL array with nValueReferences = {nvr}, nValues = {n}"
                )),
            }
        })
    }
}

/// Sets values with `set` (NULL arrays refused).
///
/// # Safety
/// FMI pointer rules.
pub unsafe fn set<M: Model, T>(
    c: fmi3Instance,
    call: &'static str,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *const T,
    n: usize,
    set: impl FnOnce(&mut Instance<M>, &[u32], &[T]) -> Status,
) -> fmi3Status {
    unsafe {
        with::<M>(c, call, |inst| {
            match (guard::slice(vr, nvr), guard::slice(values, n)) {
                (Some(vr), Some(v)) => set(inst, vr, v),
                _ => inst.fail(&format!(
                    "{call}: NULL array with nValueReferences = {nvr}, nValues = {n}"
                )),
            }
        })
    }
}

/// The value references of a call (NULL refused), handed to `f`.
///
/// # Safety
/// FMI pointer rules.
pub unsafe fn with_vrs<M: Model>(
    c: fmi3Instance,
    call: &'static str,
    vr: *const fmi3ValueReference,
    nvr: usize,
    f: impl FnOnce(&mut Instance<M>, &[u32]) -> Status,
) -> fmi3Status {
    unsafe {
        with::<M>(c, call, |inst| match guard::slice(vr, nvr) {
            Some(vr) => f(inst, vr),
            None => inst.fail(&format!(
                "{call}: valueReferences is NULL but nValueReferences = {nvr}"
            )),
        })
    }
}

/// fmi3SetString's values, copied (NULL entries kept as None, refused by the instance).
///
/// # Safety
/// Every non-NULL entry is a NUL-terminated string.
pub unsafe fn owned_strings(v: &[fmi3String]) -> Vec<Option<CString>> {
    v.iter()
        .map(|p| (!p.is_null()).then(|| unsafe { CStr::from_ptr(*p) }.to_owned()))
        .collect()
}

/// The vectors of model exchange into a C array.
///
/// # Safety
/// FMI pointer rules.
pub unsafe fn me_vector<M: Model>(
    c: fmi3Instance,
    which: fmi2_export::MeVector,
    call: &'static str,
    out: *mut fmi3Float64,
    n: usize,
) -> fmi3Status {
    unsafe {
        with::<M>(c, call, |inst| match guard::slice_mut(out, n) {
            Some(out) => inst.get_me_vector(which, out),
            None => inst.fail(&format!("{call}: the array is NULL but its length is {n}")),
        })
    }
}

/// Writes `v` through an out pointer of the C API; false if it is NULL.
///
/// # Safety
/// `p` is NULL or writable.
pub unsafe fn put<T>(p: *mut T, v: T) -> bool {
    if p.is_null() {
        return false;
    }
    unsafe { p.write(v) };
    true
}

/// Exports every function of FMI 3.0 (`fmi3Functions.h`), unmangled, for one model: each
/// function's C signature and body, once.
///
/// ```text
/// fmi3_export::export_fmu3!(PumaPlant);
/// ```
#[macro_export]
macro_rules! export_fmu3 {
    ($model:ty) => {
        mod __fmi3_exports {
            #![allow(non_snake_case, clippy::missing_safety_doc, clippy::too_many_arguments)]
            use super::*;
            use $crate::abi::{self, put, with, with_vrs};
            use $crate::ffi::*;
            use $crate::instance::{self as i, CoSimulationFlags};
            use $crate::view::Ty;
            use $crate::fmi2_export::guard::{slice, slice_mut, strings};
            use $crate::fmi2_export::states;
            use $crate::fmi2_export::{Interface, MeVector, Status};
            use ::core::ffi::c_char;

            type M = $model;
            type Inst = $crate::Instance<M>;

            // ---- Inquire version numbers, set debug logging, create and destroy instances

            #[unsafe(no_mangle)]
            pub extern "C" fn fmi3GetVersion() -> *const c_char {
                c"3.0".as_ptr()
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetDebugLogging(
                c: fmi3Instance,
                on: fmi3Boolean,
                n: usize,
                categories: *const fmi3String,
            ) -> fmi3Status {
                unsafe {
                    with::<M>(c, "fmi3SetDebugLogging", |inst| match slice(categories, n) {
                        Some(cats) => inst.set_debug_logging(on, &strings(cats)),
                        None => inst.fail("fmi3SetDebugLogging: categories is NULL but nCategories > 0"),
                    })
                }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3InstantiateModelExchange(
                name: fmi3String,
                token: fmi3String,
                _resource_path: fmi3String,
                _visible: fmi3Boolean,
                logging_on: fmi3Boolean,
                env: fmi3InstanceEnvironment,
                log_message: fmi3LogMessageCallback,
            ) -> fmi3Instance {
                unsafe {
                    abi::instantiate::<M>(
                        "fmi3InstantiateModelExchange",
                        Interface::ModelExchange,
                        name,
                        token,
                        logging_on,
                        env,
                        log_message,
                        CoSimulationFlags::default(),
                        0,
                    )
                }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
                name: fmi3String,
                token: fmi3String,
                _resource_path: fmi3String,
                _visible: fmi3Boolean,
                logging_on: fmi3Boolean,
                event_mode_used: fmi3Boolean,
                early_return_allowed: fmi3Boolean,
                _required_intermediate_variables: *const fmi3ValueReference,
                n_required_intermediate_variables: usize,
                env: fmi3InstanceEnvironment,
                log_message: fmi3LogMessageCallback,
                _intermediate_update: fmi3IntermediateUpdateCallback,
            ) -> fmi3Instance {
                let flags = CoSimulationFlags { event_mode_used, early_return_allowed };
                unsafe {
                    abi::instantiate::<M>(
                        "fmi3InstantiateCoSimulation",
                        Interface::CoSimulation,
                        name,
                        token,
                        logging_on,
                        env,
                        log_message,
                        flags,
                        n_required_intermediate_variables,
                    )
                }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
                name: fmi3String,
                _token: fmi3String,
                _resource_path: fmi3String,
                _visible: fmi3Boolean,
                _logging_on: fmi3Boolean,
                env: fmi3InstanceEnvironment,
                log_message: fmi3LogMessageCallback,
                _clock_update: fmi3ClockUpdateCallback,
                _lock_preemption: fmi3LockPreemptionCallback,
                _unlock_preemption: fmi3UnlockPreemptionCallback,
            ) -> fmi3Instance {
                unsafe { abi::instantiate_scheduled_execution::<M>(name, env, log_message) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3FreeInstance(c: fmi3Instance) {
                unsafe { $crate::fmi2_export::guard::free::<Inst>(c, |inst| inst.free()) }
            }

            // ---- Enter and exit initialization mode, enter event mode, terminate and reset

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3EnterInitializationMode(
                c: fmi3Instance,
                _tolerance_defined: fmi3Boolean,
                _tolerance: fmi3Float64,
                start: fmi3Float64,
                stop_defined: fmi3Boolean,
                stop: fmi3Float64,
            ) -> fmi3Status {
                unsafe {
                    with::<M>(c, "fmi3EnterInitializationMode", |inst| {
                        inst.enter_initialization(start, stop_defined.then_some(stop))
                    })
                }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3ExitInitializationMode(c: fmi3Instance) -> fmi3Status {
                unsafe { with::<M>(c, "fmi3ExitInitializationMode", |inst| inst.exit_initialization()) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3EnterEventMode(c: fmi3Instance) -> fmi3Status {
                unsafe { with::<M>(c, "fmi3EnterEventMode", |inst| inst.enter_event_mode()) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3Terminate(c: fmi3Instance) -> fmi3Status {
                unsafe { with::<M>(c, "fmi3Terminate", |inst| inst.terminate()) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3Reset(c: fmi3Instance) -> fmi3Status {
                unsafe { with::<M>(c, "fmi3Reset", |inst| inst.reset()) }
            }

            // ---- Getting and setting variable values

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetFloat32(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *mut fmi3Float32, n: usize) -> fmi3Status {
                unsafe { abi::get::<M, _>(c, "fmi3GetFloat32", vr, nvr, v, n, |i, vr, out| i.get_none("fmi3GetFloat32", Ty::Float32, vr, out.len())) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetFloat64(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *mut fmi3Float64, n: usize) -> fmi3Status {
                unsafe { abi::get::<M, _>(c, "fmi3GetFloat64", vr, nvr, v, n, |i, vr, out| i.get_float64(vr, out)) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetInt8(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *mut fmi3Int8, n: usize) -> fmi3Status {
                unsafe { abi::get::<M, _>(c, "fmi3GetInt8", vr, nvr, v, n, |i, vr, out| i.get_none("fmi3GetInt8", Ty::Int8, vr, out.len())) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetUInt8(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *mut fmi3UInt8, n: usize) -> fmi3Status {
                unsafe { abi::get::<M, _>(c, "fmi3GetUInt8", vr, nvr, v, n, |i, vr, out| i.get_none("fmi3GetUInt8", Ty::UInt8, vr, out.len())) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetInt16(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *mut fmi3Int16, n: usize) -> fmi3Status {
                unsafe { abi::get::<M, _>(c, "fmi3GetInt16", vr, nvr, v, n, |i, vr, out| i.get_none("fmi3GetInt16", Ty::Int16, vr, out.len())) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetUInt16(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *mut fmi3UInt16, n: usize) -> fmi3Status {
                unsafe { abi::get::<M, _>(c, "fmi3GetUInt16", vr, nvr, v, n, |i, vr, out| i.get_none("fmi3GetUInt16", Ty::UInt16, vr, out.len())) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetInt32(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *mut fmi3Int32, n: usize) -> fmi3Status {
                unsafe { abi::get::<M, _>(c, "fmi3GetInt32", vr, nvr, v, n, |i, vr, out| i.get_int32(vr, out)) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetUInt32(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *mut fmi3UInt32, n: usize) -> fmi3Status {
                unsafe { abi::get::<M, _>(c, "fmi3GetUInt32", vr, nvr, v, n, |i, vr, out| i.get_none("fmi3GetUInt32", Ty::UInt32, vr, out.len())) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetInt64(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *mut fmi3Int64, n: usize) -> fmi3Status {
                unsafe { abi::get::<M, _>(c, "fmi3GetInt64", vr, nvr, v, n, |i, vr, out| i.get_int64(vr, out)) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetUInt64(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *mut fmi3UInt64, n: usize) -> fmi3Status {
                unsafe { abi::get::<M, _>(c, "fmi3GetUInt64", vr, nvr, v, n, |i, vr, out| i.get_none("fmi3GetUInt64", Ty::UInt64, vr, out.len())) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetBoolean(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *mut fmi3Boolean, n: usize) -> fmi3Status {
                // Written as the bytes 0 and 1 a C bool holds.
                unsafe { abi::get::<M, _>(c, "fmi3GetBoolean", vr, nvr, v as *mut u8, n, |i, vr, out| i.get_boolean(vr, out)) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetString(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *mut fmi3String, n: usize) -> fmi3Status {
                unsafe { abi::get::<M, _>(c, "fmi3GetString", vr, nvr, v, n, |i, vr, out| i.get_string(vr, out)) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetBinary(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _sizes: *mut usize, v: *mut fmi3Binary, n: usize) -> fmi3Status {
                unsafe { abi::get::<M, _>(c, "fmi3GetBinary", vr, nvr, v, n, |i, vr, out| i.get_none("fmi3GetBinary", Ty::Binary, vr, out.len())) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetClock(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *mut fmi3Clock) -> fmi3Status {
                unsafe { with_vrs::<M>(c, "fmi3GetClock", vr, nvr, |i, vr| i.clocks("fmi3GetClock", i::CLOCK, vr)) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetFloat32(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *const fmi3Float32, n: usize) -> fmi3Status {
                unsafe { abi::set::<M, _>(c, "fmi3SetFloat32", vr, nvr, v, n, |i, vr, v| i.set_none("fmi3SetFloat32", i::SET_FLOAT, Ty::Float32, vr, v.len())) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetFloat64(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *const fmi3Float64, n: usize) -> fmi3Status {
                unsafe { abi::set::<M, _>(c, "fmi3SetFloat64", vr, nvr, v, n, |i, vr, v| i.set_float64(vr, v)) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetInt8(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *const fmi3Int8, n: usize) -> fmi3Status {
                unsafe { abi::set::<M, _>(c, "fmi3SetInt8", vr, nvr, v, n, |i, vr, v| i.set_none("fmi3SetInt8", i::SET, Ty::Int8, vr, v.len())) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetUInt8(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *const fmi3UInt8, n: usize) -> fmi3Status {
                unsafe { abi::set::<M, _>(c, "fmi3SetUInt8", vr, nvr, v, n, |i, vr, v| i.set_none("fmi3SetUInt8", i::SET, Ty::UInt8, vr, v.len())) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetInt16(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *const fmi3Int16, n: usize) -> fmi3Status {
                unsafe { abi::set::<M, _>(c, "fmi3SetInt16", vr, nvr, v, n, |i, vr, v| i.set_none("fmi3SetInt16", i::SET, Ty::Int16, vr, v.len())) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetUInt16(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *const fmi3UInt16, n: usize) -> fmi3Status {
                unsafe { abi::set::<M, _>(c, "fmi3SetUInt16", vr, nvr, v, n, |i, vr, v| i.set_none("fmi3SetUInt16", i::SET, Ty::UInt16, vr, v.len())) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetInt32(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *const fmi3Int32, n: usize) -> fmi3Status {
                unsafe { abi::set::<M, _>(c, "fmi3SetInt32", vr, nvr, v, n, |i, vr, v| i.set_int32(vr, v)) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetUInt32(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *const fmi3UInt32, n: usize) -> fmi3Status {
                unsafe { abi::set::<M, _>(c, "fmi3SetUInt32", vr, nvr, v, n, |i, vr, v| i.set_none("fmi3SetUInt32", i::SET, Ty::UInt32, vr, v.len())) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetInt64(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *const fmi3Int64, n: usize) -> fmi3Status {
                unsafe { abi::set::<M, _>(c, "fmi3SetInt64", vr, nvr, v, n, |i, vr, v| i.set_int64(vr, v)) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetUInt64(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *const fmi3UInt64, n: usize) -> fmi3Status {
                unsafe { abi::set::<M, _>(c, "fmi3SetUInt64", vr, nvr, v, n, |i, vr, v| i.set_none("fmi3SetUInt64", i::SET, Ty::UInt64, vr, v.len())) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetBoolean(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *const fmi3Boolean, n: usize) -> fmi3Status {
                // Read as bytes: any nonzero byte is true, whatever the importer wrote.
                unsafe { abi::set::<M, _>(c, "fmi3SetBoolean", vr, nvr, v as *const u8, n, |i, vr, v| i.set_boolean(vr, v)) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetString(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *const fmi3String, n: usize) -> fmi3Status {
                unsafe { abi::set::<M, _>(c, "fmi3SetString", vr, nvr, v, n, |i, vr, v| i.set_string(vr, &abi::owned_strings(v))) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetBinary(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _sizes: *const usize, v: *const fmi3Binary, n: usize) -> fmi3Status {
                unsafe { abi::set::<M, _>(c, "fmi3SetBinary", vr, nvr, v, n, |i, vr, v| i.set_none("fmi3SetBinary", i::SET, Ty::Binary, vr, v.len())) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetClock(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *const fmi3Clock) -> fmi3Status {
                unsafe { with_vrs::<M>(c, "fmi3SetClock", vr, nvr, |i, vr| i.clocks("fmi3SetClock", i::CLOCK, vr)) }
            }

            // ---- Variable dependencies

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetNumberOfVariableDependencies(
                c: fmi3Instance,
                vr: fmi3ValueReference,
                n: *mut usize,
            ) -> fmi3Status {
                let call = "fmi3GetNumberOfVariableDependencies";
                unsafe {
                    with::<M>(c, call, |inst| match inst.dependencies(call, vr) {
                        Ok(d) if put(n, d.len()) => Status::Ok,
                        Ok(_) => inst.fail(&format!("{call}: nDependencies is NULL")),
                        Err(s) => s,
                    })
                }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetVariableDependencies(
                c: fmi3Instance,
                dependent: fmi3ValueReference,
                element_of_dependent: *mut usize,
                independents: *mut fmi3ValueReference,
                element_of_independents: *mut usize,
                kinds: *mut fmi3DependencyKind,
                n: usize,
            ) -> fmi3Status {
                let call = "fmi3GetVariableDependencies";
                unsafe {
                    with::<M>(c, call, |inst| {
                        let deps = match inst.dependencies(call, dependent) {
                            Ok(d) => d,
                            Err(s) => return s,
                        };
                        if deps.len() != n {
                            return inst.fail(&format!(
                                "{call}: value reference {dependent} has {} dependencies, the call passes nDependencies = {n}",
                                deps.len()
                            ));
                        }
                        let (Some(e), Some(k), Some(ek), Some(kind)) = (
                            slice_mut(element_of_dependent, n),
                            slice_mut(independents, n),
                            slice_mut(element_of_independents, n),
                            slice_mut(kinds, n),
                        ) else {
                            return inst.fail(&format!("{call}: NULL array with nDependencies = {n}"));
                        };
                        for (j, d) in deps.iter().enumerate() {
                            e[j] = d.element;
                            k[j] = d.known;
                            ek[j] = d.known_element;
                            kind[j] = d.kind;
                        }
                        Status::Ok
                    })
                }
            }

            // ---- Getting and setting the FMU state

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetFMUState(c: fmi3Instance, s: *mut fmi3FMUState) -> fmi3Status {
                unsafe { with::<M>(c, "fmi3GetFMUState", |inst| states::get(inst, s)) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetFMUState(c: fmi3Instance, s: fmi3FMUState) -> fmi3Status {
                unsafe {
                    with::<M>(c, "fmi3SetFMUState", |inst| match states::cloned(inst, "fmi3SetFMUState", s) {
                        Ok(s) => inst.restore(&s),
                        Err(st) => st,
                    })
                }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3FreeFMUState(c: fmi3Instance, s: *mut fmi3FMUState) -> fmi3Status {
                unsafe { with::<M>(c, "fmi3FreeFMUState", |inst| states::free(inst, s)) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
                c: fmi3Instance,
                s: fmi3FMUState,
                size: *mut usize,
            ) -> fmi3Status {
                let call = "fmi3SerializedFMUStateSize";
                unsafe {
                    with::<M>(c, call, |inst| match states::serialized(inst, call, s) {
                        Ok(bytes) if put(size, bytes.len()) => Status::Ok,
                        Ok(_) => inst.fail(&format!("{call}: size is NULL")),
                        Err(st) => st,
                    })
                }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SerializeFMUState(
                c: fmi3Instance,
                s: fmi3FMUState,
                out: *mut fmi3Byte,
                size: usize,
            ) -> fmi3Status {
                let call = "fmi3SerializeFMUState";
                unsafe {
                    with::<M>(c, call, |inst| match states::serialized(inst, call, s) {
                        Ok(bytes) if size >= bytes.len() && !out.is_null() => {
                            ::std::ptr::copy_nonoverlapping(bytes.as_ptr(), out, bytes.len());
                            Status::Ok
                        }
                        Ok(bytes) => inst.fail(&format!("{call}: buffer of {size} bytes, {} needed", bytes.len())),
                        Err(st) => st,
                    })
                }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3DeserializeFMUState(
                c: fmi3Instance,
                bytes: *const fmi3Byte,
                size: usize,
                s: *mut fmi3FMUState,
            ) -> fmi3Status {
                unsafe { with::<M>(c, "fmi3DeserializeFMUState", |inst| states::deserialize(inst, bytes, size, s)) }
            }

            // ---- Partial derivatives

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetDirectionalDerivative(
                c: fmi3Instance,
                unknowns: *const fmi3ValueReference,
                n_unknowns: usize,
                knowns: *const fmi3ValueReference,
                n_knowns: usize,
                seed: *const fmi3Float64,
                n_seed: usize,
                sensitivity: *mut fmi3Float64,
                n_sensitivity: usize,
            ) -> fmi3Status {
                let call = "fmi3GetDirectionalDerivative";
                unsafe {
                    with::<M>(c, call, |inst| {
                        match (slice(unknowns, n_unknowns), slice(knowns, n_knowns), slice(seed, n_seed), slice_mut(sensitivity, n_sensitivity)) {
                            (Some(u), Some(k), Some(s), Some(out)) => inst.directional_derivative(u, k, s, out),
                            _ => inst.fail(&format!("{call}: NULL array with a length > 0")),
                        }
                    })
                }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetAdjointDerivative(
                c: fmi3Instance,
                unknowns: *const fmi3ValueReference,
                n_unknowns: usize,
                knowns: *const fmi3ValueReference,
                n_knowns: usize,
                seed: *const fmi3Float64,
                n_seed: usize,
                sensitivity: *mut fmi3Float64,
                n_sensitivity: usize,
            ) -> fmi3Status {
                let call = "fmi3GetAdjointDerivative";
                unsafe {
                    with::<M>(c, call, |inst| {
                        match (slice(unknowns, n_unknowns), slice(knowns, n_knowns), slice(seed, n_seed), slice_mut(sensitivity, n_sensitivity)) {
                            (Some(u), Some(k), Some(s), Some(out)) => inst.adjoint_derivative(u, k, s, out),
                            _ => inst.fail(&format!("{call}: NULL array with a length > 0")),
                        }
                    })
                }
            }

            // ---- Configuration mode (no structural parameters)

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3EnterConfigurationMode(c: fmi3Instance) -> fmi3Status {
                unsafe { with::<M>(c, "fmi3EnterConfigurationMode", |inst| inst.enter_configuration_mode()) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3ExitConfigurationMode(c: fmi3Instance) -> fmi3Status {
                let call = "fmi3ExitConfigurationMode";
                unsafe { with::<M>(c, call, |inst| inst.unsupported(call, i::EXIT_CONFIGURATION, "never reached")) }
            }

            // ---- Clocks (none)

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetIntervalDecimal(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _intervals: *mut fmi3Float64, _q: *mut fmi3IntervalQualifier) -> fmi3Status {
                unsafe { with_vrs::<M>(c, "fmi3GetIntervalDecimal", vr, nvr, |i, vr| i.clocks("fmi3GetIntervalDecimal", i::GET_INTERVAL, vr)) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetIntervalFraction(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _counters: *mut fmi3UInt64, _resolutions: *mut fmi3UInt64, _q: *mut fmi3IntervalQualifier) -> fmi3Status {
                unsafe { with_vrs::<M>(c, "fmi3GetIntervalFraction", vr, nvr, |i, vr| i.clocks("fmi3GetIntervalFraction", i::GET_INTERVAL, vr)) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetShiftDecimal(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _shifts: *mut fmi3Float64) -> fmi3Status {
                unsafe { with_vrs::<M>(c, "fmi3GetShiftDecimal", vr, nvr, |i, vr| i.clocks("fmi3GetShiftDecimal", i::CLOCK_SETUP, vr)) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetShiftFraction(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _counters: *mut fmi3UInt64, _resolutions: *mut fmi3UInt64) -> fmi3Status {
                unsafe { with_vrs::<M>(c, "fmi3GetShiftFraction", vr, nvr, |i, vr| i.clocks("fmi3GetShiftFraction", i::CLOCK_SETUP, vr)) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetIntervalDecimal(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _intervals: *const fmi3Float64) -> fmi3Status {
                unsafe { with_vrs::<M>(c, "fmi3SetIntervalDecimal", vr, nvr, |i, vr| i.clocks("fmi3SetIntervalDecimal", i::CLOCK_SETUP, vr)) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetIntervalFraction(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _counters: *const fmi3UInt64, _resolutions: *const fmi3UInt64) -> fmi3Status {
                unsafe { with_vrs::<M>(c, "fmi3SetIntervalFraction", vr, nvr, |i, vr| i.clocks("fmi3SetIntervalFraction", i::CLOCK_SETUP, vr)) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetShiftDecimal(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _shifts: *const fmi3Float64) -> fmi3Status {
                unsafe { with_vrs::<M>(c, "fmi3SetShiftDecimal", vr, nvr, |i, vr| i.clocks("fmi3SetShiftDecimal", i::CLOCK_SETUP, vr)) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetShiftFraction(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _counters: *const fmi3UInt64, _resolutions: *const fmi3UInt64) -> fmi3Status {
                unsafe { with_vrs::<M>(c, "fmi3SetShiftFraction", vr, nvr, |i, vr| i.clocks("fmi3SetShiftFraction", i::CLOCK_SETUP, vr)) }
            }

            // ---- Event mode

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3EvaluateDiscreteStates(c: fmi3Instance) -> fmi3Status {
                unsafe { with::<M>(c, "fmi3EvaluateDiscreteStates", |inst| inst.evaluate_discrete_states()) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3UpdateDiscreteStates(
                c: fmi3Instance,
                discrete_states_need_update: *mut fmi3Boolean,
                terminate_simulation: *mut fmi3Boolean,
                nominals_changed: *mut fmi3Boolean,
                values_changed: *mut fmi3Boolean,
                next_event_time_defined: *mut fmi3Boolean,
                next_event_time: *mut fmi3Float64,
            ) -> fmi3Status {
                let call = "fmi3UpdateDiscreteStates";
                unsafe {
                    with::<M>(c, call, |inst| {
                        let outs = [discrete_states_need_update, terminate_simulation, nominals_changed, values_changed, next_event_time_defined];
                        if outs.iter().any(|p| p.is_null()) || next_event_time.is_null() {
                            return inst.fail(&format!("{call}: a return argument pointer is NULL"));
                        }
                        match inst.update_discrete_states() {
                            Ok(e) => {
                                put(discrete_states_need_update, e.new_discrete_states_needed);
                                put(terminate_simulation, e.terminate_simulation);
                                put(nominals_changed, e.nominals_changed);
                                put(values_changed, e.values_changed);
                                put(next_event_time_defined, e.next_event_time.is_some());
                                put(next_event_time, e.next_event_time.unwrap_or(0.0));
                                Status::Ok
                            }
                            Err(s) => s,
                        }
                    })
                }
            }

            // ---- Model exchange

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3EnterContinuousTimeMode(c: fmi3Instance) -> fmi3Status {
                unsafe { with::<M>(c, "fmi3EnterContinuousTimeMode", |inst| inst.enter_continuous_time_mode()) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3CompletedIntegratorStep(
                c: fmi3Instance,
                _no_set_prior: fmi3Boolean,
                enter_event_mode: *mut fmi3Boolean,
                terminate_simulation: *mut fmi3Boolean,
            ) -> fmi3Status {
                let call = "fmi3CompletedIntegratorStep";
                unsafe {
                    with::<M>(c, call, |inst| {
                        if enter_event_mode.is_null() || terminate_simulation.is_null() {
                            return inst.fail(&format!("{call}: enterEventMode or terminateSimulation is NULL"));
                        }
                        match inst.completed_integrator_step() {
                            Ok((enter, stop)) => {
                                put(enter_event_mode, enter);
                                put(terminate_simulation, stop);
                                Status::Ok
                            }
                            Err(s) => s,
                        }
                    })
                }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetTime(c: fmi3Instance, t: fmi3Float64) -> fmi3Status {
                unsafe { with::<M>(c, "fmi3SetTime", |inst| inst.set_time(t)) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3SetContinuousStates(c: fmi3Instance, x: *const fmi3Float64, nx: usize) -> fmi3Status {
                unsafe {
                    with::<M>(c, "fmi3SetContinuousStates", |inst| match slice(x, nx) {
                        Some(x) => inst.set_continuous_states(x),
                        None => inst.fail("fmi3SetContinuousStates: continuousStates is NULL but nContinuousStates > 0"),
                    })
                }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetContinuousStateDerivatives(c: fmi3Instance, dx: *mut fmi3Float64, nx: usize) -> fmi3Status {
                unsafe { abi::me_vector::<M>(c, MeVector::Derivatives, "fmi3GetContinuousStateDerivatives", dx, nx) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetEventIndicators(c: fmi3Instance, z: *mut fmi3Float64, nz: usize) -> fmi3Status {
                unsafe { abi::me_vector::<M>(c, MeVector::EventIndicators, "fmi3GetEventIndicators", z, nz) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetContinuousStates(c: fmi3Instance, x: *mut fmi3Float64, nx: usize) -> fmi3Status {
                unsafe { abi::me_vector::<M>(c, MeVector::States, "fmi3GetContinuousStates", x, nx) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetNominalsOfContinuousStates(c: fmi3Instance, x: *mut fmi3Float64, nx: usize) -> fmi3Status {
                unsafe { abi::me_vector::<M>(c, MeVector::Nominals, "fmi3GetNominalsOfContinuousStates", x, nx) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetNumberOfEventIndicators(c: fmi3Instance, n: *mut usize) -> fmi3Status {
                let call = "fmi3GetNumberOfEventIndicators";
                unsafe {
                    with::<M>(c, call, |inst| match inst.number_of(true) {
                        Ok(k) if put(n, k) => Status::Ok,
                        Ok(_) => inst.fail(&format!("{call}: nEventIndicators is NULL")),
                        Err(s) => s,
                    })
                }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetNumberOfContinuousStates(c: fmi3Instance, n: *mut usize) -> fmi3Status {
                let call = "fmi3GetNumberOfContinuousStates";
                unsafe {
                    with::<M>(c, call, |inst| match inst.number_of(false) {
                        Ok(k) if put(n, k) => Status::Ok,
                        Ok(_) => inst.fail(&format!("{call}: nContinuousStates is NULL")),
                        Err(s) => s,
                    })
                }
            }

            // ---- Co-simulation

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3EnterStepMode(c: fmi3Instance) -> fmi3Status {
                unsafe { with::<M>(c, "fmi3EnterStepMode", |inst| inst.enter_step_mode()) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3GetOutputDerivatives(
                c: fmi3Instance,
                _vr: *const fmi3ValueReference,
                _nvr: usize,
                _orders: *const fmi3Int32,
                _values: *mut fmi3Float64,
                _n: usize,
            ) -> fmi3Status {
                let call = "fmi3GetOutputDerivatives";
                unsafe {
                    with::<M>(c, call, |inst| {
                        inst.unsupported(call, i::OUTPUT_DERIVATIVES, "not provided (maxOutputDerivativeOrder = 0)")
                    })
                }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3DoStep(
                c: fmi3Instance,
                t: fmi3Float64,
                h: fmi3Float64,
                _no_set_prior: fmi3Boolean,
                event_handling_needed: *mut fmi3Boolean,
                terminate_simulation: *mut fmi3Boolean,
                early_return: *mut fmi3Boolean,
                last_successful_time: *mut fmi3Float64,
            ) -> fmi3Status {
                let call = "fmi3DoStep";
                unsafe {
                    with::<M>(c, call, |inst| {
                        if event_handling_needed.is_null() || terminate_simulation.is_null() || early_return.is_null() || last_successful_time.is_null() {
                            return inst.fail(&format!("{call}: a return argument pointer is NULL"));
                        }
                        let r = inst.do_step(t, h);
                        let step = r.unwrap_or(i::StepResult {
                            event_handling_needed: false,
                            early_return: false,
                            last_successful_time: inst.last_successful_time(),
                        });
                        put(event_handling_needed, step.event_handling_needed);
                        put(terminate_simulation, false);
                        put(early_return, step.early_return);
                        put(last_successful_time, step.last_successful_time);
                        r.map_or_else(|s| s, |_| Status::Ok)
                    })
                }
            }

            // ---- Scheduled execution (not provided)

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi3ActivateModelPartition(
                c: fmi3Instance,
                _clock: fmi3ValueReference,
                _activation_time: fmi3Float64,
            ) -> fmi3Status {
                let call = "fmi3ActivateModelPartition";
                unsafe { with::<M>(c, call, |inst| inst.unsupported(call, i::ACTIVATE_MODEL_PARTITION, "scheduled execution is not provided")) }
            }
        }
        pub use __fmi3_exports::*;
    };
}
