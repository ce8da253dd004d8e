"""Builds the foreign controller FMUs of the tests and of the README's worked example from
controller.c, with gcc against the FMI 2.0 and FMI 3.0 headers fmpy ships (fmpy/c-code), not
with this project's Rust export layer:

    .venv/bin/python examples/foreign/build.py [--out DIR] [--model PidDeg|PidDeg3|PdGravity]

writes DIR/PidDeg.fmu, DIR/PidDeg3.fmu and DIR/PdGravity.fmu (default out/foreign/):
co-simulation only; PidDeg and PdGravity FMI 2.0 (binaries/linux64), PidDeg3 FMI 3.0
(binaries/x86_64-linux, controller.c built with -DFMI3). Each model's variable table below is
the one source of its modelDescription.xml (FMI 2.0 `<ScalarVariable><Real>` or FMI 3.0
`<Float64>`) and of the C header model.h (value references, units, start values).

- PidDeg: PID in degrees, other names than PumaController (theta, omega, theta_ref,
  omega_ref -> u), its own sample period Ts = 2 ms, no model of the arm.
- PidDeg3: the same law, names, units and start values as an FMI 3.0 co-simulation FMU
  (instantiationToken, fmi3DoStep in step mode; the measured angles and rates take their units
  from declared types, `<Float64Type name="Angle" unit="deg">`, the rest from `unit`).
- PdGravity: PD in radians with gravity feed-forward on joints 2 and 3,
  g2 = g_c2 cos q2 + g_c23 cos(q2+q3) + g_s23 sin(q2+q3), g3 = g_c23 cos(q2+q3) + g_s23 sin(q2+q3)
  (coefficients fitted to roboticstoolbox-python's Puma560 with 2.5 kg), every `period` = 1 ms.
"""

from __future__ import annotations

import argparse
import hashlib
import pathlib
import subprocess
import sys
import tempfile
import zipfile
from xml.sax.saxutils import quoteattr

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parent.parent
DEG = 0.017453292519943295  # rad per degree


def _arr(name, causality, unit, start, description):
    return [(f"{name}[{i}]", causality, unit, s, description) for i, s in enumerate(start, 1)]


def _pid_deg():
    rad = 180 / 3.141592653589793
    goal = [1.5, 3.0, 4.0, 1.5, 1.5, 1.5]
    return {
        "define": "LAW_PID_DEG",
        "description": "Independent-joint PID in degrees with its own sample period "
        "(a foreign controller of the tests)",
        "groups": {
            "POS": _arr("theta", "input", "deg", [rad] * 6, "Measured joint angle"),
            "RATE": _arr("omega", "input", "deg/s", [0.0] * 6, "Measured joint rate"),
            "REF": _arr("theta_ref", "input", "deg", [g * rad for g in goal], "Reference joint angle"),
            "RATE_REF": _arr("omega_ref", "input", "deg/s", [0.0] * 6, "Reference joint rate"),
            "OUT": _arr("u", "output", "N.m", [0.0] * 6, "Joint torque command"),
            "KP": _arr("Kp", "parameter", "N.m/deg", [35.0, 70.0, 26.0, 3.5, 3.5, 3.5], "Proportional gain"),
            "KI": _arr("Ki", "parameter", "N.m/(deg.s)", [70.0, 140.0, 70.0, 8.7, 8.7, 8.7], "Integral gain"),
            "KD": _arr("Kd", "parameter", "N.m.s/deg", [1.75, 5.2, 1.05, 0.17, 0.17, 0.17], "Derivative gain"),
            "PERIOD": [("Ts", "parameter", "s", 0.002, "Sample period (0: every step)")],
        },
    }


