"""The win64 binaries of both archives, run under wine64 by our C master
(tests/support/fmi_master.c, built with mingw-w64), against the linux64 binaries run by the
same master built with gcc, and against fmpy on linux64: the closed loop, the free fall,
refused parameters and calls, FMU states. The references are the linux64 FMU through fmpy and
the linux64 build of the master; the C master itself is checked against fmpy call for call
(the same run, bit for bit).

Without wine64 or mingw-w64 (not installed by .ci/setup) or without win64 binaries in the
archives (fmu/build.sh could not build them) these tests are skipped on a workstation and
fail in CI (CI=true)."""

from __future__ import annotations

import ast
import math
import os
import re
import shutil
import subprocess
import zipfile

import numpy as np
import pytest
from fmpy.fmi2 import FMU2Slave
from fmpy.validation import validate_fmu

from pumaftc.masters import cosim
from tests.support.build import ROOT
from tests.support.fmi_master import MINGW_CC, Master, Script, Unpacked, Wine, find_wine, native_path, resources_uri

PLATFORMS = ("linux64", "win64")
Q = [f"q[{i}]" for i in range(1, 7)]
QD = [f"qd[{i}]" for i in range(1, 7)]
TAU = [f"tau[{i}]" for i in range(1, 7)]
# The DLLs that every Windows since 10 has; anything else (libgcc_s, libwinpthread, a
# vcruntime) would have to travel with the FMU.
SYSTEM_DLLS = {
    "kernel32.dll",
    "ntdll.dll",
    "msvcrt.dll",
    "userenv.dll",
    "ws2_32.dll",
    "bcryptprimitives.dll",
    "api-ms-win-core-synch-l1-2-0.dll",
}


def _unavailable(reason: str):
    if os.environ.get("CI") == "true":
        pytest.fail(f"{reason} (CI must run the win64 tests: .ci/setup installs the tools)")
    pytest.skip(reason)


@pytest.fixture(scope="session")
def wine(tmp_path_factory):
    binary = find_wine()
    if binary is None or shutil.which(MINGW_CC) is None:
        _unavailable("wine64 or mingw-w64 is not installed (bash .ci/setup --win64)")
    w = Wine(binary, tmp_path_factory.mktemp("wineprefix"))
    yield w
    w.close()


@pytest.fixture(scope="session")
def unpacked(fmus, tmp_path_factory):
    """Both archives, extracted once; the win64 DLLs must be in them."""
    for path in fmus:
        if not any(n.startswith("binaries/win64/") for n in zipfile.ZipFile(path).namelist()):
            _unavailable(f"{path.name} has no binaries/win64 (fmu/build.sh said why)")
    d = tmp_path_factory.mktemp("unpacked")
    return {"plant": Unpacked(fmus[0], d / "plant"), "controller": Unpacked(fmus[1], d / "controller")}


@pytest.fixture(scope="session")
def masters(wine, unpacked, tmp_path_factory):
    d = tmp_path_factory.mktemp("masters")
    return {"linux64": Master.build("linux64", d / "linux64"), "win64": Master.build("win64", d / "win64", wine)}


def _both(masters, tmp_path, make):
    """Runs the script `make(platform)` on both platforms; the statuses and the log messages
    of the two runs must be identical."""
    out = {p: masters[p].run(make(p), tmp_path / f"{p}.txt") for p in PLATFORMS}
    assert out["win64"].statuses == out["linux64"].statuses
    assert out["win64"].logs == out["linux64"].logs
    return out


def test_both_archives_carry_linux64_and_win64_and_validate(fmus):
    for path in fmus:
        names = set(zipfile.ZipFile(path).namelist())
        ident = path.stem
        assert {f"binaries/linux64/{ident}.so", f"binaries/win64/{ident}.dll"} <= names, names
        assert validate_fmu(str(path)) == []


def test_the_dlls_import_only_windows_system_dlls(unpacked):
    objdump = MINGW_CC.replace("gcc", "objdump")
    for u in unpacked.values():
        dump = subprocess.run(
            [objdump, "-p", str(u.library("win64"))], check=True, capture_output=True, text=True
        ).stdout
        imports = {m.lower() for m in re.findall(r"DLL Name: (\S+)", dump)}
        assert imports and imports <= SYSTEM_DLLS, imports
        exports = set(re.findall(r"\]\s+(fmi2\w+)", dump))
        assert {"fmi2Instantiate", "fmi2DoStep", "fmi2GetFMUstate", "fmi2GetDerivatives"} <= exports, exports


