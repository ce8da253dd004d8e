//! The exported signatures agree with the FMI 2.0 headers (through the `fmi-sys` bindings),
//! and the layer works on a toy model: state machine, value checks, panics caught.

use std::ffi::CString;

use fmi2_export::ffi::*;
// The fixture model of fmu/panic-toy (u, y, gain; vrs 1, 2, 3), exported into this binary.
include!("../../panic-toy/src/toy.rs");

fmi2_export::export_fmu!(PanicToy);

#[test]
fn exported_signatures_match_the_fmi2_headers() {
    use fmi_sys::fmi2 as s;
    let _: s::fmi2GetTypesPlatformTYPE = Some(fmi2GetTypesPlatform);
    let _: s::fmi2GetVersionTYPE = Some(fmi2GetVersion);
    let _: s::fmi2SetDebugLoggingTYPE = Some(fmi2SetDebugLogging);
    let _: s::fmi2FreeInstanceTYPE = Some(fmi2FreeInstance);
    let _: s::fmi2SetupExperimentTYPE = Some(fmi2SetupExperiment);
    let _: s::fmi2EnterInitializationModeTYPE = Some(fmi2EnterInitializationMode);
    let _: s::fmi2ExitInitializationModeTYPE = Some(fmi2ExitInitializationMode);
    let _: s::fmi2TerminateTYPE = Some(fmi2Terminate);
    let _: s::fmi2ResetTYPE = Some(fmi2Reset);
    let _: s::fmi2GetRealTYPE = Some(fmi2GetReal);
    let _: s::fmi2GetIntegerTYPE = Some(fmi2GetInteger);
    let _: s::fmi2GetBooleanTYPE = Some(fmi2GetBoolean);
    let _: s::fmi2GetStringTYPE = Some(fmi2GetString);
    let _: s::fmi2SetRealTYPE = Some(fmi2SetReal);
    let _: s::fmi2SetIntegerTYPE = Some(fmi2SetInteger);
    let _: s::fmi2SetBooleanTYPE = Some(fmi2SetBoolean);
    let _: s::fmi2SetStringTYPE = Some(fmi2SetString);
    let _: s::fmi2GetFMUstateTYPE = Some(fmi2GetFMUstate);
    let _: s::fmi2SetFMUstateTYPE = Some(fmi2SetFMUstate);
    let _: s::fmi2FreeFMUstateTYPE = Some(fmi2FreeFMUstate);
    let _: s::fmi2SerializedFMUstateSizeTYPE = Some(fmi2SerializedFMUstateSize);
    let _: s::fmi2SerializeFMUstateTYPE = Some(fmi2SerializeFMUstate);
    let _: s::fmi2DeSerializeFMUstateTYPE = Some(fmi2DeSerializeFMUstate);
    let _: s::fmi2GetDirectionalDerivativeTYPE = Some(fmi2GetDirectionalDerivative);
    let _: s::fmi2SetRealInputDerivativesTYPE = Some(fmi2SetRealInputDerivatives);
    let _: s::fmi2GetRealOutputDerivativesTYPE = Some(fmi2GetRealOutputDerivatives);
    let _: s::fmi2DoStepTYPE = Some(fmi2DoStep);
    let _: s::fmi2CancelStepTYPE = Some(fmi2CancelStep);
    let _: s::fmi2GetStatusTYPE = Some(fmi2GetStatus);
    let _: s::fmi2GetRealStatusTYPE = Some(fmi2GetRealStatus);
    let _: s::fmi2GetIntegerStatusTYPE = Some(fmi2GetIntegerStatus);
    let _: s::fmi2GetBooleanStatusTYPE = Some(fmi2GetBooleanStatus);
    let _: s::fmi2GetStringStatusTYPE = Some(fmi2GetStringStatus);
    // Model exchange.
    let _: s::fmi2EnterEventModeTYPE = Some(fmi2EnterEventMode);
    // fmi2NewDiscreteStates takes our own fmi2EventInfo: the layout is checked below.
    let _: unsafe extern "C" fn(fmi2Component, *mut fmi2EventInfo) -> fmi2Status =
        fmi2NewDiscreteStates;
    let _: s::fmi2EnterContinuousTimeModeTYPE = Some(fmi2EnterContinuousTimeMode);
    let _: s::fmi2CompletedIntegratorStepTYPE = Some(fmi2CompletedIntegratorStep);
    let _: s::fmi2SetTimeTYPE = Some(fmi2SetTime);
    let _: s::fmi2SetContinuousStatesTYPE = Some(fmi2SetContinuousStates);
    let _: s::fmi2GetDerivativesTYPE = Some(fmi2GetDerivatives);
    let _: s::fmi2GetEventIndicatorsTYPE = Some(fmi2GetEventIndicators);
    let _: s::fmi2GetContinuousStatesTYPE = Some(fmi2GetContinuousStates);
    let _: s::fmi2GetNominalsOfContinuousStatesTYPE = Some(fmi2GetNominalsOfContinuousStates);
    assert_eq!(
        std::mem::size_of::<fmi2EventInfo>(),
        std::mem::size_of::<s::fmi2EventInfo>()
    );
    assert_eq!(
        std::mem::offset_of!(fmi2EventInfo, nextEventTime),
        std::mem::offset_of!(s::fmi2EventInfo, nextEventTime)
    );
    // fmi2Instantiate takes our own callback struct: its layout must be the header's.
    use std::mem::{align_of, offset_of, size_of};
    assert_eq!(
        size_of::<fmi2CallbackFunctions>(),
        size_of::<s::fmi2CallbackFunctions>()
    );
    assert_eq!(
        align_of::<fmi2CallbackFunctions>(),
        align_of::<s::fmi2CallbackFunctions>()
    );
    assert_eq!(
        offset_of!(fmi2CallbackFunctions, logger),
        offset_of!(s::fmi2CallbackFunctions, logger)
    );
    assert_eq!(
        offset_of!(fmi2CallbackFunctions, allocateMemory),
        offset_of!(s::fmi2CallbackFunctions, allocateMemory)
    );
    assert_eq!(
        offset_of!(fmi2CallbackFunctions, freeMemory),
        offset_of!(s::fmi2CallbackFunctions, freeMemory)
    );
    assert_eq!(
        offset_of!(fmi2CallbackFunctions, stepFinished),
        offset_of!(s::fmi2CallbackFunctions, stepFinished)
    );
    assert_eq!(
        offset_of!(fmi2CallbackFunctions, componentEnvironment),
        offset_of!(s::fmi2CallbackFunctions, componentEnvironment)
    );
    let _: unsafe extern "C" fn(
        fmi2String,
        fmi2Type,
        fmi2String,
        fmi2String,
        *const fmi2CallbackFunctions,
        fmi2Boolean,
        fmi2Boolean,
    ) -> fmi2Component = fmi2Instantiate;
    assert_eq!(s::fmi2Status_fmi2Error, fmi2Error);
    assert_eq!(s::fmi2Type_fmi2CoSimulation, fmi2CoSimulation);
}

