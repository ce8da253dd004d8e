"""The FMI 3.0 archives' two binaries (binaries/x86_64-linux, binaries/x86_64-windows) through
our C master (tests/support/fmi_master.c, its FMI 3.0 commands), built with gcc for linux64 and with
mingw-w64 for win64 and run under wine64: the closed loop in step mode and in event mode, the
free fall, refused parameters and calls, FMU states, a panic in a model. The references are
fmpy's FMI 2.0 run of the same scenario and the linux64 build of the master.

As tests/platforms/test_win64.py: without wine64 or mingw-w64, or without win64 binaries in the
archives, these tests are skipped on a workstation and fail in CI (CI=true)."""

from __future__ import annotations

import math
import re
import shutil
import subprocess
import zipfile

import numpy as np
import pytest

from pumaftc.masters import cosim
from tests.platforms import test_win64
from tests.support import fmi3_raw
from tests.support.build import FMI3_CONTROLLER_FMU, FMI3_PLANT_FMU, PLANT_FMU
from tests.support.fmi_master import MINGW_CC, Master, Script, Unpacked3, Wine, find_wine, native_path

PLATFORMS = ("linux64", "win64")


@pytest.fixture(scope="module")
def wine(tmp_path_factory):
    binary = find_wine()
    if binary is None or shutil.which(MINGW_CC) is None:
        test_win64._unavailable("wine64 or mingw-w64 is not installed (bash .ci/setup --win64)")
    w = Wine(binary, tmp_path_factory.mktemp("wineprefix3"))
    yield w
    w.close()


@pytest.fixture(scope="module")
def unpacked(fmus, tmp_path_factory):
    paths = (FMI3_PLANT_FMU, FMI3_CONTROLLER_FMU)
    for path in paths:
        if not any(n.startswith("binaries/x86_64-windows/") for n in zipfile.ZipFile(path).namelist()):
            test_win64._unavailable(f"{path} has no binaries/x86_64-windows (fmu/build.sh said why)")
    d = tmp_path_factory.mktemp("unpacked3")
    return {"plant": Unpacked3(paths[0], d / "plant"), "controller": Unpacked3(paths[1], d / "controller")}


@pytest.fixture(scope="module")
def masters(wine, unpacked, tmp_path_factory):
    d = tmp_path_factory.mktemp("masters3")
    return {"linux64": Master.build("linux64", d / "linux64"), "win64": Master.build("win64", d / "win64", wine)}


def _both(masters, tmp_path, make):
    """The script `make(platform)` on both platforms: the same statuses and log messages."""
    out = {p: masters[p].run(make(p), tmp_path / f"{p}.txt") for p in PLATFORMS}
    assert out["win64"].statuses == out["linux64"].statuses
    assert out["win64"].logs == out["linux64"].logs
    return out


def test_the_dlls_export_every_fmi3_function_and_import_only_windows_dlls(unpacked):
    objdump = MINGW_CC.replace("gcc", "objdump")
    header = set(fmi3_raw.header_functions())
    for u in unpacked.values():
        dump = subprocess.run(
            [objdump, "-p", str(u.library("win64"))], check=True, capture_output=True, text=True
        ).stdout
        imports = {m.lower() for m in re.findall(r"DLL Name: (\S+)", dump)}
        assert imports and imports <= test_win64.SYSTEM_DLLS, imports
        exports = set(re.findall(r"\]\s+(fmi3\w+)", dump))
        assert exports == header, sorted(header ^ exports)


