#!/usr/bin/env python3
"""Runs the PUMA closed loop from an .ssp with libcosim (libcosimpy).

A reusable module and a command line (`puma-libcosim`, or `python -m
pumaftc.masters.libcosim`), the libcosim twin of the fmpy master `pumaftc.masters.cosim`:

    puma-libcosim --t-end 6 --step 0.001 --controller mode=hybrid --plant fault.kind=sine --csv run.csv

The .ssp (target/fmu/PumaSystem.ssp, packed by `pumaftc.ssp`) brings the components,
the connections and the paper's parameters (ParameterBindings); `--plant` / `--controller`
override parameters by FMU variable name with the fmpy master's syntax (scalars, `Kp[2]=900`,
whole arrays, enumeration items by name). Every Real output of both components is recorded
at every communication point t_k = k*h, k = 0..n, by a libcosim time-series observer, in
columns named as the fmpy master names them (`plant.q[1]`, `controller.tau[1]`, ...). The Boolean
outputs (saturated, limits, fault_active) are not recorded: the observer takes no Booleans.

libcosim's fixed-step algorithm steps both FMUs from t_k to t_k + h, then copies every
connected output to its input; before the first step it initializes the FMUs and copies the
outputs once more after fmi2ExitInitializationMode. That is the exchange the fmpy master does.
The one difference is time: libcosim counts it in integer nanoseconds and hands the FMUs
t_k = (k*h_ns)/1e9 and h_k = t_{k+1} - t_k computed in doubles (0.0009999999999999992,
0.0010000000000000009, ... for 1 ms: off by up to 5.5e-16 s over 6 s), where the fmpy master
passes k*h and h. That moves the trajectories by about 1e-11 (tests/masters/test_ssp_libcosim.py
holds them to 1e-9); an fmpy run given libcosim's t_k and h_k reproduces libcosim's bit for bit.

The FMUs code their choices (fault.kind, mode, preset, ...) as Integers rather than FMI 2.0
Enumerations because libcosim (libcosimpy 0.0.6) drops Enumeration variables altogether
("FMI 2.0 Enumeration variable type not supported ..."), so the .ssp's bindings would be lost.
"""

from __future__ import annotations

import argparse
import ctypes
import pathlib
import sys
import tempfile
import xml.etree.ElementTree as ET
import zipfile

import numpy as np
from fmpy import read_model_description

from .. import paths
from .cosim import CosimError, FmuHandle, Result, choices, parse_assignments

DEFAULT_SSP = paths.SSP
SSD_NS = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription"}
NS_PER_S = 1_000_000_000


def _components(ssd: pathlib.Path) -> dict[str, str]:
    """Component name -> source (relative path of its FMU) from SystemStructure.ssd."""
    root = ET.parse(ssd).getroot()
    return {c.get("name"): c.get("source") for c in root.iterfind("ssd:System/ssd:Elements/ssd:Component", SSD_NS)}


def _describe(fmu: pathlib.Path, prefix: str) -> FmuHandle:
    """The fmpy master's FmuHandle with its variables and coded choices, not instantiated."""
    h = FmuHandle(fmu, prefix)
    h.description = read_model_description(str(fmu))
    h.variables = {v.name: v for v in h.description.modelVariables}
    h.enums = {v.name: choices(v) for v in h.description.modelVariables if choices(v)}
    return h


def _preflight(fmu: pathlib.Path, prefix: str, params: dict) -> None:
    """Initializes the FMU with `params` in fmpy and raises CosimError with the FMU's message
    if it refuses them: libcosim initializes the FMUs in worker threads, and an FMU error
    there ends the whole process (std::terminate), not the run."""
    h = FmuHandle(fmu, prefix)
    try:
        h.load(f"{prefix}-preflight")
        h.slave.setupExperiment(startTime=0.0)
        h.slave.enterInitializationMode()
        for name, value in params.items():
            h.set(name, value)
        h.slave.exitInitializationMode()
        h.slave.getReal([v.valueReference for v in h.description.modelVariables if v.causality == "output"][:1])
    except CosimError:
        raise
    except Exception as e:
        raise CosimError(f"{prefix}: {h.log[-1][2] if h.log else e}") from e
    finally:
        h.free()


def _set_initial(ex, index: int, h: FmuHandle, name: str, value) -> None:
    """Applies NAME=VALUE (the fmpy master's syntax) as libcosim initial values of slave `index`."""
    from libcosimpy._internal import get_last_error_message

    for scalar, v in h.expand(name, value):
        var = h.variables[scalar]
        if isinstance(v, str) and var.type in ("Integer", "Enumeration"):
            items = h.enums.get(scalar, {})
            if v not in items:
                raise CosimError(f"{h.prefix}: {scalar} = {v!r} is not one of {sorted(items)}")
            v = items[v]
        vr = var.valueReference
        if var.type == "Real":
            ok = ex.real_initial_value(index, vr, float(v))
        elif var.type in ("Integer", "Enumeration"):
            ok = ex.integer_initial_value(index, vr, int(v))
        elif var.type == "Boolean":
            if isinstance(v, str):
                v = v.lower() in ("1", "true", "yes", "on")
            ok = ex.boolean_initial_value(index, vr, bool(v))
        else:
            ok = ex.string_initial_value(index, vr, str(v))
        if not ok:
            raise CosimError(f"{h.prefix}: setting {scalar} = {v!r} failed: {get_last_error_message()}")


