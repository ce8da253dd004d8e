"""Runs PumaPlant.fmu and PumaController.fmu connected, with fmpy.

A reusable module (the tests, the study and the campaign import it) and a command line
(`puma-fmpy`, or `python -m pumaftc.masters.cosim`):

    puma-fmpy --t-end 6 --step 0.001 \
        --controller mode=hybrid preset=tuned --plant fault.kind=constant --csv run.csv

Connection: plant q[i], qd[i] -> controller q[i], qd[i]; controller tau[i] -> plant tau[i].
Schedule at t_k = k*h: read the plant outputs, set the controller inputs, read the controller
command, set the plant input, record, then fmi2DoStep(t_k, h) on both. The controller's
command does not depend directly on its inputs (it samples them at the start of its step and
publishes the result at the end), so any master order gives the same run.

Parameters are given by FMU variable name: scalars (`payload=4`), array elements
(`Kp[2]=900`), whole arrays (`Kp=[450, 1200, 200, 120, 120, 120]` in Python, or
`Kp=450,1200,200,120,120,120` on the command line) and enumeration items by name
(`mode=hybrid`, `fault.kind=sine`).
"""

from __future__ import annotations

import argparse
import atexit
import multiprocessing.util
import pathlib
import re
import shutil
import sys
import threading
from dataclasses import dataclass, field

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

from .. import paths

DEFAULT_PLANT = paths.PLANT_FMU
DEFAULT_CONTROLLER = paths.CONTROLLER_FMU


_LOGS: dict[str, list] = {}


def _log_message(_env, name, status, category, message):
    log = _LOGS.get((name or b"").decode(), [])
    log.append((int(status), (category or b"").decode(), (message or b"").decode()))


_LOGGER = None


def _logger():
    """The one ctypes logger of this module, alive as long as the process: fmpy's native
    logger proxy keeps a pointer to the last Python logger registered with it, which every
    later instance (fmpy's own included) calls; a logger freed with its FmuHandle would be
    called after it is gone."""
    global _LOGGER
    if _LOGGER is None:
        from fmpy.fmi2 import fmi2CallbackLoggerTYPE

        _LOGGER = fmi2CallbackLoggerTYPE(_log_message)
    return _LOGGER


def choices(variable) -> dict[str, int]:
    """The coded choices of an Integer variable, from its description
    "… (1 = none, 2 = constant, …)", or the items of an Enumeration's declared type; empty
    for other variables."""
    items = getattr(getattr(variable, "declaredType", None), "items", None)
    if variable.type == "Enumeration" and items:
        return {it.name: int(it.value) for it in items}
    if variable.type not in ("Integer", "Int32", "Enumeration") or not variable.description:
        return {}
    m = re.search(r"\(((?:\d+ = \w+(?:, )?)+)\)$", variable.description)
    return {name: int(code) for code, name in re.findall(r"(\d+) = (\w+)", m.group(1))} if m else {}


class CosimError(RuntimeError):
    """An FMU call failed or a parameter is invalid; the message says which."""


# The FMI 3.0 variable types as the FMI 2.0 names this module uses (Float64 is exchanged as a
# Real, Int32 and Enumeration as an Integer).
KINDS = {"Float64": "Real", "Int32": "Integer"}


def kind(variable) -> str:
    """The variable's type in FMI 2.0 terms (`Real`, `Integer`, `Enumeration`, `Boolean`,
    `String`); an FMI 3.0 array (with dimensions) is `array`, any other FMI 3.0 type keeps
    its name (`Float32`, `UInt8` …) and is not exchanged."""
    if getattr(variable, "dimensions", None):
        return "array"
    return KINDS.get(variable.type, variable.type)


