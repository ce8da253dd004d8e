//! The shared library of PumaPlant.fmu (`binaries/<platform>/PumaPlant.so`): the FMI 2.0
//! functions of `fmi2-export` and the FMI 3.0 functions of `fmi3-export` for the model of
//! `puma-plant`: one binary serves the FMI 2.0 and the FMI 3.0 archive.
//!
//! The export lives in a crate of its own so that the model crates export nothing: the
//! masters, the packer and the sidecar link both models side by side, which two sets of
//! unmangled `fmi2…`/`fmi3…` symbols would forbid.

fmi2_export::export_fmu!(puma_plant::PumaPlant);
fmi3_export::export_fmu3!(puma_plant::PumaPlant);