fn instantiate(guid: &str) -> fmi2Component {
    let name = CString::new("toy").unwrap();
    let guid = CString::new(guid).unwrap();
    unsafe {
        fmi2Instantiate(
            name.as_ptr(),
            fmi2CoSimulation,
            guid.as_ptr(),
            c"".as_ptr(),
            std::ptr::null(),
            0,
            0,
        )
    }
}

#[test]
fn the_layer_drives_a_model_through_the_standard_states() {
    assert!(instantiate("{other}").is_null());
    let c = instantiate("{fmi2-panic-toy}");
    assert!(!c.is_null());
    unsafe {
        let (u, y, gain) = (1u32, 2u32, 3u32);
        assert_eq!(
            fmi2DoStep(c, 0.0, 0.1, 1),
            fmi2Error,
            "no step before initialization"
        );
        assert_eq!(fmi2Reset(c), fmi2OK);
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), fmi2OK);
        assert_eq!(fmi2EnterInitializationMode(c), fmi2OK);
        assert_eq!(fmi2SetReal(c, &gain, 1, &20.0), fmi2Error, "above max");
        assert_eq!(fmi2Reset(c), fmi2OK);
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), fmi2OK);
        assert_eq!(fmi2EnterInitializationMode(c), fmi2OK);
        assert_eq!(fmi2SetReal(c, &gain, 1, &3.0), fmi2OK);
        assert_eq!(
            fmi2SetReal(c, &y, 1, &1.0),
            fmi2Error,
            "outputs are not settable"
        );
        assert_eq!(fmi2Reset(c), fmi2OK);
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), fmi2OK);
        assert_eq!(fmi2EnterInitializationMode(c), fmi2OK);
        assert_eq!(fmi2SetReal(c, &gain, 1, &3.0), fmi2OK);
        assert_eq!(fmi2ExitInitializationMode(c), fmi2OK);
        assert_eq!(
            fmi2SetReal(c, &gain, 1, &4.0),
            fmi2Error,
            "fixed parameter after initialization"
        );
        assert_eq!(fmi2Reset(c), fmi2OK);
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), fmi2OK);
        assert_eq!(fmi2EnterInitializationMode(c), fmi2OK);
        assert_eq!(fmi2SetReal(c, &gain, 1, &3.0), fmi2OK);
        assert_eq!(fmi2ExitInitializationMode(c), fmi2OK);
        assert_eq!(fmi2SetReal(c, &u, 1, &1.0), fmi2OK);
        assert_eq!(fmi2DoStep(c, 0.0, 0.5, 1), fmi2OK);
        // Variable communication step sizes.
        assert_eq!(fmi2DoStep(c, 0.5, 0.25, 1), fmi2OK);
        let mut out = 0.0;
        assert_eq!(fmi2GetReal(c, &y, 1, &mut out), fmi2OK);
        assert_eq!(out, 3.0 * 0.75);
        let mut t = 0.0;
        assert_eq!(fmi2GetRealStatus(c, fmi2LastSuccessfulTime, &mut t), fmi2OK);
        assert_eq!(t, 0.75);
        // A failing step leaves the model unchanged and the values readable.
        assert_eq!(fmi2SetReal(c, &u, 1, &-1.0), fmi2OK);
        assert_eq!(fmi2DoStep(c, 0.75, 0.25, 1), fmi2Error);
        assert_eq!(fmi2GetReal(c, &y, 1, &mut out), fmi2OK);
        assert_eq!(out, 3.0 * 0.75);
        assert_eq!(
            fmi2DoStep(c, 0.75, 0.25, 1),
            fmi2Error,
            "Error state: no more steps"
        );
        // A panic inside the model becomes fmi2Fatal, not an abort of this process.
        assert_eq!(fmi2Reset(c), fmi2OK);
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), fmi2OK);
        assert_eq!(fmi2EnterInitializationMode(c), fmi2OK);
        assert_eq!(fmi2ExitInitializationMode(c), fmi2OK);
        assert_eq!(fmi2SetReal(c, &u, 1, &13.0), fmi2OK);
        assert_eq!(fmi2DoStep(c, 0.0, 0.1, 1), fmi2Fatal);
        assert_eq!(
            fmi2GetReal(c, &y, 1, &mut out),
            fmi2Error,
            "Fatal: nothing but free"
        );
        fmi2FreeInstance(c);
    }
}
