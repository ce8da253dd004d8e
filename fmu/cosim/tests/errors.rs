//! Mistakes give a clear error: non-zero exit, a message that names the problem and says
//! what to do.

mod common;

use common::*;

fn fmu_args<'a>(plant: &'a str, controller: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut a = vec!["fmu", "--plant", plant, "--controller", controller];
    a.extend(extra);
    a
}

#[test]
fn unknown_variable_lists_close_names() {
    let (p, c) = fmus();
    let (p, c) = (p.to_str().unwrap(), c.to_str().unwrap());
    let e = cosim_err(&fmu_args(
        p,
        c,
        &["--t-end", "0.01", "--set-controller", "Kpp=1"],
    ));
    assert!(e.contains("\"Kpp\"") && e.contains("PumaController"), "{e}");
    assert!(e.contains("did you mean") && e.contains("Kp[1..6]"), "{e}");
    let e = cosim_err(&fmu_args(p, c, &["--set-plant", "fault.knd=constant"]));
    assert!(
        e.contains("\"fault.knd\"") && e.contains("fault.kind"),
        "{e}"
    );
    // The native mode checks the same table.
    let e = cosim_err(&["native", "--set-controller", "Kpp=1"]);
    assert!(e.contains("\"Kpp\"") && e.contains("Kp[1..6]"), "{e}");
}

#[test]
fn bad_enumeration_item_lists_the_items() {
    let (p, c) = fmus();
    let (p, c) = (p.to_str().unwrap(), c.to_str().unwrap());
    let e = cosim_err(&fmu_args(p, c, &["--set-plant", "fault.kind=constnt"]));
    assert!(e.contains("\"constnt\"") && e.contains("fault.kind"), "{e}");
    assert!(
        e.contains("did you mean constant") && e.contains("sine (3)"),
        "{e}"
    );
    let e = cosim_err(&fmu_args(p, c, &["--set-controller", "mode=7"]));
    assert!(e.contains("mode = 7") && e.contains("hybrid (3)"), "{e}");
    let e = cosim_err(&["native", "--set-controller", "preset=papr"]);
    assert!(e.contains("\"papr\"") && e.contains("paper (1)"), "{e}");
}

#[test]
fn missing_fmu_says_how_to_build_it() {
    let (_, c) = fmus();
    let missing = scratch("no-such-dir/PumaPlant.fmu");
    let e = cosim_err(&fmu_args(
        missing.to_str().unwrap(),
        c.to_str().unwrap(),
        &[],
    ));
    assert!(
        e.contains("PumaPlant.fmu") && e.contains("does not exist"),
        "{e}"
    );
    assert!(e.contains("bash fmu/build.sh"), "{e}");
    assert!(e.contains("--plant"), "{e}");
}

#[test]
fn swapped_fmus_are_named() {
    let (p, c) = fmus();
    let e = cosim_err(&fmu_args(c.to_str().unwrap(), p.to_str().unwrap(), &[]));
    assert!(
        e.contains("PumaController: q[1] is a Real input variable")
            && e.contains("--plant must be PumaPlant.fmu"),
        "{e}"
    );
}

/// An FMI call with an error status stops the run, naming the call, the instance, the
/// status and the FMU's own message.
#[test]
fn fmi_error_status_stops_the_run() {
    let (p, c) = fmus();
    let (p, c) = (p.to_str().unwrap(), c.to_str().unwrap());
    let e = cosim_err(&fmu_args(p, c, &["--set-plant", "payload=-1"]));
    assert!(
        e.contains("fmi2SetReal(payload = -1.0) on the plant returned fmi2Error")
            && e.contains("below its minimum 0"),
        "{e}"
    );
    // The plant validates its parameters when the master first reads its outputs in
    // initialization mode.
    let e = cosim_err(&fmu_args(
        p,
        c,
        &["--set-plant", "fault.kind=constant", "fault.t_off=1"],
    ));
    assert!(
        e.contains("fmi2GetReal(q[1..6], qd[1..6]) on the plant returned fmi2Error")
            && e.contains("fault.t_off = 1 must not be less than fault.t_on = 1.5"),
        "{e}"
    );
    // The controller validates its parameters in fmi2ExitInitializationMode.
    let e = cosim_err(&fmu_args(p, c, &["--set-controller", "traj.duration=0"]));
    assert!(
        e.contains("fmi2ExitInitializationMode on the controller returned fmi2Error")
            && e.contains("duration"),
        "{e}"
    );
    // The native mode reports the same failures of the same calls.
    let e = cosim_err(&[
        "native",
        "--set-plant",
        "fault.kind=constant",
        "fault.t_off=1",
    ]);
    assert!(
        e.contains("fmi2GetReal(q[1..6], qd[1..6]) on the plant returned fmi2Error")
            && e.contains("fault.t_off = 1 must not be less than fault.t_on = 1.5"),
        "{e}"
    );
    let e = cosim_err(&["native", "--set-controller", "traj.duration=0"]);
    assert!(
        e.contains("fmi2ExitInitializationMode on the controller returned fmi2Error")
            && e.contains("duration"),
        "{e}"
    );
}

#[test]
fn bad_command_lines() {
    let e = cosim_err(&["native", "--t-end", "1.0005"]);
    assert!(e.contains("whole number of steps"), "{e}");
    let e = cosim_err(&["native", "--stpe", "0.001"]);
    assert!(e.contains("unknown option \"--stpe\""), "{e}");
    let e = cosim_err(&["simulate"]);
    assert!(e.contains("puma-cosim fmu"), "{e}");
    let e = cosim_err(&["native", "--set-plant", "payload"]);
    assert!(e.contains("NAME=VALUE"), "{e}");
    let help = cosim_ok(&["--help"]);
    assert!(help.contains("--set-controller"));
}
