"""A thin ctypes binding of an FMI 3.0 FMU (model exchange or co-simulation) for tests that
need raw status codes: every call returns the fmi3Status (fmpy's FMU3 classes raise), every
log message of the FMU is captured, and every function of fmi3Functions.h is bound with the
header's argument types (fmi3Boolean a one-byte C bool, size_t lengths)."""

from __future__ import annotations

import ctypes as C
import pathlib
import re
import tempfile
import zipfile

import numpy as np
from fmpy import read_model_description

OK, WARNING, DISCARD, ERROR, FATAL = 0, 1, 2, 3, 4
HEADER = pathlib.Path(__import__("fmpy").__file__).parent / "c-code" / "fmi3Functions.h"

LOG_MESSAGE = C.CFUNCTYPE(None, C.c_void_p, C.c_int, C.c_char_p, C.c_char_p)
b, d, sz, vr, st, ptr = C.c_bool, C.c_double, C.c_size_t, C.POINTER(C.c_uint32), C.c_int, C.c_void_p
P = C.POINTER

# Every function of fmi3Functions.h: (result, argument types).
SIGNATURES = {
    "fmi3GetVersion": (C.c_char_p, []),
    "fmi3SetDebugLogging": (st, [ptr, b, sz, P(C.c_char_p)]),
    "fmi3InstantiateModelExchange": (ptr, [C.c_char_p, C.c_char_p, C.c_char_p, b, b, ptr, LOG_MESSAGE]),
    "fmi3InstantiateCoSimulation": (
        ptr,
        [C.c_char_p, C.c_char_p, C.c_char_p, b, b, b, b, vr, sz, ptr, LOG_MESSAGE, ptr],
    ),
    "fmi3InstantiateScheduledExecution": (
        ptr,
        [C.c_char_p, C.c_char_p, C.c_char_p, b, b, ptr, LOG_MESSAGE, ptr, ptr, ptr],
    ),
    "fmi3FreeInstance": (None, [ptr]),
    "fmi3EnterInitializationMode": (st, [ptr, b, d, d, b, d]),
    "fmi3ExitInitializationMode": (st, [ptr]),
    "fmi3EnterEventMode": (st, [ptr]),
    "fmi3Terminate": (st, [ptr]),
    "fmi3Reset": (st, [ptr]),
    "fmi3GetNumberOfVariableDependencies": (st, [ptr, C.c_uint32, P(sz)]),
    "fmi3GetVariableDependencies": (st, [ptr, C.c_uint32, P(sz), vr, P(sz), P(C.c_int), sz]),
    "fmi3GetFMUState": (st, [ptr, P(ptr)]),
    "fmi3SetFMUState": (st, [ptr, ptr]),
    "fmi3FreeFMUState": (st, [ptr, P(ptr)]),
    "fmi3SerializedFMUStateSize": (st, [ptr, ptr, P(sz)]),
    "fmi3SerializeFMUState": (st, [ptr, ptr, C.c_char_p, sz]),
    "fmi3DeserializeFMUState": (st, [ptr, C.c_char_p, sz, P(ptr)]),
    "fmi3GetDirectionalDerivative": (st, [ptr, vr, sz, vr, sz, P(d), sz, P(d), sz]),
    "fmi3GetAdjointDerivative": (st, [ptr, vr, sz, vr, sz, P(d), sz, P(d), sz]),
    "fmi3EnterConfigurationMode": (st, [ptr]),
    "fmi3ExitConfigurationMode": (st, [ptr]),
    "fmi3GetClock": (st, [ptr, vr, sz, P(b)]),
    "fmi3SetClock": (st, [ptr, vr, sz, P(b)]),
    "fmi3GetIntervalDecimal": (st, [ptr, vr, sz, P(d), P(C.c_int)]),
    "fmi3GetIntervalFraction": (st, [ptr, vr, sz, P(C.c_uint64), P(C.c_uint64), P(C.c_int)]),
    "fmi3GetShiftDecimal": (st, [ptr, vr, sz, P(d)]),
    "fmi3GetShiftFraction": (st, [ptr, vr, sz, P(C.c_uint64), P(C.c_uint64)]),
    "fmi3SetIntervalDecimal": (st, [ptr, vr, sz, P(d)]),
    "fmi3SetIntervalFraction": (st, [ptr, vr, sz, P(C.c_uint64), P(C.c_uint64)]),
    "fmi3SetShiftDecimal": (st, [ptr, vr, sz, P(d)]),
    "fmi3SetShiftFraction": (st, [ptr, vr, sz, P(C.c_uint64), P(C.c_uint64)]),
    "fmi3EvaluateDiscreteStates": (st, [ptr]),
    "fmi3UpdateDiscreteStates": (st, [ptr, P(b), P(b), P(b), P(b), P(b), P(d)]),
    "fmi3EnterContinuousTimeMode": (st, [ptr]),
    "fmi3CompletedIntegratorStep": (st, [ptr, b, P(b), P(b)]),
    "fmi3SetTime": (st, [ptr, d]),
    "fmi3SetContinuousStates": (st, [ptr, P(d), sz]),
    "fmi3GetContinuousStateDerivatives": (st, [ptr, P(d), sz]),
    "fmi3GetEventIndicators": (st, [ptr, P(d), sz]),
    "fmi3GetContinuousStates": (st, [ptr, P(d), sz]),
    "fmi3GetNominalsOfContinuousStates": (st, [ptr, P(d), sz]),
    "fmi3GetNumberOfEventIndicators": (st, [ptr, P(sz)]),
    "fmi3GetNumberOfContinuousStates": (st, [ptr, P(sz)]),
    "fmi3EnterStepMode": (st, [ptr]),
    "fmi3GetOutputDerivatives": (st, [ptr, vr, sz, P(C.c_int32), P(d), sz]),
    "fmi3DoStep": (st, [ptr, d, d, b, P(b), P(b), P(b), P(d)]),
    "fmi3ActivateModelPartition": (st, [ptr, C.c_uint32, d]),
}
# The typed getters and setters: fmi3Get/Set{Type}(instance, vrs, nvr, values, nValues).
CTYPES = {
    "Float32": C.c_float,
    "Float64": C.c_double,
    "Int8": C.c_int8,
    "UInt8": C.c_uint8,
    "Int16": C.c_int16,
    "UInt16": C.c_uint16,
    "Int32": C.c_int32,
    "UInt32": C.c_uint32,
    "Int64": C.c_int64,
    "UInt64": C.c_uint64,
    "Boolean": C.c_bool,
    "String": C.c_char_p,
    "Binary": C.c_void_p,
}
for _t, _c in CTYPES.items():
    if _t == "Binary":
        SIGNATURES["fmi3GetBinary"] = (st, [ptr, vr, sz, P(sz), P(_c), sz])
        SIGNATURES["fmi3SetBinary"] = (st, [ptr, vr, sz, P(sz), P(_c), sz])
    else:
        SIGNATURES[f"fmi3Get{_t}"] = (st, [ptr, vr, sz, P(_c), sz])
        SIGNATURES[f"fmi3Set{_t}"] = (st, [ptr, vr, sz, P(_c), sz])
