//! The FMI 2.0 C types (fmi2TypesPlatform "default"), as in `fmi2TypesPlatform.h` and
//! `fmi2FunctionTypes.h`, for co-simulation and model exchange. The FMU crates check their exported signatures against the
//! `fmi-sys` bindings at compile time.
#![allow(non_camel_case_types, non_upper_case_globals, non_snake_case)]

use core::ffi::{c_char, c_int, c_uint, c_void};

/// An FMU instance.
pub type fmi2Component = *mut c_void;
/// The master's environment pointer, passed back to its callbacks.
pub type fmi2ComponentEnvironment = *mut c_void;
/// A saved FMU state.
pub type fmi2FMUstate = *mut c_void;
/// A value reference.
pub type fmi2ValueReference = c_uint;
/// Real.
pub type fmi2Real = f64;
/// Integer.
pub type fmi2Integer = c_int;
/// Boolean (0 or 1).
pub type fmi2Boolean = c_int;
/// Character.
pub type fmi2Char = c_char;
/// Zero-terminated string.
pub type fmi2String = *const fmi2Char;
/// Byte of a serialized state.
pub type fmi2Byte = c_char;
/// Status of a call (an enum in C).
pub type fmi2Status = c_uint;
/// Model exchange or co-simulation.
pub type fmi2Type = c_uint;
/// Kind of status query.
pub type fmi2StatusKind = c_uint;

/// fmi2OK.
pub const fmi2OK: fmi2Status = 0;
/// fmi2Warning.
pub const fmi2Warning: fmi2Status = 1;
/// fmi2Discard.
pub const fmi2Discard: fmi2Status = 2;
/// fmi2Error.
pub const fmi2Error: fmi2Status = 3;
/// fmi2Fatal.
pub const fmi2Fatal: fmi2Status = 4;
/// fmi2Pending.
pub const fmi2Pending: fmi2Status = 5;
/// fmi2ModelExchange.
pub const fmi2ModelExchange: fmi2Type = 0;
/// fmi2CoSimulation.
pub const fmi2CoSimulation: fmi2Type = 1;
/// fmi2DoStepStatus.
pub const fmi2DoStepStatus: fmi2StatusKind = 0;
/// fmi2PendingStatus.
pub const fmi2PendingStatus: fmi2StatusKind = 1;
/// fmi2LastSuccessfulTime.
pub const fmi2LastSuccessfulTime: fmi2StatusKind = 2;
/// fmi2Terminated.
pub const fmi2Terminated: fmi2StatusKind = 3;

/// The variadic logger callback.
pub type fmi2CallbackLogger = Option<
    unsafe extern "C" fn(
        env: fmi2ComponentEnvironment,
        instance_name: fmi2String,
        status: fmi2Status,
        category: fmi2String,
        message: fmi2String,
        ...
    ),
>;
/// calloc-like allocator of the master.
pub type fmi2CallbackAllocateMemory =
    Option<unsafe extern "C" fn(nobj: usize, size: usize) -> *mut c_void>;
/// free-like deallocator of the master.
pub type fmi2CallbackFreeMemory = Option<unsafe extern "C" fn(obj: *mut c_void)>;
/// Asynchronous step notification (unused: steps complete synchronously).
pub type fmi2StepFinished =
    Option<unsafe extern "C" fn(env: fmi2ComponentEnvironment, status: fmi2Status)>;

/// What fmi2NewDiscreteStates reports (model exchange).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default)]
pub struct fmi2EventInfo {
    /// Another event iteration is needed.
    pub newDiscreteStatesNeeded: fmi2Boolean,
    /// The model asks to stop.
    pub terminateSimulation: fmi2Boolean,
    /// The nominal values of the states changed.
    pub nominalsOfContinuousStatesChanged: fmi2Boolean,
    /// The states changed: the importer must read them again.
    pub valuesOfContinuousStatesChanged: fmi2Boolean,
    /// `nextEventTime` holds a time event.
    pub nextEventTimeDefined: fmi2Boolean,
    /// The next time event.
    pub nextEventTime: fmi2Real,
}

/// The callbacks handed to fmi2Instantiate.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct fmi2CallbackFunctions {
    /// Logger.
    pub logger: fmi2CallbackLogger,
    /// Allocator.
    pub allocateMemory: fmi2CallbackAllocateMemory,
    /// Deallocator.
    pub freeMemory: fmi2CallbackFreeMemory,
    /// Step-finished notification.
    pub stepFinished: fmi2StepFinished,
    /// Environment pointer.
    pub componentEnvironment: fmi2ComponentEnvironment,
}
