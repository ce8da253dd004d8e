//! The exported signatures agree with the FMI 3.0 headers (through the `fmi-sys` bindings of
//! `fmi3Functions.h`: all 75 functions, each named below), and the layer works on a toy
//! model: the
//! state machine (an error moves to Terminated), value checks, arrays of values, panics
//! caught.

use std::ffi::CString;

use fmi3_export::ffi::*;
// The fixture model of fmu/panic-toy (u, y, gain; vrs 1, 2, 3), exported into this binary.
include!("../../panic-toy/src/toy.rs");

fmi3_export::export_fmu3!(PanicToy);

#[test]
fn exported_signatures_match_the_fmi3_headers() {
    use fmi_sys::fmi3 as s;
    let _: s::fmi3GetVersionTYPE = Some(fmi3GetVersion);
    let _: s::fmi3SetDebugLoggingTYPE = Some(fmi3SetDebugLogging);
    let _: s::fmi3InstantiateModelExchangeTYPE = Some(fmi3InstantiateModelExchange);
    let _: s::fmi3InstantiateCoSimulationTYPE = Some(fmi3InstantiateCoSimulation);
    let _: s::fmi3InstantiateScheduledExecutionTYPE = Some(fmi3InstantiateScheduledExecution);
    let _: s::fmi3FreeInstanceTYPE = Some(fmi3FreeInstance);
    let _: s::fmi3EnterInitializationModeTYPE = Some(fmi3EnterInitializationMode);
    let _: s::fmi3ExitInitializationModeTYPE = Some(fmi3ExitInitializationMode);
    let _: s::fmi3EnterEventModeTYPE = Some(fmi3EnterEventMode);
    let _: s::fmi3TerminateTYPE = Some(fmi3Terminate);
    let _: s::fmi3ResetTYPE = Some(fmi3Reset);
    let _: s::fmi3GetFloat32TYPE = Some(fmi3GetFloat32);
    let _: s::fmi3GetFloat64TYPE = Some(fmi3GetFloat64);
    let _: s::fmi3GetInt8TYPE = Some(fmi3GetInt8);
    let _: s::fmi3GetUInt8TYPE = Some(fmi3GetUInt8);
    let _: s::fmi3GetInt16TYPE = Some(fmi3GetInt16);
    let _: s::fmi3GetUInt16TYPE = Some(fmi3GetUInt16);
    let _: s::fmi3GetInt32TYPE = Some(fmi3GetInt32);
    let _: s::fmi3GetUInt32TYPE = Some(fmi3GetUInt32);
    let _: s::fmi3GetInt64TYPE = Some(fmi3GetInt64);
    let _: s::fmi3GetUInt64TYPE = Some(fmi3GetUInt64);
    let _: s::fmi3GetBooleanTYPE = Some(fmi3GetBoolean);
    let _: s::fmi3GetStringTYPE = Some(fmi3GetString);
    let _: s::fmi3GetBinaryTYPE = Some(fmi3GetBinary);
    let _: s::fmi3GetClockTYPE = Some(fmi3GetClock);
    let _: s::fmi3SetFloat32TYPE = Some(fmi3SetFloat32);
    let _: s::fmi3SetFloat64TYPE = Some(fmi3SetFloat64);
    let _: s::fmi3SetInt8TYPE = Some(fmi3SetInt8);
    let _: s::fmi3SetUInt8TYPE = Some(fmi3SetUInt8);
    let _: s::fmi3SetInt16TYPE = Some(fmi3SetInt16);
    let _: s::fmi3SetUInt16TYPE = Some(fmi3SetUInt16);
    let _: s::fmi3SetInt32TYPE = Some(fmi3SetInt32);
    let _: s::fmi3SetUInt32TYPE = Some(fmi3SetUInt32);
    let _: s::fmi3SetInt64TYPE = Some(fmi3SetInt64);
    let _: s::fmi3SetUInt64TYPE = Some(fmi3SetUInt64);
    let _: s::fmi3SetBooleanTYPE = Some(fmi3SetBoolean);
    let _: s::fmi3SetStringTYPE = Some(fmi3SetString);
    let _: s::fmi3SetBinaryTYPE = Some(fmi3SetBinary);
    let _: s::fmi3SetClockTYPE = Some(fmi3SetClock);
    let _: s::fmi3GetNumberOfVariableDependenciesTYPE = Some(fmi3GetNumberOfVariableDependencies);
    let _: s::fmi3GetVariableDependenciesTYPE = Some(fmi3GetVariableDependencies);
    let _: s::fmi3GetFMUStateTYPE = Some(fmi3GetFMUState);
    let _: s::fmi3SetFMUStateTYPE = Some(fmi3SetFMUState);
    let _: s::fmi3FreeFMUStateTYPE = Some(fmi3FreeFMUState);
    let _: s::fmi3SerializedFMUStateSizeTYPE = Some(fmi3SerializedFMUStateSize);
    let _: s::fmi3SerializeFMUStateTYPE = Some(fmi3SerializeFMUState);
    let _: s::fmi3DeserializeFMUStateTYPE = Some(fmi3DeserializeFMUState);
    let _: s::fmi3GetDirectionalDerivativeTYPE = Some(fmi3GetDirectionalDerivative);
    let _: s::fmi3GetAdjointDerivativeTYPE = Some(fmi3GetAdjointDerivative);
    let _: s::fmi3EnterConfigurationModeTYPE = Some(fmi3EnterConfigurationMode);
    let _: s::fmi3ExitConfigurationModeTYPE = Some(fmi3ExitConfigurationMode);
    let _: s::fmi3GetIntervalDecimalTYPE = Some(fmi3GetIntervalDecimal);
    let _: s::fmi3GetIntervalFractionTYPE = Some(fmi3GetIntervalFraction);
    let _: s::fmi3GetShiftDecimalTYPE = Some(fmi3GetShiftDecimal);
    let _: s::fmi3GetShiftFractionTYPE = Some(fmi3GetShiftFraction);
    let _: s::fmi3SetIntervalDecimalTYPE = Some(fmi3SetIntervalDecimal);
    let _: s::fmi3SetIntervalFractionTYPE = Some(fmi3SetIntervalFraction);
    let _: s::fmi3SetShiftDecimalTYPE = Some(fmi3SetShiftDecimal);
    let _: s::fmi3SetShiftFractionTYPE = Some(fmi3SetShiftFraction);
    let _: s::fmi3EvaluateDiscreteStatesTYPE = Some(fmi3EvaluateDiscreteStates);
    let _: s::fmi3UpdateDiscreteStatesTYPE = Some(fmi3UpdateDiscreteStates);
    let _: s::fmi3EnterContinuousTimeModeTYPE = Some(fmi3EnterContinuousTimeMode);
    let _: s::fmi3CompletedIntegratorStepTYPE = Some(fmi3CompletedIntegratorStep);
    let _: s::fmi3SetTimeTYPE = Some(fmi3SetTime);
    let _: s::fmi3SetContinuousStatesTYPE = Some(fmi3SetContinuousStates);
    let _: s::fmi3GetContinuousStateDerivativesTYPE = Some(fmi3GetContinuousStateDerivatives);
    let _: s::fmi3GetEventIndicatorsTYPE = Some(fmi3GetEventIndicators);
    let _: s::fmi3GetContinuousStatesTYPE = Some(fmi3GetContinuousStates);
    let _: s::fmi3GetNominalsOfContinuousStatesTYPE = Some(fmi3GetNominalsOfContinuousStates);
    let _: s::fmi3GetNumberOfEventIndicatorsTYPE = Some(fmi3GetNumberOfEventIndicators);
    let _: s::fmi3GetNumberOfContinuousStatesTYPE = Some(fmi3GetNumberOfContinuousStates);
    let _: s::fmi3EnterStepModeTYPE = Some(fmi3EnterStepMode);
    let _: s::fmi3GetOutputDerivativesTYPE = Some(fmi3GetOutputDerivatives);
    let _: s::fmi3DoStepTYPE = Some(fmi3DoStep);
    let _: s::fmi3ActivateModelPartitionTYPE = Some(fmi3ActivateModelPartition);
    // One byte, as the header's C bool.
    assert_eq!(std::mem::size_of::<fmi3Boolean>(), 1);
    assert_eq!(s::fmi3Status_fmi3Error, fmi3Error);
    assert_eq!(s::fmi3DependencyKind_fmi3Dependent, fmi3Dependent);
}

