//! A test fixture, never shipped: the smallest FMU of `fmi2-export` and `fmi3-export`, whose
//! fmi2DoStep / fmi3DoStep panics when its input is 13, so that tests can check the layers'
//! `catch_unwind` guard (fmi2Fatal / fmi3Fatal, a logged reason, the host process alive) on
//! every platform the FMUs are built for (tests/platforms/test_win64.py runs its linux64 and
//! win64 builds). Variables, in value-reference order (the same in both standards: all scalars):
//! u (vr 1, input), y (vr 2, output, y' = gain·u), gain (vr 3, parameter); u < 0 makes the
//! step fail with fmi2Error / fmi3Error. The model (toy.rs) is also the one
//! fmu/fmi2/tests/abi.rs and fmu/fmi3/tests/abi.rs drive in-process.

include!("toy.rs");

fmi2_export::export_fmu!(PanicToy);
fmi3_export::export_fmu3!(PanicToy);