def _closed_loop(platform, unpacked, plant_params, ctrl_params, event_mode=False, t_end=6.0, h=1e-3):
    """pumaftc.masters.cosim's run over FMI 3.0; in event mode the instances run their event
    iterations (the controller's samples) before their outputs are read."""
    p, c = unpacked["plant"], unpacked["controller"]
    s = (
        Script(platform)
        .instantiate3("plant", p, event_mode=event_mode)
        .instantiate3("controller", c, event_mode=event_mode)
    )
    s.init3("plant", t_end, plant_params).init3("controller", t_end, ctrl_params)
    s.connect3("plant", "controller", ["q", "qd"], ["q", "qd"]).connect3("controller", "plant", ["tau"], ["tau"])
    s.add("transfer", 0)  # the controller's inputs in initialization mode
    s.add("exit", "plant").add("exit", "controller")
    if event_mode:
        for name in ("plant", "controller"):
            s.add("update", name).add("stepmode", name)
    s.record3("plant", ["q", "qd"]).record3("controller", ["tau"])
    s.add("run", 0, int(round(t_end / h)), repr(h), "plant", "controller")
    return s.add("terminate", "plant").add("terminate", "controller").add("free", "plant").add("free", "controller")


def _columns(out, prefix, name):
    return np.column_stack([out.column(0, f"{prefix}.{name}[{i}]") for i in range(1, 7)])


@pytest.mark.parametrize("event_mode", [False, True])
def test_the_closed_loop_on_both_platforms_equals_fmi2(masters, unpacked, tmp_path, event_mode):
    """Tuned PID, fault case 1, 6 s at 1 ms, in step mode and in event mode: the linux64
    master's FMI 3.0 run is fmpy's FMI 2.0 run to 1e-12 (of each value's size); win64 equals
    linux64 to 1e-9 rad (mingw-w64's libm)."""
    plant, ctrl = {"fault.kind": "constant"}, {"mode": "pid", "preset": "tuned"}
    out = _both(masters, tmp_path, lambda p: _closed_loop(p, unpacked, plant, ctrl, event_mode))
    for o in out.values():
        assert o.failures() == [] and o.logs == [] and len(o.runs) == 1, (o.failures(), o.logs[:3])
        assert o.runs[0].shape == (6001, 1 + 18)
    ref = cosim.simulate(plant, ctrl, t_end=6.0, step=1e-3)
    lin, win = out["linux64"], out["win64"]
    assert np.allclose(lin.runs[0][:, 0], ref.time, rtol=0, atol=1e-12)
    worst = {}
    for prefix, name in (("plant", "q"), ("plant", "qd"), ("controller", "tau")):
        r = ref.joints(f"{prefix}.{name}")
        worst[name] = (np.abs(_columns(lin, prefix, name) - r) / np.maximum(1.0, np.abs(r))).max()
        assert worst[name] <= 1e-12, (name, worst)
    worst_q = np.abs(_columns(win, "plant", "q") - _columns(lin, "plant", "q")).max()
    print(
        f"event_mode={event_mode}: linux64 FMI 3 against fmpy's FMI 2 {worst}; "
        f"max |Δq| win64 - linux64 = {worst_q:.3e} rad"
    )
    assert worst_q <= 1e-9, worst_q


def test_the_free_fall_on_both_platforms(masters, unpacked, tmp_path):
    """No torque for 1 s with 4 kg, onto the stops: win64 equals linux64 to 1e-12 rad, and
    the linux64 run is the FMI 2.0 plant's through fmpy."""

    def script(platform):
        s = Script(platform).instantiate3("plant", unpacked["plant"]).init3("plant", 1.0, {"payload": 4.0})
        s.add("exit", "plant").record3("plant", ["q", "qd"]).add("run", 0, 1000, repr(1e-3), "plant")
        return s.add("terminate", "plant").add("free", "plant")

    out = _both(masters, tmp_path, script)
    lin, win = out["linux64"].runs[0], out["win64"].runs[0]
    ref = test_win64._free_fall_fmpy(test_win64.Unpacked(PLANT_FMU, tmp_path / "two"), 1.0, 1e-3, {"payload": 4.0})
    assert np.array_equal(lin, ref)
    assert np.abs(lin[-1, 1:7] - lin[0, 1:7]).max() > 0.5  # it falls
    assert np.abs(win[:, 1:7] - lin[:, 1:7]).max() <= 1e-12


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
        s = Script(platform).instantiate3(which, unpacked[which]).init3(which, 1.0, params).add("exit", which)
        return s.add("free", which)

    out = _both(masters, tmp_path, script)["win64"]
    assert any(code == 3 for _, _, code in out.failures()), out.text
    errors = [(st, cat, m) for _, st, cat, m in out.logs if st == 3]
    assert errors and all(cat == "logStatusError" for _, cat, _ in errors), out.logs
    assert any(name in m for _, _, m in errors), out.logs