class Slave3:
    """fmpy's FMU3Slave behind the FMI 2.0 calls of this module's masters, so that every
    master runs an FMI 3.0 co-simulation FMU with its FMI 2.0 schedule: instantiated without
    event mode or early return (step mode), fmi3EnterInitializationMode given the experiment
    of `setupExperiment`, Reals through fmi3Get/SetFloat64, Integers through fmi3Get/SetInt32
    and Enumerations through fmi3Get/SetInt64, and fmi3DoStep(t, h,
    noSetFMUStatePriorToCurrentPoint = true), whose request to terminate or early return is
    an error (a fixed-step master goes to the end). FMU states are not offered."""

    def __init__(self, description, unzipdir: str, instance_name: str, log: list):
        from fmpy.fmi3 import FMU3Slave

        self.fmu = FMU3Slave(
            guid=description.guid,
            unzipDirectory=unzipdir,
            modelIdentifier=description.coSimulation.modelIdentifier,
            instanceName=instance_name,
        )
        self.enumerations = {v.valueReference for v in description.modelVariables if v.type == "Enumeration"}
        self.experiment = (0.0, None)
        self.log = log

    def instantiate(self) -> None:
        """fmi3InstantiateCoSimulation: not visible, no logging, no event mode, no early
        return; the FMU's messages go to the handle's log."""

        def log_message(_env, status, category, message):
            self.log.append((int(status), (category or b"").decode(), (message or b"").decode()))

        self.fmu.instantiate(visible=False, loggingOn=False, eventModeUsed=False, logMessage=log_message)

    def setupExperiment(self, startTime=0.0, stopTime=None):  # noqa: N802, N803 (FMI 2.0 names)
        """The experiment (start, stop), kept for fmi3EnterInitializationMode."""
        self.experiment = (startTime, stopTime)

    def enterInitializationMode(self):  # noqa: N802
        """fmi3EnterInitializationMode(no tolerance, the experiment's start and stop)."""
        start, stop = self.experiment
        self.fmu.enterInitializationMode(tolerance=None, startTime=start, stopTime=stop)

    def exitInitializationMode(self):  # noqa: N802
        """fmi3ExitInitializationMode: into step mode."""
        self.fmu.exitInitializationMode()

    def getReal(self, vr):  # noqa: N802
        """fmi3GetFloat64 of scalars."""
        return self.fmu.getFloat64(vr) if vr else []

    def setReal(self, vr, values):  # noqa: N802
        """fmi3SetFloat64 of scalars."""
        if vr:
            self.fmu.setFloat64(vr, values)

    def getInteger(self, vr):  # noqa: N802
        """fmi3GetInt32, or fmi3GetInt64 for an Enumeration, per value."""
        return [(self.fmu.getInt64([v]) if v in self.enumerations else self.fmu.getInt32([v]))[0] for v in vr]

    def setInteger(self, vr, values):  # noqa: N802
        """fmi3SetInt32, or fmi3SetInt64 for an Enumeration, per value."""
        for v, x in zip(vr, values, strict=True):
            (self.fmu.setInt64 if v in self.enumerations else self.fmu.setInt32)([v], [int(x)])

    def getBoolean(self, vr):  # noqa: N802
        """fmi3GetBoolean."""
        return self.fmu.getBoolean(vr) if vr else []

    def setBoolean(self, vr, values):  # noqa: N802
        """fmi3SetBoolean."""
        self.fmu.setBoolean(vr, [bool(x) for x in values])

    def setString(self, vr, values):  # noqa: N802
        """fmi3SetString."""
        self.fmu.setString(vr, values)

    def doStep(self, currentCommunicationPoint, communicationStepSize):  # noqa: N802, N803
        """fmi3DoStep(t, h, noSetFMUStatePriorToCurrentPoint = true); terminate or early return is an error."""
        _event, terminate, early, reached = self.fmu.doStep(
            currentCommunicationPoint, communicationStepSize, noSetFMUStatePriorToCurrentPoint=True
        )
        if terminate or early:
            what = "asked to terminate the simulation" if terminate else "returned early"
            raise CosimError(
                f"fmi3DoStep(currentCommunicationPoint = {currentCommunicationPoint}, communicationStepSize = "
                f"{communicationStepSize}) {what} at t = {reached}; this master runs fixed steps to the end"
            )

    def terminate(self):
        """fmi3Terminate."""
        self.fmu.terminate()

    def freeInstance(self):  # noqa: N802
        """fmi3FreeInstance (and the library)."""
        self.fmu.freeInstance()


# Each archive's model description, its variables and its unpacked copy, kept per process and
# archive version: reading and unpacking both FMUs costs about 55 ms, a short fmpy run less
# than that, and a campaign's fmpy checks load both for every run. The copies go when the
# process ends (a pool's worker processes too) or with `release_archives()`.
_ARCHIVES: dict = {}
_ARCHIVES_LOCK = threading.Lock()  # a Dask worker may run tasks in threads


def _archive(path: pathlib.Path) -> tuple:
    """(description, variables, enums, unpacked folder) of the archive as it is now."""
    st = path.stat()
    key = (str(path.resolve()), st.st_mtime_ns, st.st_size)
    with _ARCHIVES_LOCK:
        if key not in _ARCHIVES:
            for old in [k for k in _ARCHIVES if k[0] == key[0]]:  # the same path, rebuilt since
                shutil.rmtree(_ARCHIVES.pop(old)[3], ignore_errors=True)
            description = read_model_description(str(path))
            variables = {v.name: v for v in description.modelVariables}
            enums = {v.name: choices(v) for v in description.modelVariables if choices(v)}
            _ARCHIVES[key] = (description, variables, enums, extract(str(path)))
        return _ARCHIVES[key]