def _closed_loop(platform, unpacked, plant_params, ctrl_params, t_end=6.0, h=1e-3):
    """The fmpy master's run (pumaftc.masters.cosim), call for call."""
    p, c = unpacked["plant"], unpacked["controller"]
    s = Script(platform).instantiate("plant", p).instantiate("controller", c)
    s.init("plant", t_end).init("controller", t_end)
    s.set("plant", plant_params).set("controller", ctrl_params)
    s.connect("plant", "controller", Q + QD, Q + QD).connect("controller", "plant", TAU, TAU)
    s.add("transfer", 0)  # the controller's inputs in initialization mode, as fmpy does
    s.add("exit", "plant").add("exit", "controller")
    s.record("plant", Q + QD).record("controller", TAU)
    s.add("run", 0, int(round(t_end / h)), repr(h), "plant", "controller")
    return s.add("terminate", "plant").add("terminate", "controller").add("free", "plant").add("free", "controller")


COMPARED = [f"plant.{n}" for n in Q + QD] + [f"controller.{n}" for n in TAU]


@pytest.mark.parametrize("mode", ["pid", "pole_placement", "hybrid"])
def test_win64_closed_loop_equals_linux64_and_fmpy(masters, unpacked, tmp_path, mode):
    """Tuned law, fault case 1, 6 s at 1 ms: the linux64 master reproduces fmpy's run bit for
    bit (same binary, same calls); win64 (mingw-w64's libm) within 1e-9 rad. For pole placement
    and the hybrid this holds because the placement is a continuous function of (A, B) and
    the poles: the design model's last-bit differences (sin/cos of two libms) stay last-bit
    differences of the gain (issue 20; before, KNV0 ended at another gain, 4.4e-3 rad apart)."""
    plant, ctrl = {"fault.kind": "constant"}, {"mode": mode, "preset": "tuned"}
    out = _both(masters, tmp_path, lambda p: _closed_loop(p, unpacked, plant, ctrl))
    for o in out.values():
        assert o.failures() == [] and o.logs == [] and len(o.runs) == 1
        assert o.runs[0].shape == (6001, 1 + len(COMPARED))
    ref = cosim.simulate(
        plant, ctrl, t_end=6.0, step=1e-3, plant_fmu=unpacked["plant"].path, controller_fmu=unpacked["controller"].path
    )
    lin, win = out["linux64"], out["win64"]
    assert np.array_equal(lin.runs[0][:, 0], ref.time)
    for name in COMPARED:
        assert np.array_equal(lin.column(0, name), ref[name]), name
    worst_q = max(np.abs(win.column(0, f"plant.{n}") - lin.column(0, f"plant.{n}")).max() for n in Q)
    worst = max(np.abs(win.column(0, n) - lin.column(0, n)).max() for n in COMPARED)
    print(f"{mode}: max |Δq| win64 - linux64 = {worst_q:.3e} rad; every compared column {worst:.3e}")
    assert worst_q <= 1e-9, worst_q
    assert worst <= 1e-9, worst  # velocities (rad/s) and torques (N·m) too
    # The loop is the tuned one: it reaches the goal through the fault.
    e_end = np.abs(np.array([win.column(0, f"plant.{n}")[-1] for n in Q]) - ref.joints("controller.q_des")[-1]).max()
    assert e_end < 0.01, e_end