def _pd_gravity():
    return {
        "define": "LAW_PD_GRAVITY",
        "description": "Independent-joint PD with gravity feed-forward on joints 2 and 3 "
        "(a foreign controller of the tests)",
        "groups": {
            "POS": _arr("joint_angle", "input", "rad", [1.0] * 6, "Measured joint angle"),
            "RATE": _arr("joint_rate", "input", "rad/s", [0.0] * 6, "Measured joint rate"),
            "REF": _arr("angle_ref", "input", "rad", [1.0] * 6, "Reference joint angle"),
            "RATE_REF": _arr("rate_ref", "input", "rad/s", [0.0] * 6, "Reference joint rate"),
            "OUT": _arr("torque", "output", "N.m", [0.0] * 6, "Joint torque command"),
            "KP": _arr("P", "parameter", "N.m/rad", [2000.0, 4000.0, 1500.0, 200.0, 200.0, 200.0], "Proportional gain"),
            "KD": _arr("D", "parameter", "N.m.s/rad", [100.0, 300.0, 60.0, 10.0, 10.0, 10.0], "Derivative gain"),
            "G_C2": [("g_c2", "parameter", "N.m", 47.8, "Gravity feed-forward: cos(q2) coefficient of joint 2")],
            "G_C23": [("g_c23", "parameter", "N.m", 0.73, "Gravity feed-forward: cos(q2+q3) coefficient")],
            "G_S23": [("g_s23", "parameter", "N.m", -19.39, "Gravity feed-forward: sin(q2+q3) coefficient")],
            "PERIOD": [("period", "parameter", "s", 0.001, "Sample period (0: every step)")],
        },
    }


def _pid_deg3():
    return {
        **_pid_deg(),
        "fmi": "3.0",
        "description": "Independent-joint PID in degrees with its own sample period, FMI 3.0 "
        "(a foreign controller of the tests)",
    }


MODELS = {"PidDeg": _pid_deg, "PidDeg3": _pid_deg3, "PdGravity": _pd_gravity}
# FMI 3.0: the types the inputs of these groups are declared with (their unit comes from it).
DECLARED_TYPES = {"POS": ("Angle", "deg"), "RATE": ("AngularVelocity", "deg/s")}

UNITS = {  # name -> (BaseUnit exponents, factor)
    "rad": ('rad="1"', 1.0),
    "deg": ('rad="1"', DEG),
    "rad/s": ('rad="1" s="-1"', 1.0),
    "deg/s": ('rad="1" s="-1"', DEG),
    "N.m": ('kg="1" m="2" s="-2"', 1.0),
    "s": ('s="1"', 1.0),
    "N.m/rad": ('kg="1" m="2" s="-2" rad="-1"', 1.0),
    "N.m.s/rad": ('kg="1" m="2" s="-1" rad="-1"', 1.0),
    "N.m/deg": ('kg="1" m="2" s="-2" rad="-1"', 1 / DEG),
    "N.m/(deg.s)": ('kg="1" m="2" s="-3" rad="-1"', 1 / DEG),
    "N.m.s/deg": ('kg="1" m="2" s="-1" rad="-1"', 1 / DEG),
}


def table(model: str) -> list:
    """(name, causality, unit, start, description, group) in value-reference order (1-based)."""
    rows = []
    for group, items in MODELS[model]()["groups"].items():
        rows.extend((*it, group) for it in items)
    return rows


def guid(model: str) -> str:
    """A GUID that changes with the variable table."""
    h = hashlib.sha256(repr((model, table(model))).encode()).hexdigest()
    return "{" + f"{h[:8]}-{h[8:12]}-{h[12:16]}-{h[16:20]}-{h[20:32]}" + "}"


def fmi_version(model: str) -> str:
    """The model's FMI version, "2.0" or "3.0"."""
    return MODELS[model]().get("fmi", "2.0")


def _unit_definitions(rows) -> str:
    used = sorted({r[2] for r in rows})
    return "".join(
        f'    <Unit name="{u}"><BaseUnit {UNITS[u][0]}'
        + (f' factor="{UNITS[u][1]!r}"' if UNITS[u][1] != 1.0 else "")
        + "/></Unit>\n"
        for u in used
        if u in UNITS
    )


