//! The shared library of PumaController.fmu (`binaries/<platform>/PumaController.so`): the FMI 2.0
//! functions of `fmi2-export` for the model of `puma-controller`.
//!
//! The export lives in a crate of its own so that the model crates export nothing: the
//! masters, the packer and the sidecar link both models side by side, which two sets of
//! unmangled `fmi2…` symbols would forbid.

fmi2_export::export_fmu!(puma_controller::PumaController);