unsafe extern "C" fn collect(
    _env: *mut std::ffi::c_void,
    status: u32,
    _cat: fmi3String,
    msg: fmi3String,
) {
    let text = unsafe { std::ffi::CStr::from_ptr(msg) }
        .to_string_lossy()
        .into_owned();
    LOG.with(|l| l.borrow_mut().push((status, text)));
}

thread_local! {
    static LOG: std::cell::RefCell<Vec<(u32, String)>> = const { std::cell::RefCell::new(Vec::new()) };
}

fn messages() -> String {
    LOG.with(|l| {
        l.borrow()
            .iter()
            .map(|(_, m)| m.clone())
            .collect::<Vec<_>>()
            .join(" | ")
    })
}

fn instantiate(token: &str, resources: Option<&str>) -> fmi3Instance {
    let name = CString::new("toy").unwrap();
    let token = CString::new(token).unwrap();
    let res = resources.map(|r| CString::new(r).unwrap());
    unsafe {
        fmi3InstantiateCoSimulation(
            name.as_ptr(),
            token.as_ptr(),
            res.as_ref().map_or(std::ptr::null(), |r| r.as_ptr()),
            false,
            false,
            false,
            false,
            std::ptr::null(),
            0,
            std::ptr::null_mut(),
            Some(collect),
            None,
        )
    }
}

