//! The FMU-state functions' C side, for both standards: the opaque pointer of
//! fmi2FMUstate / fmi3FMUState is a boxed [`Snapshot`] of the layer, checked by its magic
//! before any use; Get fills a new box or the one given, Free drops it, (De)Serialize go
//! through the instance. Each standard's instance says how it names things ([`FmuStates`]).

use std::ffi::c_void;

use crate::common::{Snapshot, Status};
use crate::guard;
use crate::model::Model;

/// What the FMU-state functions need of an instance of either standard.
pub trait FmuStates {
    /// The model.
    type M: Model;
    /// The magic of this layer's snapshots.
    const MAGIC: u64;
    /// The names of fmiXGetFMUState, fmiXFreeFMUState, fmiXDeSerializeFMUState and of the
    /// pointer argument (FMI 2.0 writes `FMUstate`, FMI 3.0 `FMUState`).
    const NAMES: Names;
    /// A snapshot of the instance (its state check included).
    fn snapshot(&mut self) -> Result<Snapshot<Self::M>, Status>;
    /// The bytes of a snapshot (its state check included).
    fn serialize(&mut self, s: &Snapshot<Self::M>) -> Result<Vec<u8>, Status>;
    /// A snapshot from bytes (its state check included).
    fn deserialize(&mut self, bytes: &[u8]) -> Result<Snapshot<Self::M>, Status>;
    /// The state check of fmiXFreeFMUState.
    fn check_free(&mut self) -> Result<(), Status>;
    /// Logs an error (and moves to the standard's state after an error).
    fn fail(&mut self, message: &str) -> Status;
}

/// A standard's names in the messages of the FMU-state functions.
#[derive(Debug, Clone, Copy)]
pub struct Names {
    /// fmi2GetFMUstate, fmi3GetFMUState.
    pub get: &'static str,
    /// fmi2FreeFMUstate, fmi3FreeFMUState.
    pub free: &'static str,
    /// fmi2DeSerializeFMUstate, fmi3DeserializeFMUState.
    pub deserialize: &'static str,
    /// The argument: FMUstate, FMUState.
    pub state: &'static str,
}

/// The snapshot behind an FMU-state pointer, if it is one of this layer.
///
/// # Safety
/// `p` is NULL or an FMU state of this layer for the instance's model.
pub unsafe fn snapshot_ref<'a, I: FmuStates>(p: *mut c_void) -> Option<&'a mut Snapshot<I::M>> {
    unsafe { guard::state_ref::<Snapshot<I::M>>(p, |s| s.valid(I::MAGIC)) }
}

/// fmiXGetFMUState into `*state` (a new snapshot, or over the one it holds).
///
/// # Safety
/// FMI pointer rules.
pub unsafe fn get<I: FmuStates>(inst: &mut I, state: *mut *mut c_void) -> Status {
    let n = I::NAMES;
    if state.is_null() {
        return inst.fail(&format!("{}: {} pointer is NULL", n.get, n.state));
    }
    let snap = match inst.snapshot() {
        Ok(s) => s,
        Err(st) => return st,
    };
    unsafe {
        if (*state).is_null() {
            *state = Box::into_raw(Box::new(snap)) as *mut c_void;
        } else {
            match snapshot_ref::<I>(*state) {
                Some(existing) => *existing = snap,
                None => {
                    return inst.fail(&format!(
                        "{}: *{} is not a state of this FMU",
                        n.get, n.state
                    ));
                }
            }
        }
    }
    Status::Ok
}

/// fmiXFreeFMUState of `*state` (NULL: nothing to free).
///
/// # Safety
/// FMI pointer rules.
pub unsafe fn free<I: FmuStates>(inst: &mut I, state: *mut *mut c_void) -> Status {
    let n = I::NAMES;
    if let Err(s) = inst.check_free() {
        return s;
    }
    unsafe {
        if state.is_null() || (*state).is_null() {
            return Status::Ok;
        }
        if snapshot_ref::<I>(*state).is_none() {
            return inst.fail(&format!(
                "{}: *{} is not a state of this FMU",
                n.free, n.state
            ));
        }
        drop(Box::from_raw(*state as *mut Snapshot<I::M>));
        *state = core::ptr::null_mut();
    }
    Status::Ok
}

/// The snapshot behind `state`, cloned (`call` names the function in messages).
///
/// # Safety
/// FMI pointer rules.
pub unsafe fn cloned<I: FmuStates>(
    inst: &mut I,
    call: &str,
    state: *mut c_void,
) -> Result<Snapshot<I::M>, Status> {
    match unsafe { snapshot_ref::<I>(state) } {
        Some(s) => Ok(s.clone()),
        None => Err(inst.fail(&format!(
            "{call}: {} is NULL or not a state of this FMU",
            I::NAMES.state
        ))),
    }
}

/// The serialized bytes of an FMU state (`call` names the function in messages).
///
/// # Safety
/// FMI pointer rules.
pub unsafe fn serialized<I: FmuStates>(
    inst: &mut I,
    call: &str,
    state: *mut c_void,
) -> Result<Vec<u8>, Status> {
    let s = unsafe { cloned(inst, call, state) }?;
    inst.serialize(&s)
}

/// fmiXDeSerializeFMUState into `*state`.
///
/// # Safety
/// FMI pointer rules.
pub unsafe fn deserialize<I: FmuStates>(
    inst: &mut I,
    bytes: *const u8,
    size: usize,
    state: *mut *mut c_void,
) -> Status {
    let n = I::NAMES;
    let Some(b) = (unsafe { guard::slice(bytes, size) }) else {
        return inst.fail(&format!("{}: serializedState is NULL", n.deserialize));
    };
    if state.is_null() {
        return inst.fail(&format!("{}: {} pointer is NULL", n.deserialize, n.state));
    }
    let snap = match inst.deserialize(b) {
        Ok(s) => s,
        Err(st) => return st,
    };
    unsafe {
        match snapshot_ref::<I>(*state) {
            Some(existing) => *existing = snap,
            None => *state = Box::into_raw(Box::new(snap)) as *mut c_void,
        }
    }
    Status::Ok
}