def release_archives() -> None:
    """Removes the unpacked archives this process keeps (done when it exits, too)."""
    with _ARCHIVES_LOCK:
        while _ARCHIVES:
            shutil.rmtree(_ARCHIVES.popitem()[1][3], ignore_errors=True)


# At the exit of this process, and of a multiprocessing worker (which ends without atexit).
atexit.register(release_archives)
multiprocessing.util.Finalize(None, release_archives, exitpriority=10)


@dataclass
class FmuHandle:
    """One loaded FMU: its description, its variables by name and the running instance."""

    path: pathlib.Path
    prefix: str
    description: object = None
    variables: dict = field(default_factory=dict)
    enums: dict = field(default_factory=dict)
    slave: FMU2Slave | Slave3 | None = None
    unzipdir: str | None = None
    log: list = field(default_factory=list)

    def load(self, instance_name: str, model_exchange: bool = False) -> None:
        """Loads and instantiates the FMU for co-simulation (or, with `model_exchange`, for
        model exchange: `slave` is then fmpy's FMU2Model)."""
        if not self.path.exists():
            raise CosimError(f"{self.path} does not exist; build the FMUs with `bash fmu/build.sh`")
        self.description, self.variables, self.enums, self.unzipdir = _archive(self.path)
        if self.description.fmiVersion.startswith("3."):
            if model_exchange:
                raise CosimError(f"{self.path}: an FMI 3.0 FMU runs in co-simulation only here")
            _LOGS[instance_name] = self.log
            self.slave = Slave3(self.description, self.unzipdir, instance_name, self.log)
            self.slave.instantiate()
            return
        if model_exchange:
            from fmpy.fmi2 import FMU2Model

            self.slave = FMU2Model(
                guid=self.description.guid,
                unzipDirectory=self.unzipdir,
                modelIdentifier=self.description.modelExchange.modelIdentifier,
                instanceName=instance_name,
            )
        else:
            self.slave = FMU2Slave(
                guid=self.description.guid,
                unzipDirectory=self.unzipdir,
                modelIdentifier=self.description.coSimulation.modelIdentifier,
                instanceName=instance_name,
            )

        _LOGS[instance_name] = self.log
        from ctypes import byref

        from fmpy import calloc, free
        from fmpy.fmi2 import fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE, fmi2CallbackFunctions
        from fmpy.logging import addLoggerProxy

        callbacks = fmi2CallbackFunctions()
        # fmpy's logger proxy forwards to the last registered Python callback, so one
        # callback serves every instance and files messages by instance name.
        callbacks.logger = _logger()
        callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        addLoggerProxy(byref(callbacks))
        self._callbacks = callbacks  # keep the ctypes objects alive as long as the instance
        self.slave.instantiate(loggingOn=False, callbacks=callbacks)

    def vrs(self, names: list[str]) -> list[int]:
        """The value references of variables by name."""
        return [self.variables[n].valueReference for n in names]

    def expand(self, name: str, value) -> list[tuple[str, object]]:
        """NAME=VALUE → scalar assignments (arrays, enumerations by item name)."""
        if name in self.variables:
            return [(name, value)]
        elements = sorted(
            (v for v in self.variables if v.startswith(name + "[")), key=lambda s: int(s[len(name) + 1 : -1])
        )
        if not elements:
            close = [v for v in self.variables if name.split("[")[0] in v][:8]
            raise CosimError(f"{self.prefix}: no variable {name!r}" + (f"; did you mean {close}?" if close else ""))
        values = list(value) if isinstance(value, (list, tuple, np.ndarray)) else [value] * len(elements)
        if len(values) != len(elements):
            raise CosimError(f"{self.prefix}: {name} has {len(elements)} elements, got {len(values)} values")
        return list(zip(elements, values, strict=True))

    def set(self, name: str, value) -> None:
        """Sets NAME=VALUE (scalars, arrays, choices by item name); CosimError naming the FMU's reason if refused."""
        for scalar, v in self.expand(name, value):
            var = self.variables[scalar]
            vr = [var.valueReference]
            ty = kind(var)
            if ty not in ("Real", "Integer", "Enumeration", "Boolean", "String"):
                raise CosimError(
                    f"{self.prefix}: {scalar} is an FMI 3.0 {var.type}{' array' if ty == 'array' else ''} variable, "
                    "which this master does not set"
                )
            try:
                if ty == "Real":
                    self.slave.setReal(vr, [float(v)])
                elif ty in ("Integer", "Enumeration"):
                    if isinstance(v, str):
                        items = self.enums.get(scalar, {})
                        if v not in items:
                            raise CosimError(f"{self.prefix}: {scalar} = {v!r} is not one of {sorted(items)}")
                        v = items[v]
                    self.slave.setInteger(vr, [int(v)])
                elif ty == "Boolean":
                    if isinstance(v, str):
                        v = v.lower() in ("1", "true", "yes", "on")
                    self.slave.setBoolean(vr, [bool(v)])
                else:
                    self.slave.setString(vr, [str(v)])
            except CosimError:
                raise
            except Exception as e:
                msg = self.log[-1][2] if self.log else str(e)
                raise CosimError(f"{self.prefix}: setting {scalar} = {v!r} failed: {msg}") from e

    def free(self) -> None:
        """Frees the instance (once). The archive's unpacked copy stays for the next load in
        this process (`release_archives`)."""
        if self.slave is not None:
            try:
                self.slave.freeInstance()
            finally:
                self.slave = None