def test_calls_in_the_wrong_order_and_resource_paths(masters, unpacked, tmp_path):
    """fmi3DoStep in initialization mode, fmi3ExitInitializationMode before Enter, setting an
    output, a wrong instantiationToken: fmi3Error (NULL) with the reason; the resource path
    with and without its trailing separator and NULL are all accepted."""
    p, c = unpacked["plant"], unpacked["controller"]

    def script(platform):
        s = Script(platform).instantiate3("a", p).add("setup", "a", 0.0, 1.0).add("enter", "a")
        s.add("step", "a", 0.0, 1e-3)
        s.instantiate3("b", c).add("exit", "b")
        s.instantiate3("c", p).init3("c", 1.0).add("exit", "c").add("set3", "f64", "c", p.vr("q"), *[1.0] * 6)
        s.instantiate3("d", p, token="{not-this-fmu}")
        bare = native_path(p.dir / "resources", platform)
        s.instantiate3("e", p, resources=bare).instantiate3("f", p, resources=None)
        for name in ("e", "f"):
            s.init3(name, 1.0).add("exit", name).add("step", name, 0.0, 1e-3).add("free", name)
        return s.add("free", "a").add("free", "b").add("free", "c")

    out = _both(masters, tmp_path, script)["win64"]
    assert ("fmi3DoStep", "a", 3) in out.statuses
    assert ("fmi3ExitInitializationMode", "b", 3) in out.statuses
    assert ("fmi3SetFloat64", "c", 3) in out.statuses
    assert ("fmi3InstantiateCoSimulation", "d", 3) in out.statuses  # NULL
    assert "fmi3DoStep is not allowed in state InitializationMode" in out.messages("a"), out.logs
    assert "fmi3ExitInitializationMode is not allowed in state Instantiated" in out.messages("b"), out.logs
    assert "q has causality output" in out.messages("c") and "cannot be set" in out.messages("c"), out.logs
    assert "instantiationToken" in out.messages("d"), out.logs
    for name in ("e", "f"):
        assert [st for st in out.statuses if st[1] == name] == [
            (call, name, 0)
            for call in (
                "fmi3InstantiateCoSimulation",
                "fmi3EnterInitializationMode",
                "fmi3ExitInitializationMode",
                "fmi3DoStep",
                "fmi3FreeInstance",
            )
        ]


def test_early_return_and_event_handling_on_both_platforms(masters, unpacked, tmp_path):
    """The controller in event mode with early return and 2.5 ms steps ends each at its next
    1 ms sample and asks for event handling; the same on both platforms."""

    def script(platform):
        s = Script(platform).instantiate3("c", unpacked["controller"], event_mode=True, early_return=True)
        s.init3("c", 1.0).add("exit", "c").add("update", "c").add("stepmode", "c")
        t = 0.0
        for k in range(1, 4):
            s.add("step", "c", repr(t), 2.5e-3).add("eventmode", "c").add("update", "c").add("stepmode", "c")
            t = k * 1e-3
        return s.add("free", "c")

    out = _both(masters, tmp_path, script)
    for o in out.values():
        assert o.failures() == [], o.failures()
        assert [(e, early) for _, e, early, _ in o.steps] == [(True, True)] * 3
        assert [last for *_, last in o.steps] == pytest.approx([1e-3, 2e-3, 3e-3], abs=1e-15)
        assert [t for _, t in o.updates] == pytest.approx([1e-3, 2e-3, 3e-3, 4e-3], abs=1e-15)
    assert out["win64"].steps == out["linux64"].steps


