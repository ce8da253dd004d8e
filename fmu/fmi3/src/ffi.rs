//! The FMI 3.0 C types, as in `fmi3PlatformTypes.h` and `fmi3FunctionTypes.h`. The exported
//! signatures are checked against the `fmi-sys` bindings of those headers at compile time
//! (tests/abi.rs).
#![allow(non_camel_case_types, non_upper_case_globals, non_snake_case)]

use core::ffi::{c_char, c_uint, c_void};

/// An FMU instance.
pub type fmi3Instance = *mut c_void;
/// The importer's environment pointer, passed back to its callbacks.
pub type fmi3InstanceEnvironment = *mut c_void;
/// A saved FMU state.
pub type fmi3FMUState = *mut c_void;
/// A value reference: one per variable (an array variable has one).
pub type fmi3ValueReference = u32;
/// Float32.
pub type fmi3Float32 = f32;
/// Float64.
pub type fmi3Float64 = f64;
/// Int8.
pub type fmi3Int8 = i8;
/// UInt8.
pub type fmi3UInt8 = u8;
/// Int16.
pub type fmi3Int16 = i16;
/// UInt16.
pub type fmi3UInt16 = u16;
/// Int32.
pub type fmi3Int32 = i32;
/// UInt32.
pub type fmi3UInt32 = u32;
/// Int64 (also the type of Enumeration values).
pub type fmi3Int64 = i64;
/// UInt64.
pub type fmi3UInt64 = u64;
/// Boolean: C `bool`, one byte (FMI 2.0's was an `int`).
pub type fmi3Boolean = bool;
/// Character.
pub type fmi3Char = c_char;
/// Zero-terminated string.
pub type fmi3String = *const fmi3Char;
/// Byte of a serialized state or a binary.
pub type fmi3Byte = u8;
/// A binary value.
pub type fmi3Binary = *const fmi3Byte;
/// A clock's activation.
pub type fmi3Clock = bool;
/// Status of a call (a C enum).
pub type fmi3Status = c_uint;
/// Kind of a dependency (a C enum).
pub type fmi3DependencyKind = c_uint;
/// Qualifier of a clock interval (a C enum).
pub type fmi3IntervalQualifier = c_uint;

/// fmi3OK.
pub const fmi3OK: fmi3Status = 0;
/// fmi3Warning.
pub const fmi3Warning: fmi3Status = 1;
/// fmi3Discard.
pub const fmi3Discard: fmi3Status = 2;
/// fmi3Error.
pub const fmi3Error: fmi3Status = 3;
/// fmi3Fatal.
pub const fmi3Fatal: fmi3Status = 4;
/// fmi3Dependent: a dependency of no particular structure.
pub const fmi3Dependent: fmi3DependencyKind = 5;

/// The logger callback.
pub type fmi3LogMessageCallback = fmi2_export::logger::LogMessageCallback;
/// Clock update callback (scheduled execution).
pub type fmi3ClockUpdateCallback = Option<unsafe extern "C" fn(env: fmi3InstanceEnvironment)>;
/// Intermediate update callback (co-simulation; never called: providesIntermediateUpdate is
/// false).
pub type fmi3IntermediateUpdateCallback = Option<
    unsafe extern "C" fn(
        env: fmi3InstanceEnvironment,
        intermediate_update_time: fmi3Float64,
        intermediate_variable_set_requested: fmi3Boolean,
        intermediate_variable_get_allowed: fmi3Boolean,
        intermediate_step_finished: fmi3Boolean,
        can_return_early: fmi3Boolean,
        early_return_requested: *mut fmi3Boolean,
        early_return_time: *mut fmi3Float64,
    ),
>;
/// Preemption lock callbacks (scheduled execution).
pub type fmi3LockPreemptionCallback = Option<unsafe extern "C" fn()>;
/// Preemption unlock callbacks (scheduled execution).
pub type fmi3UnlockPreemptionCallback = Option<unsafe extern "C" fn()>;