@dataclass
class Result:
    """A run: `time` and one column per recorded output, named `plant.q[1]` … ."""

    time: np.ndarray
    columns: dict
    status: str = "ok"
    message: str = ""

    def __getitem__(self, name: str) -> np.ndarray:
        return self.columns[name]

    def joints(self, prefix: str) -> np.ndarray:
        """(rows, 6) array of prefix[1..6], e.g. joints("plant.q")."""
        return np.column_stack([self.columns[f"{prefix}[{i}]"] for i in range(1, 7)])

    def to_csv(self, path) -> None:
        """Writes time and every column to a CSV file."""
        names = list(self.columns)
        data = np.column_stack([self.time] + [self.columns[n] for n in names])
        np.savetxt(path, data, delimiter=",", header=",".join(["time"] + names), comments="", fmt="%.17g")


def _outputs(h: FmuHandle, only: set | None = None) -> tuple[list[str], list[str]]:
    """The Real and the Boolean outputs a run records: every one, or those whose column
    (`plant.q`, `controller.tau` …, without the element) is in `only`."""

    def kept(v, ty):
        column = f"{h.prefix}.{v.name.split('[')[0]}"
        return v.causality == "output" and kind(v) == ty and (only is None or column in only)

    reals = [v.name for v in h.description.modelVariables if kept(v, "Real")]
    bools = [v.name for v in h.description.modelVariables if kept(v, "Boolean")]
    return reals, bools


def _initialize(plant: FmuHandle, ctrl: FmuHandle, plant_params, controller_params, t_end: float) -> None:
    """Loads both FMUs, sets up the experiment 0 … t_end, enters initialization mode and
    applies the parameters: the start every master of this module shares."""
    plant.load("plant")
    ctrl.load("controller")
    for h in (plant, ctrl):
        h.slave.setupExperiment(startTime=0.0, stopTime=t_end)
        h.slave.enterInitializationMode()
    for name, value in (plant_params or {}).items():
        plant.set(name, value)
    for name, value in (controller_params or {}).items():
        ctrl.set(name, value)