def model_description3(model: str) -> str:
    """modelDescription.xml of an FMI 3.0 model, from its table: `<Float64>` scalars, the
    instantiationToken, co-simulation without event mode or FMU states."""
    spec = MODELS[model]()
    rows = table(model)
    declared = {g: t for g, t in DECLARED_TYPES.items() if any(r[5] == g for r in rows)}
    types = "".join(f'    <Float64Type name="{name}" unit="{unit}"/>\n' for name, unit in declared.values())
    # FMI 3.0 wants its independent variable declared: value reference 0, the time the
    # instance reached (model.h's slot 0).
    vars_ = [
        '    <Float64 name="time" valueReference="0" description="Simulation time" causality="independent" '
        'variability="continuous" unit="s"/>\n'
    ]
    outputs = []
    for vr, (name, causality, unit, start, desc, group) in enumerate(rows, 1):
        variability = "fixed" if causality == "parameter" else ("discrete" if causality == "output" else "continuous")
        extra = ' initial="calculated"' if causality == "output" else f' start="{start!r}"'
        typed = (
            f' declaredType="{declared[group][0]}"'
            if group in declared and declared[group][1] == unit
            else f' unit="{unit}"'
        )
        vars_.append(
            f'    <Float64 name="{name}" valueReference="{vr}" description={quoteattr(desc)} '
            f'causality="{causality}" variability="{variability}"{typed}{extra}/>\n'
        )
        if causality == "output":
            outputs.append(vr)
    outs = "".join(f'    <Output valueReference="{vr}" dependencies=""/>\n' for vr in outputs)
    init = "".join(f'    <InitialUnknown valueReference="{vr}" dependencies=""/>\n' for vr in outputs)
    return (
        '<?xml version="1.0" encoding="UTF-8"?>\n'
        f'<fmiModelDescription fmiVersion="3.0" modelName="{model}" instantiationToken="{guid(model)}" '
        f"description={quoteattr(spec['description'])} "
        'generationTool="examples/foreign/build.py (gcc, fmpy headers)" variableNamingConvention="structured">\n'
        f'  <CoSimulation modelIdentifier="{model}" canHandleVariableCommunicationStepSize="true" '
        'hasEventMode="false" canGetAndSetFMUState="false" canSerializeFMUState="false"/>\n'
        f"  <UnitDefinitions>\n{_unit_definitions(rows)}  </UnitDefinitions>\n"
        f"  <TypeDefinitions>\n{types}  </TypeDefinitions>\n"
        f'  <DefaultExperiment startTime="0" stopTime="6" stepSize="0.001"/>\n'
        f"  <ModelVariables>\n{''.join(vars_)}  </ModelVariables>\n"
        f"  <ModelStructure>\n{outs}{init}  </ModelStructure>\n"
        "</fmiModelDescription>\n"
    )