@pytest.mark.parametrize(
    "mode, pairs", [("pole_placement", [(-12, 4), (-14, 6), (-16, 8)]), ("hybrid", [(-6, 2), (-7, 3), (-8, 4)])]
)
def test_pole_placement_designs_the_same_gain_on_both_platforms(masters, unpacked, tmp_path, mode, pairs):
    """The tuned designs (every pole pair twice, where a gain that places them is not unique)
    with debug logging: the logged Kg (category logDesign, shortest round-trip digits) is the
    same on both platforms to 1e-12 (relative), κ(X) too, and (pole placement, whose reported
    closed loop is A − B·Kg; the hybrid's adds the PID gains) the closed-loop poles at the
    design point are the requested ones to 1e-11 1/s on each."""
    c = unpacked["controller"]
    names = [f"pole_closed_{part}[{i}]" for part in ("re", "im") for i in range(1, 13)]

    def script(platform):
        s = Script(platform).instantiate("c", c, logging=True).init("c", 6.0, {"mode": mode, "preset": "tuned"})
        return s.add("exit", "c").add("getr", "c", *c.vrs(names)).add("free", "c")

    out = {p: masters[p].run(script(p), tmp_path / f"{p}.txt") for p in PLATFORMS}
    assert out["win64"].statuses == out["linux64"].statuses
    gains, kappas = {}, {}
    for p, o in out.items():
        assert o.failures() == []
        design = [m for _, _, cat, m in o.logs if cat == "logDesign"]
        assert len(design) == 2, o.logs
        kappas[p] = float(re.search(r"κ\(X\) = (\S+) ", design[0]).group(1))
        gains[p] = np.array(ast.literal_eval(design[1].removeprefix("Kg = ")))
        if mode == "pole_placement":
            values = np.array(o.gets[0][1])
            got = sorted(values[:12] + 1j * values[12:], key=lambda z: (round(z.real, 6), round(z.imag, 6)))
            want = sorted(
                [complex(re_, s * im) for re_, im in pairs for s in (-1, 1)] * 2, key=lambda z: (z.real, z.imag)
            )
            assert np.abs(np.array(got) - np.array(want)).max() <= 1e-11, (p, got)
    dk = np.linalg.norm(gains["win64"] - gains["linux64"]) / np.linalg.norm(gains["linux64"])
    print(f"{mode}: |Kg(win64) - Kg(linux64)| / |Kg| = {dk:.2e}, κ(X) = {kappas['linux64']}")
    assert dk <= 1e-12, dk
    assert kappas["win64"] == kappas["linux64"]


def _free_fall_fmpy(plant: Unpacked, t_end: float, h: float, params: dict) -> np.ndarray:
    """The linux64 plant alone through fmpy's FMU2Slave: rows (t, q, qd)."""
    s = FMU2Slave(guid=plant.md.guid, unzipDirectory=str(plant.dir), modelIdentifier=plant.ident, instanceName="fall")
    s.instantiate()
    s.setupExperiment(startTime=0.0, stopTime=t_end)
    s.enterInitializationMode()
    for cmd, _, vr, value in plant.assignments(params):
        assert cmd == "setr"
        s.setReal([vr], [float(value)])
    s.exitInitializationMode()
    vrs = plant.vrs(Q + QD)
    n = int(round(t_end / h))
    rows = []
    for k in range(n + 1):
        rows.append([k * h] + s.getReal(vrs))
        if k < n:
            s.doStep(k * h, h)
    s.terminate()
    s.freeInstance()
    return np.array(rows)


def test_win64_free_fall_equals_linux64(masters, unpacked, tmp_path):
    """No torque for 1 s from the default pose with 4 kg: the arm falls onto its stops. win64
    against the linux64 plant through fmpy and through the linux64 master."""
    params = {"payload": 4.0}

    def script(platform):
        s = Script(platform).instantiate("plant", unpacked["plant"]).init("plant", 1.0, params).add("exit", "plant")
        s.record("plant", Q + QD).add("run", 0, 1000, repr(1e-3), "plant")
        return s.add("terminate", "plant").add("free", "plant")

    out = _both(masters, tmp_path, script)
    ref = _free_fall_fmpy(unpacked["plant"], 1.0, 1e-3, params)
    lin, win = out["linux64"].runs[0], out["win64"].runs[0]
    assert np.array_equal(lin, ref)
    q_ref, q_win = ref[:, 1:7], win[:, 1:7]
    fall = np.abs(q_ref[-1] - q_ref[0]).max()
    assert fall > 0.5, fall  # it does fall
    dq = np.abs(q_win - q_ref).max()
    ulps = (np.abs(q_win - q_ref) / np.spacing(np.maximum(np.abs(q_ref), 1e-300))).max()
    print(f"free fall: max |Δq| win64 - linux64 = {dq:.3e} rad ({ulps:.0f} ulp), fall {fall:.3f} rad")
    assert dq <= 1e-12, dq