class _Arrays:
    """Reals and Booleans of one instance through fmpy's bound FMI functions, on ctypes arrays
    made once (FMI 2.0: fmi2Get/SetReal, fmi2GetBoolean; FMI 3.0: fmi3Get/SetFloat64,
    fmi3GetBoolean): what fmpy's getReal and setReal do, without building two arrays and a
    list per call."""

    def __init__(self, handle):
        slave = handle.slave
        self.v3 = isinstance(slave, Slave3)
        if self.v3:
            from fmpy.fmi3 import fmi3Boolean, fmi3Float64, fmi3ValueReference

            self.fmu = slave.fmu
            self.real, self.boolean, self.vr_type = fmi3Float64, fmi3Boolean, fmi3ValueReference
            self.bool_dtype = np.bool_
        else:
            from fmpy.fmi2 import fmi2Boolean, fmi2Real, fmi2ValueReference

            self.fmu = slave
            self.real, self.boolean, self.vr_type = fmi2Real, fmi2Boolean, fmi2ValueReference
            self.bool_dtype = np.int32

    def refs(self, vrs):
        """The value references as a ctypes array."""
        return (self.vr_type * len(vrs))(*vrs)

    def reals(self, n):
        """A ctypes array of n Reals and its numpy view."""
        buf = (self.real * n)()
        return buf, np.frombuffer(buf, dtype=np.float64, count=n) if n else np.empty(0)

    def booleans(self, n):
        """A ctypes array of n Booleans and its numpy view."""
        buf = (self.boolean * n)()
        return buf, np.frombuffer(buf, dtype=self.bool_dtype, count=n) if n else np.empty(0)

    def get_reals(self, vr, buf):
        f = self.fmu
        if self.v3:
            f.fmi3GetFloat64(f.component, vr, len(vr), buf, len(buf))
        else:
            f.fmi2GetReal(f.component, vr, len(vr), buf)

    def set_reals(self, vr, buf):
        f = self.fmu
        if self.v3:
            f.fmi3SetFloat64(f.component, vr, len(vr), buf, len(buf))
        else:
            f.fmi2SetReal(f.component, vr, len(vr), buf)

    def get_booleans(self, vr, buf):
        f = self.fmu
        if self.v3:
            f.fmi3GetBoolean(f.component, vr, len(vr), buf, len(buf))
        else:
            f.fmi2GetBoolean(f.component, vr, len(vr), buf)


class _Buffered:
    """The coupling of `simulate` on ctypes arrays made once (`_Arrays`): the plant's q, qd to
    the controller, its tau to the plant, and the recorded outputs (those the coupling reads
    come from its buffers, the rest from one call per FMU and type)."""

    def __init__(self, plant, ctrl, q_names, tau_names, p_real, p_bool, c_real, c_bool):
        self.pa, self.ca = _Arrays(plant), _Arrays(ctrl)
        self.p_state, self.c_in = self.pa.refs(plant.vrs(q_names)), self.ca.refs(ctrl.vrs(q_names))
        self.c_tau, self.p_tau = self.ca.refs(ctrl.vrs(tau_names)), self.pa.refs(plant.vrs(tau_names))
        self.state_buf, self.state = self.pa.reals(len(q_names))
        self.tau_buf, tau = self.ca.reals(len(tau_names))
        self.reads = []  # (get, value references, buffer)
        self.copies = []  # (view, indices in it, columns of the row)
        column = 0
        for arrays, handle, reals, bools, own_names, own_view in (
            (self.pa, plant, p_real, p_bool, q_names, self.state),
            (self.ca, ctrl, c_real, c_bool, tau_names, tau),
        ):
            apart = [x for x in reals if x not in own_names]
            own = [(own_names.index(x), column + j) for j, x in enumerate(reals) if x in own_names]
            read = [(apart.index(x), column + j) for j, x in enumerate(reals) if x not in own_names]
            column += len(reals)
            groups = [(own_view, own)]
            if apart:
                buf, view = arrays.reals(len(apart))
                self.reads.append((arrays.get_reals, arrays.refs(handle.vrs(apart)), buf))
                groups.append((view, read))
            if bools:
                buf, view = arrays.booleans(len(bools))
                self.reads.append((arrays.get_booleans, arrays.refs(handle.vrs(bools)), buf))
                groups.append((view, [(i, column + i) for i in range(len(bools))]))
                column += len(bools)
            for view, pairs in groups:
                if pairs:
                    src, dst = zip(*pairs, strict=True)
                    self.copies.append((view, np.array(src), np.array(dst)))
        self.width = column

    def couple(self):
        """Plant q, qd -> controller; controller tau -> plant."""
        self.pa.get_reals(self.p_state, self.state_buf)
        self.ca.set_reals(self.c_in, self.state_buf)
        self.ca.get_reals(self.c_tau, self.tau_buf)
        self.pa.set_reals(self.p_tau, self.tau_buf)

    def record(self, row):
        """The recorded outputs at this point into `row` (Booleans as 0.0 / 1.0)."""
        for get, vr, buf in self.reads:
            get(vr, buf)
        for view, src, dst in self.copies:
            row[dst] = view[src]