fn step(c: fmi3Instance, t: f64, h: f64) -> (fmi3Status, f64) {
    let (mut event, mut stop, mut early, mut last) = (false, false, false, 0.0);
    let s = unsafe { fmi3DoStep(c, t, h, true, &mut event, &mut stop, &mut early, &mut last) };
    assert!(!event && !stop && !early);
    (s, last)
}

#[test]
fn the_layer_drives_a_model_through_the_fmi3_states() {
    assert!(instantiate("{other}", Some("/tmp/")).is_null());
    assert!(messages().contains("instantiationToken"), "{}", messages());
    // The resource path with and without its trailing separator, and NULL.
    for res in [
        Some("/tmp/toy/resources/"),
        Some("/tmp/toy/resources"),
        None,
    ] {
        let c = instantiate("{fmi2-panic-toy}", res);
        assert!(!c.is_null(), "{res:?}: {}", messages());
        unsafe { fmi3FreeInstance(c) };
    }
    let c = instantiate("{fmi2-panic-toy}", None);
    let (u, y, gain) = (1u32, 2u32, 3u32);
    unsafe {
        // A step before initialization: fmi3Error, and the instance is in Terminated.
        assert_eq!(step(c, 0.0, 0.1).0, fmi3Error);
        assert!(messages().contains("fmi3DoStep is not allowed in state Instantiated"));
        assert_eq!(
            fmi3EnterInitializationMode(c, false, 0.0, 0.0, false, 0.0),
            fmi3Error
        );
        assert!(
            messages().contains("not allowed in state Terminated"),
            "{}",
            messages()
        );
        assert_eq!(fmi3Reset(c), fmi3OK);
        assert_eq!(
            fmi3EnterInitializationMode(c, false, 0.0, 0.0, false, 0.0),
            fmi3OK
        );
        // A value above its maximum is refused, naming it; Terminated again.
        assert_eq!(fmi3SetFloat64(c, &gain, 1, &20.0, 1), fmi3Error);
        assert!(
            messages().contains("gain = 20 is above its maximum 10"),
            "{}",
            messages()
        );
        assert_eq!(fmi3Reset(c), fmi3OK);
        assert_eq!(
            fmi3EnterInitializationMode(c, false, 0.0, 0.0, false, 0.0),
            fmi3OK
        );
        // nValues must be the values the value references hold.
        let two = [3.0, 4.0];
        assert_eq!(fmi3SetFloat64(c, &gain, 1, two.as_ptr(), 2), fmi3Error);
        assert!(
            messages().contains("hold 1 values, the call passes nValues = 2"),
            "{}",
            messages()
        );
        assert_eq!(fmi3Reset(c), fmi3OK);
        assert_eq!(
            fmi3EnterInitializationMode(c, false, 0.0, 0.0, false, 0.0),
            fmi3OK
        );
        assert_eq!(fmi3SetFloat64(c, &gain, 1, &3.0, 1), fmi3OK);
        // A type no variable has: the variable's own type is named.
        let mut f32s = [0f32];
        assert_eq!(fmi3GetFloat32(c, &y, 1, f32s.as_mut_ptr(), 1), fmi3Error);
        assert!(
            messages().contains("y (value reference 2) is a Float64 variable"),
            "{}",
            messages()
        );
        assert_eq!(fmi3Reset(c), fmi3OK);
        assert_eq!(
            fmi3EnterInitializationMode(c, false, 0.0, 0.0, false, 0.0),
            fmi3OK
        );
        assert_eq!(fmi3SetFloat64(c, &gain, 1, &3.0, 1), fmi3OK);
        assert_eq!(fmi3ExitInitializationMode(c), fmi3OK);
        assert_eq!(
            fmi3SetFloat64(c, &gain, 1, &4.0, 1),
            fmi3Error,
            "fixed after initialization"
        );
        assert_eq!(fmi3Reset(c), fmi3OK);
        assert_eq!(
            fmi3EnterInitializationMode(c, false, 0.0, 0.0, false, 0.0),
            fmi3OK
        );
        assert_eq!(fmi3SetFloat64(c, &gain, 1, &3.0, 1), fmi3OK);
        assert_eq!(fmi3ExitInitializationMode(c), fmi3OK);
        assert_eq!(fmi3SetFloat64(c, &u, 1, &1.0, 1), fmi3OK);
        assert_eq!(step(c, 0.0, 0.5), (fmi3OK, 0.5));
        // Variable communication step sizes; time (value reference 0) and y in one call.
        assert_eq!(step(c, 0.5, 0.25), (fmi3OK, 0.75));
        let mut out = [0.0; 2];
        let vrs = [0u32, y];
        assert_eq!(
            fmi3GetFloat64(c, vrs.as_ptr(), 2, out.as_mut_ptr(), 2),
            fmi3OK
        );
        assert_eq!(out, [0.75, 3.0 * 0.75]);
        // A failing step leaves the model unchanged and the values readable (Terminated).
        assert_eq!(fmi3SetFloat64(c, &u, 1, &-1.0, 1), fmi3OK);
        assert_eq!(step(c, 0.75, 0.25), (fmi3Error, 0.75));
        assert_eq!(fmi3GetFloat64(c, &y, 1, out.as_mut_ptr(), 1), fmi3OK);
        assert_eq!(out[0], 3.0 * 0.75);
        assert_eq!(
            step(c, 0.75, 0.25).0,
            fmi3Error,
            "Terminated: no more steps"
        );
        // A panic inside the model becomes fmi3Fatal, not an abort of this process.
        assert_eq!(fmi3Reset(c), fmi3OK);
        assert_eq!(
            fmi3EnterInitializationMode(c, false, 0.0, 0.0, false, 0.0),
            fmi3OK
        );
        assert_eq!(fmi3ExitInitializationMode(c), fmi3OK);
        assert_eq!(fmi3SetFloat64(c, &u, 1, &13.0, 1), fmi3OK);
        assert_eq!(step(c, 0.0, 0.1).0, fmi3Fatal);
        assert!(
            messages().contains("panic: unlucky input u = 13"),
            "{}",
            messages()
        );
        assert_eq!(
            fmi3GetFloat64(c, &y, 1, out.as_mut_ptr(), 1),
            fmi3Error,
            "Fatal: nothing but free"
        );
        fmi3FreeInstance(c);
    }
}