BAD_PARAMETERS = [
    ("plant", {"payload": -1.0}, "payload"),
    ("plant", {"payload": math.nan}, "payload"),
    ("plant", {"fault.joint": 7}, "fault.joint"),
    ("plant", {"fault.kind": "sine", "fault.t_on": 2.0, "fault.t_off": 1.0}, "fault.t_off"),
    ("controller", {"Kp[3]": math.inf}, "Kp[3]"),
    ("controller", {"traj.order": 6}, "traj.order"),
]


@pytest.mark.parametrize("which,params,name", BAD_PARAMETERS, ids=[f"{w}-{n}" for w, p, n in BAD_PARAMETERS])
def test_a_bad_parameter_is_refused_with_the_logged_reason(masters, unpacked, tmp_path, which, params, name):
    def script(platform):
        s = Script(platform).instantiate(which, unpacked[which]).init(which, 1.0, params).add("exit", which)
        return s.add("free", which)

    out = _both(masters, tmp_path, script)["win64"]
    assert any(code == 3 for _, _, code in out.failures()), out.text
    errors = [(st, cat, m) for _, st, cat, m in out.logs if st == 3]
    assert errors and all(cat == "logStatusError" for _, cat, _ in errors), out.logs
    assert any(name in m for _, _, m in errors), out.logs


def test_calls_in_the_wrong_order_are_refused_with_the_logged_reason(masters, unpacked, tmp_path):
    """fmi2DoStep in initialization mode, fmi2ExitInitializationMode before Enter, setting an
    output: fmi2Error naming the call and the state, then the instance still frees."""

    def script(platform):
        s = Script(platform).instantiate("a", unpacked["plant"]).add("setup", "a", 0.0, 1.0).add("enter", "a")
        s.add("step", "a", 0.0, 1e-3)
        s.instantiate("b", unpacked["controller"]).add("exit", "b")
        s.instantiate("c", unpacked["plant"]).init("c", 1.0).add("exit", "c").add(
            "setr", "c", unpacked["plant"].vr("q[1]"), 1.0
        )
        s.instantiate("d", unpacked["plant"], guid="{not-this-fmu}")
        return s.add("free", "a").add("free", "b").add("free", "c")

    out = _both(masters, tmp_path, script)["win64"]
    assert ("fmi2DoStep", "a", 3) in out.statuses
    assert ("fmi2ExitInitializationMode", "b", 3) in out.statuses
    assert ("fmi2SetReal", "c", 3) in out.statuses
    assert ("fmi2Instantiate", "d", 3) in out.statuses  # NULL: a wrong GUID
    assert "fmi2DoStep is not allowed in state InitializationMode" in out.messages("a"), out.logs
    assert "fmi2ExitInitializationMode is not allowed in state Instantiated" in out.messages("b"), out.logs
    assert "q[1]" in out.messages("c") and "cannot be set" in out.messages("c"), out.logs
    assert "GUID" in out.messages("d"), out.logs
    assert [s for s in out.statuses if s[0] == "fmi2FreeInstance"] == [("fmi2FreeInstance", n, 0) for n in "abc"]