def simulate(
    plant_params: dict | None = None,
    controller_params: dict | None = None,
    t_end: float = 6.0,
    step: float = 1e-3,
    plant_fmu=DEFAULT_PLANT,
    controller_fmu=DEFAULT_CONTROLLER,
    record_every: int = 1,
    on_step=None,
    start: dict | None = None,
    outputs: set | None = None,
) -> Result:
    """Runs the connected FMUs from 0 to t_end with communication step `step`.

    Every output of both FMUs is recorded every `record_every` steps (and at the end).
    A failing FMU call raises CosimError with the FMU's own log messages; a run that
    produces non-finite values is returned with status "diverged".

    `start` = {"plant": bytes, "controller": bytes, "k": k, "tune": {name: value}} starts
    the run at t_k from serialized FMU states (fmi2DeSerializeFMUstate, fmi2SetFMUstate)
    and sets the tunable `tune` parameters of the plant there: the rows begin at t_k.
    `outputs` = {"plant.q", "controller.tau", …} records only those outputs (the run is the
    same; reading fewer values makes it faster)."""
    plant = FmuHandle(pathlib.Path(plant_fmu), "plant")
    ctrl = FmuHandle(pathlib.Path(controller_fmu), "controller")
    try:
        _initialize(plant, ctrl, plant_params, controller_params, t_end)
        if isinstance(plant.slave, Slave3) or isinstance(ctrl.slave, Slave3):
            raise CosimError(
                "simulate couples two FMI 2.0 archives by PumaController's names; run an FMI 3.0 "
                "controller with simulate_wired and a wiring"
            )
        q_names = [f"q[{i}]" for i in range(1, 7)] + [f"qd[{i}]" for i in range(1, 7)]
        tau_names = [f"tau[{i}]" for i in range(1, 7)]
        ctrl.slave.setReal(ctrl.vrs(q_names), plant.slave.getReal(plant.vrs(q_names)))
        for h in (plant, ctrl):
            h.slave.exitInitializationMode()
        p_real, p_bool = _outputs(plant, outputs)
        c_real, c_bool = _outputs(ctrl, outputs)
        n = int(round(t_end / step))
        first = 0
        if start is not None:
            for h, blob in ((plant, start["plant"]), (ctrl, start["controller"])):
                state = h.slave.deSerializeFMUstate(blob)
                h.slave.setFMUstate(state)
                h.slave.freeFMUstate(state)
            for name, value in start.get("tune", {}).items():
                plant.set(name, value)
            first = int(start["k"])
        # The loop calls fmpy's bound FMI functions on arrays made once (fmpy's getReal and
        # setReal build two ctypes arrays and a list per call, most of a step's cost here); the
        # recorded outputs the coupling reads anyway come from its buffers.
        link = _Buffered(plant, ctrl, q_names, tau_names, p_real, p_bool, c_real, c_bool)
        recorded = (n - first) // record_every + 2
        data = np.empty((recorded, link.width))
        times = np.empty(recorded)
        rows = 0
        status, message = "ok", ""
        for k in range(first, n + 1):
            t = k * step
            link.couple()
            if k % record_every == 0 or k == n:
                times[rows] = t
                link.record(data[rows])
                rows += 1
                if on_step is not None:
                    on_step(t)
            if not np.isfinite(link.state).all():
                status, message = "diverged", f"non-finite plant state at t = {t}"
                break
            if k == n:
                break
            plant.slave.doStep(currentCommunicationPoint=t, communicationStepSize=step)
            ctrl.slave.doStep(currentCommunicationPoint=t, communicationStepSize=step)
        for h in (plant, ctrl):
            h.slave.terminate()
        names = [f"plant.{x}" for x in p_real + p_bool] + [f"controller.{x}" for x in c_real + c_bool]
        data = data[:rows]
        return Result(times[:rows].copy(), {nm: data[:, i].copy() for i, nm in enumerate(names)}, status, message)
    except CosimError:
        raise
    except Exception as e:  # an FMI call failed: say which, with the FMU's own messages
        logs = [m for h in (plant, ctrl) for (_, _, m) in h.log]
        raise CosimError(f"{e}" + (f"; FMU log: {' | '.join(logs[-5:])}" if logs else "")) from e
    finally:
        plant.free()
        ctrl.free()


def bench_reference(t_end: float, step: float, settings: dict | None = None, cosim=None) -> np.ndarray:
    """The bench's reference trajectory at every communication point, (N + 1) × 19: t,
    q[1..6], qd[1..6], qdd[1..6], from `puma::trajectory` (`puma-cosim reference`; one
    implementation). `settings`: `traj.*` values (default the paper's trajectory)."""
    import subprocess

    from . import rust

    cmd = [str(cosim or paths.COSIM), "reference", "--t-end", repr(float(t_end)), "--step", repr(float(step))]
    cmd += [f"{k}={rust.text(v)}" for k, v in sorted((settings or {}).items())]
    proc = subprocess.run(cmd, capture_output=True)
    if proc.returncode != 0:
        raise CosimError(f"the bench's reference: {proc.stderr.decode(errors='replace').strip()}")
    return np.frombuffer(proc.stdout, dtype="<f8").reshape(-1, 19)