# The type of each variable's getter (FMI 3.0 exchanges Enumerations as Int64).
ACCESSOR = {"Float64": "Float64", "Int32": "Int32", "Enumeration": "Int64", "Boolean": "Boolean", "String": "String"}


def header_functions() -> list[str]:
    """The functions fmi3Functions.h declares (fmpy's copy of the header)."""
    return re.findall(r"^FMI3_Export\s+\w+TYPE\s+(fmi3\w+);", HEADER.read_text(), flags=re.M)


def size(v) -> int:
    """The number of values of a variable (its fixed dimensions' product)."""
    return int(np.prod([int(x.start) for x in v.dimensions])) if v.dimensions else 1


class Fmu:
    """An unpacked FMI 3.0 FMU: its shared library and its model description."""

    def __init__(self, path: pathlib.Path, platform: str = "x86_64-linux"):
        self.path = pathlib.Path(path)
        self.tmp = tempfile.TemporaryDirectory()
        self.dir = pathlib.Path(self.tmp.name)
        with zipfile.ZipFile(self.path) as z:
            z.extractall(self.dir)
        self.md = read_model_description(str(self.path))
        self.ident = self.md.coSimulation.modelIdentifier
        self.lib = C.CDLL(str(self.dir / "binaries" / platform / (self.ident + ".so")))
        self.vars = {v.name: v for v in self.md.modelVariables}
        for name, (res, args) in SIGNATURES.items():
            f = getattr(self.lib, name)
            f.restype = res
            f.argtypes = args

    def instance(
        self,
        name="test",
        token=None,
        interface="CS",
        logging_on=False,
        event_mode=False,
        early_return=False,
        resources="default",
    ) -> Instance:
        return Instance(self, name, token or self.md.guid, interface, logging_on, event_mode, early_return, resources)

    def items(self, name: str) -> dict:
        """The items of an Enumeration variable: name → value."""
        t = next(t for t in self.md.typeDefinitions if t.name == self.vars[name].declaredType.name)
        return {i.name: int(i.value) for i in t.items}