def model_description(model: str) -> str:
    """modelDescription.xml of a model, from its table (FMI 2.0; `model_description3` for
    an FMI 3.0 model)."""
    if fmi_version(model) == "3.0":
        return model_description3(model)
    spec = MODELS[model]()
    rows = table(model)
    units = _unit_definitions(rows)
    vars_ = []
    outputs = []
    for vr, (name, causality, unit, start, desc, _) in enumerate(rows, 1):
        variability = "fixed" if causality == "parameter" else ("discrete" if causality == "output" else "continuous")
        start_attr = "" if causality == "output" else f' start="{start!r}"'
        vars_.append(
            f'    <ScalarVariable name="{name}" valueReference="{vr}" description={quoteattr(desc)} '
            f'causality="{causality}" variability="{variability}"'
            + (' initial="calculated"' if causality == "output" else "")
            + f'><Real unit="{unit}"{start_attr}/></ScalarVariable>\n'
        )
        if causality == "output":
            outputs.append(vr)
    outs = "".join(f'      <Unknown index="{vr}" dependencies=""/>\n' for vr in outputs)
    return (
        '<?xml version="1.0" encoding="UTF-8"?>\n'
        f'<fmiModelDescription fmiVersion="2.0" modelName="{model}" guid="{guid(model)}" '
        f"description={quoteattr(spec['description'])} "
        'generationTool="examples/foreign/build.py (gcc, fmpy headers)" variableNamingConvention="structured" '
        'numberOfEventIndicators="0">\n'
        f'  <CoSimulation modelIdentifier="{model}" canHandleVariableCommunicationStepSize="true" '
        'canNotUseMemoryManagementFunctions="true"/>\n'
        f"  <UnitDefinitions>\n{units}  </UnitDefinitions>\n"
        f'  <DefaultExperiment startTime="0" stopTime="6" stepSize="0.001"/>\n'
        f"  <ModelVariables>\n{''.join(vars_)}  </ModelVariables>\n"
        f"  <ModelStructure>\n    <Outputs>\n{outs}    </Outputs>\n"
        f"    <InitialUnknowns>\n{outs}    </InitialUnknowns>\n  </ModelStructure>\n"
        "</fmiModelDescription>\n"
    )


def header(model: str) -> str:
    """model.h of a model: value references of each group, start values, causalities."""
    rows = table(model)
    first = {}
    for vr, r in enumerate(rows, 1):
        first.setdefault(r[5], vr)
    lines = [f"#define NVARS {len(rows)}", f'#define MODEL_GUID "{guid(model)}"']
    lines += [f"#define VR_{g} {vr}" for g, vr in first.items()]
    starts = ", ".join(["0.0"] + [repr(float(r[3])) for r in rows])
    lines.append(f"static const double START[NVARS + 1] = {{{starts}}};")
    caus = "".join(r[1][0] for r in rows)  # i(nput), o(utput), p(arameter)
    lines.append(f'static const char CAUSALITY[NVARS + 2] = "-{caus}";')
    return "\n".join(lines) + "\n"


def fmpy_headers() -> pathlib.Path:
    """fmpy's FMI 2.0 and FMI 3.0 headers (fmpy/c-code: fmi2Functions.h, fmi3Functions.h …)."""
    import fmpy

    return pathlib.Path(fmpy.__file__).parent / "c-code"


def build(model: str, out: pathlib.Path) -> pathlib.Path:
    """Compiles and packs one model; returns the .fmu."""
    out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        (tmp / "model.h").write_text(header(model))
        so = tmp / f"{model}.so"
        subprocess.run(
            [
                "gcc",
                "-shared",
                "-fPIC",
                "-O2",
                "-Wall",
                "-Wextra",
                "-Werror",
                f"-D{MODELS[model]()['define']}",
                *(["-DFMI3"] if fmi_version(model) == "3.0" else []),
                f"-I{tmp}",
                f"-I{fmpy_headers()}",
                str(HERE / "controller.c"),
                "-o",
                str(so),
                "-lm",
            ],
            check=True,
        )
        fmu = out / f"{model}.fmu"
        with zipfile.ZipFile(fmu, "w", zipfile.ZIP_DEFLATED) as z:
            z.writestr("modelDescription.xml", model_description(model))
            platform = "x86_64-linux" if fmi_version(model) == "3.0" else "linux64"
            z.write(so, f"binaries/{platform}/{model}.so")
            z.write(HERE / "controller.c", "sources/controller.c")
            z.writestr("sources/model.h", header(model))
    return fmu


def main(argv=None) -> int:
    """The command line."""
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=str(ROOT / "out" / "foreign"))
    ap.add_argument("--model", choices=sorted(MODELS), action="append")
    args = ap.parse_args(argv)
    for m in args.model or sorted(MODELS):
        print(build(m, pathlib.Path(args.out)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