def simulate_wired(
    plant_params: dict | None,
    controller_params: dict | None,
    wiring,
    t_end: float = 6.0,
    step: float = 1e-3,
    plant_fmu=DEFAULT_PLANT,
    controller_fmu=DEFAULT_CONTROLLER,
    reference: dict | None = None,
    cosim=None,
    outputs: set | None = None,
) -> Result:
    """Runs the plant with any FMI 2.0 or FMI 3.0 co-simulation controller connected by
    `wiring` (a `pumaftc.wiring.Wiring`), with the schedule of `simulate`: at t_k the wired
    plant outputs and the bench's reference (`reference`: its `traj.*` settings) go to the
    controller's inputs, its wired outputs to the plant's tau, then fmi2DoStep on both (an
    FMI 3.0 controller: `Slave3`, fmi3DoStep in step mode, the same schedule).
    Records every Real and Boolean output of both FMUs, the plant's input `plant.tau[i]`
    (the command it received) and the bench's reference `reference.q[i]` at each point
    (`outputs`: only those outputs, as in `simulate`)."""
    plant = FmuHandle(pathlib.Path(plant_fmu), "plant")
    ctrl = FmuHandle(pathlib.Path(controller_fmu), "controller")
    ref = bench_reference(t_end, step, reference, cosim)
    column = {"q": 1, "qd": 7, "qdd": 13}
    try:
        _initialize(plant, ctrl, plant_params, controller_params, t_end)
        handles = {"plant": plant, "controller": ctrl}
        to_ctrl, to_plant = [], []
        for link in wiring.links:
            fmu, _, name = link.to.partition(".")
            sfmu, _, sname = link.source.partition(".")
            if sfmu == "reference":
                sig, j = sname[:-1].split("[")
                src = ("reference", column[sig] + int(j) - 1)
            else:
                src = (sfmu, handles[sfmu].variables[sname].valueReference)
            (to_ctrl if fmu == "controller" else to_plant).append(
                (handles[fmu].variables[name].valueReference, src, link.factor, link.offset, name)
            )
        tau_names = [f"tau[{i}]" for i in range(1, 7)]
        to_plant.sort(key=lambda x: tau_names.index(x[4]))
        p_src = [src[1] for _, src, *_ in to_ctrl if src[0] == "plant"]
        c_src = [src[1] for _, src, *_ in to_plant]
        # The exchange on ctypes arrays made once (fmpy's bound FMI functions, `_Arrays`); a
        # link converts as x if it is the identity, else factor * x + offset.
        pa, ca = _Arrays(plant), _Arrays(ctrl)
        p_src_vr, (p_src_buf, p_src_view) = pa.refs(p_src), pa.reals(len(p_src))
        c_in_vr, (c_in_buf, c_in_view) = ca.refs([vr for vr, *_ in to_ctrl]), ca.reals(len(to_ctrl))
        from_plant = np.array([src[0] == "plant" for _, src, *_ in to_ctrl], dtype=bool)
        p_index = np.array([p_src.index(src[1]) if src[0] == "plant" else 0 for _, src, *_ in to_ctrl], dtype=int)
        r_col = np.array([src[1] if src[0] == "reference" else 0 for _, src, *_ in to_ctrl], dtype=int)
        f_in, o_in = np.array([x[2] for x in to_ctrl], dtype=float), np.array([x[3] for x in to_ctrl], dtype=float)
        ident_in = (f_in == 1.0) & (o_in == 0.0)
        c_out_vr, (c_out_buf, c_out_view) = ca.refs(c_src), ca.reals(len(c_src))
        p_tau_vr, (p_tau_buf, tau) = pa.refs([vr for vr, *_ in to_plant]), pa.reals(len(to_plant))
        f_out, o_out = np.array([x[2] for x in to_plant], dtype=float), np.array([x[3] for x in to_plant], dtype=float)
        ident_out = (f_out == 1.0) & (o_out == 0.0)

        def exchange(k):
            if p_src:
                pa.get_reals(p_src_vr, p_src_buf)
            if to_ctrl:
                x = np.where(from_plant, p_src_view[p_index], ref[k, r_col])
                c_in_view[:] = np.where(ident_in, x, f_in * x + o_in)
                ca.set_reals(c_in_vr, c_in_buf)
            ca.get_reals(c_out_vr, c_out_buf)
            tau[:] = np.where(ident_out, c_out_view, f_out * c_out_view + o_out)
            pa.set_reals(p_tau_vr, p_tau_buf)

        exchange(0)
        for h in (plant, ctrl):
            h.slave.exitInitializationMode()
        p_real, p_bool = _outputs(plant, outputs)
        c_real, c_bool = _outputs(ctrl, outputs)
        recorded = []  # (get, value references, buffer, view as float)
        for arrays, handle, reals, bools in ((pa, plant, p_real, p_bool), (ca, ctrl, c_real, c_bool)):
            buf, view = arrays.reals(len(reals))
            recorded.append((arrays.get_reals, arrays.refs(handle.vrs(reals)), buf, view))
            buf, view = arrays.booleans(len(bools))
            recorded.append((arrays.get_booleans, arrays.refs(handle.vrs(bools)), buf, view))
        q_vr = pa.refs(plant.vrs([f"q[{i}]" for i in range(1, 7)] + [f"qd[{i}]" for i in range(1, 7)]))
        q_buf, q_view = pa.reals(12)
        n = int(round(t_end / step))
        width = sum(len(view) for *_, view in recorded) + len(tau) + 6
        data, times, rows = np.empty((n + 1, width)), np.empty(n + 1), 0
        status, message = "ok", ""
        for k in range(n + 1):
            t = k * step
            exchange(k)
            times[rows] = t
            at = 0
            for get, vr, buf, view in recorded:
                if len(vr):
                    get(vr, buf)
                    data[rows, at : at + len(view)] = view
                    at += len(view)
            data[rows, at : at + len(tau)] = tau
            data[rows, at + len(tau) :] = ref[k, 1:7]
            rows += 1
            pa.get_reals(q_vr, q_buf)
            if not np.isfinite(q_view).all():
                status, message = "diverged", f"non-finite plant state at t = {t}"
                break
            if k == n:
                break
            plant.slave.doStep(currentCommunicationPoint=t, communicationStepSize=step)
            ctrl.slave.doStep(currentCommunicationPoint=t, communicationStepSize=step)
        for h in (plant, ctrl):
            h.slave.terminate()
        names = (
            [f"plant.{x}" for x in p_real + p_bool]
            + [f"controller.{x}" for x in c_real + c_bool]
            + [f"plant.{x}" for x in tau_names]
            + [f"reference.q[{j}]" for j in range(1, 7)]
        )
        data = data[:rows]
        return Result(times[:rows].copy(), {nm: data[:, i].copy() for i, nm in enumerate(names)}, status, message)
    except CosimError:
        raise
    except Exception as e:  # an FMI call failed: say which, with the FMU's own messages
        logs = [m for h in (plant, ctrl) for (_, _, m) in h.log]
        raise CosimError(f"{e}" + (f"; FMU log: {' | '.join(logs[-5:])}" if logs else "")) from e
    finally:
        plant.free()
        ctrl.free()