class Instance:
    """One instance; `log` collects (status, category, message)."""

    def __init__(self, fmu: Fmu, name, token, interface, logging_on, event_mode, early_return, resources):
        self.fmu, self.L, self.interface = fmu, fmu.lib, interface
        self.log: list[tuple[int, str, str]] = []

        def logger(_env, status, category, message):
            self.log.append((status, (category or b"").decode(), (message or b"").decode()))

        self._cb = LOG_MESSAGE(logger)
        if resources == "default":
            resources = str(fmu.dir / "resources") + "/"
        res = None if resources is None else resources.encode()
        if interface == "ME":
            self.c = self.L.fmi3InstantiateModelExchange(
                name.encode(), token.encode(), res, False, logging_on, None, self._cb
            )
        else:
            self.c = self.L.fmi3InstantiateCoSimulation(
                name.encode(),
                token.encode(),
                res,
                False,
                logging_on,
                event_mode,
                early_return,
                None,
                0,
                None,
                self._cb,
                None,
            )

    def free(self):
        if self.c:
            self.L.fmi3FreeInstance(self.c)
            self.c = None

    def messages(self) -> str:
        return " | ".join(m for _, _, m in self.log)

    def vr(self, name: str) -> int:
        return self.fmu.vars[name].valueReference

    # --- lifecycle ---
    def enter(self, start=0.0, stop=None):
        return self.L.fmi3EnterInitializationMode(self.c, False, 0.0, start, stop is not None, stop or 0.0)

    def exit(self):
        return self.L.fmi3ExitInitializationMode(self.c)

    def init(self, params: dict | None = None, stop=None) -> int:
        """enter + set params + exit; the first non-OK status (or OK)."""
        s = self.enter(stop=stop)
        if s != OK:
            return s
        for k, v in (params or {}).items():
            s = self.set(k, v)
            if s != OK:
                return s
        return self.exit()

    def step(self, t, h):
        """fmi3DoStep: (status, eventHandlingNeeded, terminateSimulation, earlyReturn, lastSuccessfulTime)."""
        e, term, early, last = C.c_bool(), C.c_bool(), C.c_bool(), C.c_double()
        s = self.L.fmi3DoStep(self.c, t, h, True, C.byref(e), C.byref(term), C.byref(early), C.byref(last))
        return s, e.value, term.value, early.value, last.value

    def update_discrete_states(self):
        """(status, discreteStatesNeedUpdate, terminate, nominalsChanged, valuesChanged, nextEventTime or None)."""
        f = [C.c_bool() for _ in range(5)]
        t = C.c_double()
        s = self.L.fmi3UpdateDiscreteStates(self.c, *[C.byref(x) for x in f], C.byref(t))
        return (s, f[0].value, f[1].value, f[2].value, f[3].value, t.value if f[4].value else None)

    def event_iteration(self, limit=100):
        for _ in range(limit):
            r = self.update_discrete_states()
            if r[0] != OK or not r[1]:
                return r
        raise AssertionError("the event iteration did not end")

    # --- values ---
    def get_typed(self, type_: str, vrs: list[int], n: int):
        values = (CTYPES[type_] * max(n, 1))()
        s = getattr(self.L, f"fmi3Get{type_}")(self.c, (C.c_uint32 * len(vrs))(*vrs), len(vrs), values, n)
        return s, list(values)[:n]

    def set_typed(self, type_: str, vrs: list[int], values: list):
        arr = (CTYPES[type_] * max(len(values), 1))(*values)
        return getattr(self.L, f"fmi3Set{type_}")(self.c, (C.c_uint32 * len(vrs))(*vrs), len(vrs), arr, len(values))

    def get(self, name: str):
        """The value(s) of a variable with its type's getter: a list for an array."""
        v = self.fmu.vars[name]
        n = size(v)
        s, values = self.get_typed(ACCESSOR[v.type], [v.valueReference], n)
        if v.type == "String":
            values = [(x or b"").decode() for x in values]
        return s, (values if v.dimensions else values[0])

    def get_many(self, names: list[str]):
        """Float64 values of several variables in one call (serialized, concatenated)."""
        vrs = [self.vr(n) for n in names]
        return self.get_typed("Float64", vrs, sum(size(self.fmu.vars[n]) for n in names))

    def set(self, name: str, value):
        """Sets a variable (an array from a list, a scalar broadcast to every element;
        Enumerations by item name or value)."""
        v = self.fmu.vars[name]
        n = size(v)
        values = list(value) if isinstance(value, (list, tuple, np.ndarray)) else [value] * n
        if v.type == "Enumeration":
            values = [self.fmu.items(name)[x] if isinstance(x, str) else int(x) for x in values]
        elif v.type == "String":
            values = [str(x).encode() for x in values]
        elif v.type == "Float64":
            values = [float(x) for x in values]
        return self.set_typed(ACCESSOR[v.type], [v.valueReference], values)

    # --- FMU state ---
    def get_state(self, state=None):
        p = C.c_void_p(state)
        s = self.L.fmi3GetFMUState(self.c, C.byref(p))
        return s, p.value

    def set_state(self, state):
        return self.L.fmi3SetFMUState(self.c, state)

    def free_state(self, state):
        p = C.c_void_p(state)
        return self.L.fmi3FreeFMUState(self.c, C.byref(p))

    def serialize(self, state) -> tuple[int, bytes]:
        n = C.c_size_t()
        s = self.L.fmi3SerializedFMUStateSize(self.c, state, C.byref(n))
        if s != OK:
            return s, b""
        buf = C.create_string_buffer(n.value)
        s = self.L.fmi3SerializeFMUState(self.c, state, buf, n.value)
        return s, buf.raw

    def deserialize(self, data: bytes):
        p = C.c_void_p()
        s = self.L.fmi3DeserializeFMUState(self.c, data, len(data), C.byref(p))
        return s, p.value

    # --- model exchange ---
    def set_time(self, t):
        return self.L.fmi3SetTime(self.c, t)

    def vector(self, name, n):
        out = (C.c_double * max(n, 1))()
        s = getattr(self.L, name)(self.c, out, n)
        return s, list(out)[:n]

    def states(self, n=12):
        return self.vector("fmi3GetContinuousStates", n)

    def derivatives(self, n=12):
        return self.vector("fmi3GetContinuousStateDerivatives", n)

    def indicators(self, n=12):
        return self.vector("fmi3GetEventIndicators", n)

    def set_states(self, x):
        return self.L.fmi3SetContinuousStates(self.c, (C.c_double * max(len(x), 1))(*x), len(x))

    def completed_step(self):
        enter, stop = C.c_bool(), C.c_bool()
        s = self.L.fmi3CompletedIntegratorStep(self.c, True, C.byref(enter), C.byref(stop))
        return s, enter.value, stop.value

    def number_of(self, what: str):
        n = C.c_size_t()
        s = getattr(self.L, f"fmi3GetNumberOf{what}")(self.c, C.byref(n))
        return s, n.value

    # --- derivatives and dependencies ---
    def _derivative(self, fn, unknowns, knowns, seed, n_out):
        u = (C.c_uint32 * len(unknowns))(*[self.vr(x) for x in unknowns])
        k = (C.c_uint32 * len(knowns))(*[self.vr(x) for x in knowns])
        out = (C.c_double * max(n_out, 1))()
        s = fn(self.c, u, len(unknowns), k, len(knowns), (C.c_double * max(len(seed), 1))(*seed), len(seed), out, n_out)
        return s, list(out)[:n_out]

    def directional(self, unknowns, knowns, seed):
        n = sum(size(self.fmu.vars[x]) for x in unknowns)
        return self._derivative(self.L.fmi3GetDirectionalDerivative, unknowns, knowns, seed, n)

    def adjoint(self, unknowns, knowns, seed):
        n = sum(size(self.fmu.vars[x]) for x in knowns)
        return self._derivative(self.L.fmi3GetAdjointDerivative, unknowns, knowns, seed, n)

    def dependencies(self, name: str):
        """fmi3GetVariableDependencies: (status, [(element, known vr, known element, kind)])."""
        ref = self.vr(name)
        n = C.c_size_t()
        s = self.L.fmi3GetNumberOfVariableDependencies(self.c, ref, C.byref(n))
        if s != OK:
            return s, []
        k = n.value
        e, known, ke, kind = (
            (C.c_size_t * max(k, 1))(),
            (C.c_uint32 * max(k, 1))(),
            (C.c_size_t * max(k, 1))(),
            (C.c_int * max(k, 1))(),
        )
        s = self.L.fmi3GetVariableDependencies(self.c, ref, e, known, ke, kind, k)
        return s, [(e[j], known[j], ke[j], kind[j]) for j in range(k)]