def test_fmu_state_round_trip_reproduces_the_run(masters, unpacked, tmp_path):
    """Into the fault window, fmi3GetFMUState of both, 0.6 s on, fmi3SetFMUState, the same
    0.6 s again: bit for bit; serialized states continue identically in fresh instances."""
    p, c = unpacked["plant"], unpacked["controller"]

    def wire(s, plant, ctrl):
        s.clear().connect3(plant, ctrl, ["q", "qd"], ["q", "qd"]).connect3(ctrl, plant, ["tau"], ["tau"])
        return s.record3(plant, ["q", "qd"]).record3(ctrl, ["tau"])

    def script(platform):
        s = Script(platform).instantiate3("p", p).instantiate3("c", c)
        s.init3("p", 6.0, {"fault.kind": "constant"}).init3("c", 6.0, {"mode": "pid", "preset": "tuned"})
        s.add("exit", "p").add("exit", "c")
        wire(s, "p", "c").add("run", 0, 1400, repr(1e-3), "p", "c")
        s.add("getstate", "p", 0).add("getstate", "c", 0)
        s.add("run", 1400, 600, repr(1e-3), "p", "c")
        s.add("setstate", "p", 0).add("setstate", "c", 0)
        s.add("run", 1400, 600, repr(1e-3), "p", "c")
        s.add("serialize", "p", 0, 0).add("serialize", "c", 0, 1)
        s.instantiate3("p2", p).instantiate3("c2", c).init3("p2", 6.0).init3("c2", 6.0)
        s.add("exit", "p2").add("exit", "c2")
        s.add("deserialize", "p2", 0, 1).add("deserialize", "c2", 1, 1)
        s.add("setstate", "p2", 1).add("setstate", "c2", 1)
        wire(s, "p2", "c2").add("run", 1400, 600, repr(1e-3), "p2", "c2")
        for name, slot in (("p", 0), ("c", 0), ("p2", 1), ("c2", 1)):
            s.add("freestate", name, slot).add("free", name)
        return s

    out = _both(masters, tmp_path, script)
    for platform, o in out.items():
        assert o.failures() == [], (platform, o.failures(), o.logs)
        first, again, fresh = o.runs[1], o.runs[2], o.runs[3]
        assert np.array_equal(first, again) and np.array_equal(first, fresh), platform
    assert out["win64"].info == out["linux64"].info
    dq = max(np.abs(out["win64"].runs[i][:, 1:7] - out["linux64"].runs[i][:, 1:7]).max() for i in range(4))
    assert dq <= 1e-9, dq


def test_a_panic_in_the_model_is_fmi3_fatal_with_its_reason(masters, tmp_path):
    """The FMI 3.0 functions of the test fixture fmu/panic-toy: the panicking step returns
    fmi3Fatal with the panic's message, the instance refuses everything but fmi3FreeInstance,
    and a new instance of the same library steps normally — on both platforms."""
    for lib in test_win64.PANIC_TOY.values():
        assert lib.exists(), f"{lib} is not built"

    def script(platform):
        lib = native_path(test_win64.PANIC_TOY[platform], platform)
        s = Script(platform)
        for name in ("t", "t2"):
            s.add("instantiate3", name, test_win64.PANIC_TOY_GUID, 0, 0, 0, "-", lib)
            s.add("setup", name, 0.0, 1.0).add("enter", name).add("exit", name)
        s.add("set3", "f64", "t", 1, 1.0).add("step", "t", 0.0, 0.25).add("get3", "f64", "t", 1, 2)
        s.add("set3", "f64", "t", 1, 13.0).add("step", "t", 0.25, 0.25).add("get3", "f64", "t", 1, 2)
        s.add("free", "t")
        s.add("set3", "f64", "t2", 1, 3.0).add("step", "t2", 0.0, 0.5).add("get3", "f64", "t2", 1, 2)
        return s.add("free", "t2")

    out = _both(masters, tmp_path, script)["win64"]
    assert ("fmi3DoStep", "t", 4) in out.statuses, out.text  # fmi3Fatal
    assert "panic: unlucky input u = 13" in out.messages("t"), out.logs
    assert "only fmi3FreeInstance is allowed" in out.messages("t"), out.logs
    assert out.gets[0] == ("t", [0.5]) and out.gets[-1] == ("t2", [3.0]), out.gets