def parse_assignments(items: list[str]) -> dict:
    """NAME=VALUE arguments of a command line as a parameter dict: numbers as int or float,
    comma-separated values as a list of floats, anything else as text (an item name)."""
    out = {}
    for it in items:
        if "=" not in it:
            raise SystemExit(f"expected NAME=VALUE, got {it!r}")
        name, value = it.split("=", 1)
        if "," in value:
            out[name] = [float(v) for v in value.split(",")]
        else:
            try:
                out[name] = float(value) if any(c in value for c in ".e") or value.lstrip("-").isdigit() else value
            except ValueError:
                out[name] = value
            if isinstance(out[name], float) and out[name].is_integer() and "." not in value and "e" not in value:
                out[name] = int(out[name])
    return out


def main(argv=None) -> int:
    """The command line (`puma-fmpy`): 0 ok, 1 an FMU call failed, 2 the run diverged."""
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--plant-fmu", default=str(DEFAULT_PLANT))
    ap.add_argument("--controller-fmu", default=str(DEFAULT_CONTROLLER))
    ap.add_argument("--t-end", type=float, default=6.0)
    ap.add_argument("--step", type=float, default=1e-3)
    ap.add_argument("--plant", nargs="*", default=[], metavar="NAME=VALUE")
    ap.add_argument("--controller", nargs="*", default=[], metavar="NAME=VALUE")
    ap.add_argument("--csv", help="write every output to this CSV file")
    args = ap.parse_args(argv)
    try:
        r = simulate(
            parse_assignments(args.plant),
            parse_assignments(args.controller),
            args.t_end,
            args.step,
            args.plant_fmu,
            args.controller_fmu,
        )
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