def test_fmu_state_round_trip_reproduces_the_run(masters, unpacked, tmp_path):
    """Into the fault window, fmi2GetFMUstate of both FMUs, 0.6 s on, fmi2SetFMUstate, the
    same 0.6 s again: bit for bit; the serialized states continue identically in fresh
    instances. On both platforms, and win64 within 1e-9 rad of linux64."""
    p, c = unpacked["plant"], unpacked["controller"]

    def wire(s, plant, ctrl):
        s.clear().connect(plant, ctrl, Q + QD, Q + QD).connect(ctrl, plant, TAU, TAU)
        return s.record(plant, Q + QD).record(ctrl, TAU)

    def script(platform):
        s = Script(platform).instantiate("p", p).instantiate("c", c)
        s.init("p", 6.0, {"fault.kind": "constant"}).init("c", 6.0, {"mode": "pid", "preset": "tuned"})
        s.add("exit", "p").add("exit", "c")
        wire(s, "p", "c").add("run", 0, 1400, repr(1e-3), "p", "c")
        s.add("getstate", "p", 0).add("getstate", "c", 0)
        s.add("run", 1400, 600, repr(1e-3), "p", "c")
        s.add("setstate", "p", 0).add("setstate", "c", 0)
        s.add("run", 1400, 600, repr(1e-3), "p", "c")
        s.add("serialize", "p", 0, 0).add("serialize", "c", 0, 1)
        s.instantiate("p2", p).instantiate("c2", c).init("p2", 6.0).init("c2", 6.0).add("exit", "p2").add("exit", "c2")
        s.add("deserialize", "p2", 0, 1).add("deserialize", "c2", 1, 1)
        s.add("setstate", "p2", 1).add("setstate", "c2", 1)
        wire(s, "p2", "c2").add("run", 1400, 600, repr(1e-3), "p2", "c2")
        for name, slot in (("p", 0), ("c", 0), ("p2", 1), ("c2", 1)):
            s.add("freestate", name, slot).add("free", name)
        return s

    out = _both(masters, tmp_path, script)
    for platform, o in out.items():
        assert o.failures() == [], (platform, o.failures(), o.logs)
        assert len(o.runs) == 4
        first, again, fresh = o.runs[1], o.runs[2], o.runs[3]
        assert np.array_equal(first, again), platform
        assert np.array_equal(first, fresh), platform
        assert np.abs(first[-1, 1:7] - o.runs[0][-1, 1:7]).max() > 1e-3  # the run moved on
    assert out["win64"].info == out["linux64"].info  # versions, types platform, state sizes
    dq = max(np.abs(out["win64"].runs[i][:, 1:7] - out["linux64"].runs[i][:, 1:7]).max() for i in range(4))
    assert dq <= 1e-9, dq


# The test fixture fmu/panic-toy (u: vr 1, y: vr 2, its GUID), built for linux64 by the
# workspace build and for win64 by fmu/build_win64.sh.
PANIC_TOY = {
    "linux64": ROOT / "target" / "release" / "libfmi2_panic_toy.so",
    "win64": ROOT / "target" / "win64" / "x86_64-pc-windows-gnu" / "release" / "fmi2_panic_toy.dll",
}
PANIC_TOY_GUID = "{fmi2-panic-toy}"


def test_a_panic_in_the_model_is_fmi2_fatal_with_its_reason_not_an_abort(masters, tmp_path):
    """catch_unwind around every entry point, on both platforms: the panicking step returns
    fmi2Fatal and logs the panic; the instance then refuses everything but fmi2FreeInstance;
    the host process lives on and a new instance of the same library steps normally."""
    for lib in PANIC_TOY.values():
        assert lib.exists(), f"{lib} is not built (cargo build --release -p fmi2-panic-toy; fmu/build_win64.sh)"

    def script(platform):
        lib = native_path(PANIC_TOY[platform], platform)
        s = Script(platform)
        for name in ("t", "t2"):
            s.add("instantiate", name, PANIC_TOY_GUID, 0, resources_uri(tmp_path, platform), lib)
            s.add("setup", name, 0.0, 1.0).add("enter", name).add("exit", name)
        s.add("setr", "t", 1, 1.0).add("step", "t", 0.0, 0.25).add("getr", "t", 2)
        s.add("setr", "t", 1, 13.0).add("step", "t", 0.25, 0.25).add("getr", "t", 2)
        s.add("free", "t")
        s.add("setr", "t2", 1, 3.0).add("step", "t2", 0.0, 0.5).add("getr", "t2", 2)
        return s.add("free", "t2")

    out = _both(masters, tmp_path, script)["win64"]
    assert ("fmi2DoStep", "t", 4) in out.statuses, out.text  # fmi2Fatal
    assert "panic: unlucky input u = 13" in out.messages("t"), out.logs
    assert "state Fatal" in out.messages("t"), out.logs
    assert [st for st in out.statuses if st[1] == "t2"] == [
        (call, "t2", 0)
        for call in (
            "fmi2Instantiate",
            "fmi2SetupExperiment",
            "fmi2EnterInitializationMode",
            "fmi2ExitInitializationMode",
            "fmi2SetReal",
            "fmi2DoStep",
            "fmi2GetReal",
            "fmi2FreeInstance",
        )
    ]
    # y = gain·u·h by hand: 2·1·0.25 before the panic, 2·3·0.5 in the new instance.
    assert out.gets[0] == ("t", [0.5]) and out.gets[-1] == ("t2", [3.0]), out.gets