def _real_samples(observer, index: int, vr: int, count: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(step numbers, time points in ns, values) of one observed Real from step 0.

    Calls libcosimc directly: libcosimpy's time_series_real_samples trims its result by
    counting step numbers equal to 0, so with the t = 0 sample (step 0) it always drops
    the last sample."""
    from libcosimpy._internal import libcosimc

    values, steps, times = (ctypes.c_double * count)(), (ctypes.c_int64 * count)(), (ctypes.c_int64 * count)()
    f = libcosimc().cosim_observer_slave_get_real_samples
    f.restype = ctypes.c_int64
    n = f(
        observer.ptr(),
        ctypes.c_int(index),
        ctypes.c_uint32(vr),
        ctypes.c_int64(0),
        ctypes.c_size_t(count),
        values,
        steps,
        times,
    )
    if n < 0:
        raise CosimError(f"reading the samples of variable {vr} of slave {index} failed")
    return np.array(steps[:n]), np.array(times[:n]), np.array(values[:n])


def simulate(
    plant_params: dict | None = None,
    controller_params: dict | None = None,
    t_end: float = 6.0,
    step: float = 1e-3,
    ssp=DEFAULT_SSP,
) -> Result:
    """Runs the .ssp from its start time (0) to t_end with communication step `step` in libcosim.

    plant_params / controller_params override the .ssp's bindings (the fmpy master's dict
    form). Returns the fmpy master's Result with every Real output of both components at t_k = k*step,
    k = 0..n (n = round(t_end/step)); status "diverged" if the plant state is not finite.
    Raises CosimError if the .ssp does not load, a parameter is invalid or a step fails."""
    from libcosimpy._internal import get_last_error_message
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    ssp = pathlib.Path(ssp)
    if not ssp.exists():
        raise CosimError(f"{ssp} does not exist; build it with `bash fmu/build.sh`")
    h_ns = int(round(step * NS_PER_S))
    n = int(round(t_end / step))
    with tempfile.TemporaryDirectory(prefix="puma_ssp_") as tmp:
        tmp = pathlib.Path(tmp)
        with zipfile.ZipFile(ssp) as z:
            z.extractall(tmp)
        sources = _components(tmp / "SystemStructure.ssd")
        if set(sources) != {"plant", "controller"}:
            raise CosimError(f"{ssp}: expected the components plant and controller, found {sorted(sources)}")
        # the FMUs' own descriptions name the parameters, their coded choices and the outputs
        handles = {comp: _describe(tmp / src, comp) for comp, src in sources.items()}
        params = {"plant": plant_params or {}, "controller": controller_params or {}}
        for comp, src in sources.items():
            if params[comp]:
                _preflight(tmp / src, comp, params[comp])
        log_output_level(CosimLogLevel.WARNING)  # libcosim's default prints every FMU log line
        try:
            ex = CosimExecution.from_ssp_file(str(tmp), step_size=h_ns)
        except AssertionError as e:
            raise CosimError(f"libcosim cannot load {ssp}: {get_last_error_message()}") from e
        index = {s.name.decode(): s.index for s in ex.slave_infos()}
        for comp, assignments in params.items():
            for name, value in assignments.items():
                _set_initial(ex, index[comp], handles[comp], name, value)

        observer = CosimObserver.create_time_series()
        ex.add_observer(observer)
        outputs = {
            comp: [v for v in h.description.modelVariables if v.causality == "output" and v.type == "Real"]
            for comp, h in handles.items()
        }
        for comp, variables in outputs.items():
            for v in variables:
                if not observer.start_time_series(index[comp], v.valueReference, CosimVariableType.REAL):
                    raise CosimError(f"cannot observe {comp}.{v.name}: {get_last_error_message()}")
        if not ex.step(n):
            raise CosimError(
                f"libcosim step failed at t = {ex.status().current_time / NS_PER_S} s: {get_last_error_message()}"
            )

        columns, time = {}, None
        for comp, variables in outputs.items():
            for v in variables:
                steps, times, values = _real_samples(observer, index[comp], v.valueReference, n + 1)
                if time is None:
                    time = times / NS_PER_S
                if len(values) != n + 1 or not np.array_equal(steps, np.arange(n + 1)):
                    raise CosimError(f"{comp}.{v.name}: expected steps 0..{n}, got {len(values)} samples")
                columns[f"{comp}.{v.name}"] = values
        del ex, observer  # free the FMU instances before their directory goes
    state = np.column_stack([columns[f"plant.{x}[{i}]"] for x in ("q", "qd") for i in range(1, 7)])
    bad = ~np.all(np.isfinite(state), axis=1)
    if bad.any():
        return Result(time, columns, "diverged", f"non-finite plant state at t = {time[np.argmax(bad)]}")
    return Result(time, columns)


def main(argv=None) -> int:
    """The command line (`puma-libcosim`): 0 ok, 1 libcosim or an FMU failed, 2 the run diverged."""
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--ssp", default=str(DEFAULT_SSP))
    ap.add_argument("--t-end", type=float, default=6.0)
    ap.add_argument("--step", type=float, default=1e-3)
    ap.add_argument("--plant", nargs="*", default=[], metavar="NAME=VALUE")
    ap.add_argument("--controller", nargs="*", default=[], metavar="NAME=VALUE")
    ap.add_argument("--csv", help="write every output to this CSV file")
    args = ap.parse_args(argv)
    try:
        r = simulate(parse_assignments(args.plant), parse_assignments(args.controller), args.t_end, args.step, args.ssp)
    except CosimError as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    e_end = np.abs(r.joints("controller.e")[-1]).max()
    print(f"{r.status}: {len(r.time)} points, t_end = {r.time[-1]:g} s, max |e(t_end)| = {e_end:.3e} rad")
    if args.csv:
        r.to_csv(args.csv)
        print(f"wrote {args.csv}")
    return 0 if r.status == "ok" else 2


if __name__ == "__main__":
    sys.exit(main())
