"""A thin ctypes binding of an FMI 2.0 FMU (co-simulation or model exchange) for tests that need
raw status codes.

Unlike fmpy's FMU2Slave it never raises on a status: every call returns the fmi2Status so a
test can assert that a forbidden call fails, and every log message of the FMU is captured.
"""

from __future__ import annotations

import ctypes as C
import pathlib
import tempfile
import zipfile

from fmpy import read_model_description

OK, WARNING, DISCARD, ERROR, FATAL = 0, 1, 2, 3, 4

# The FMU logger is variadic; the FMUs call it with message "%s" and the text as the first
# variadic argument. On x86-64 System V that argument arrives like a sixth fixed pointer
# argument, so a 6-argument callback reads it.
LOGGER = C.CFUNCTYPE(None, C.c_void_p, C.c_char_p, C.c_int, C.c_char_p, C.c_char_p, C.c_char_p)
ALLOC = C.CFUNCTYPE(C.c_void_p, C.c_size_t, C.c_size_t)
FREE = C.CFUNCTYPE(None, C.c_void_p)
STEP_FINISHED = C.CFUNCTYPE(None, C.c_void_p, C.c_int)

_libc = C.CDLL(None)
_libc.calloc.restype = C.c_void_p
_libc.calloc.argtypes = [C.c_size_t, C.c_size_t]
_libc.free.argtypes = [C.c_void_p]


class Callbacks(C.Structure):
    _fields_ = [
        ("logger", LOGGER),
        ("allocateMemory", ALLOC),
        ("freeMemory", FREE),
        ("stepFinished", C.c_void_p),
        ("componentEnvironment", C.c_void_p),
    ]


class EventInfo(C.Structure):
    _fields_ = [
        ("newDiscreteStatesNeeded", C.c_int),
        ("terminateSimulation", C.c_int),
        ("nominalsOfContinuousStatesChanged", C.c_int),
        ("valuesOfContinuousStatesChanged", C.c_int),
        ("nextEventTimeDefined", C.c_int),
        ("nextEventTime", C.c_double),
    ]


MODEL_EXCHANGE, CO_SIMULATION = 0, 1


class Fmu:
    """An unpacked FMU: its shared library and its model description."""

    def __init__(self, path: pathlib.Path):
        self.path = pathlib.Path(path)
        self.tmp = tempfile.TemporaryDirectory()
        with zipfile.ZipFile(self.path) as z:
            z.extractall(self.tmp.name)
        self.md = read_model_description(str(self.path))
        ident = self.md.coSimulation.modelIdentifier
        self.lib = C.CDLL(str(pathlib.Path(self.tmp.name, "binaries", "linux64", ident + ".so")))
        self.vars = {v.name: v for v in self.md.modelVariables}
        from pumaftc.masters.cosim import choices

        self.enums = {v.name: choices(v) for v in self.md.modelVariables if choices(v)}
        L = self.lib
        c, vr, st = C.c_void_p, C.POINTER(C.c_uint), C.c_int
        sig = {
            "fmi2Instantiate": (
                c,
                [C.c_char_p, C.c_int, C.c_char_p, C.c_char_p, C.POINTER(Callbacks), C.c_int, C.c_int],
            ),
            "fmi2FreeInstance": (None, [c]),
            "fmi2SetDebugLogging": (st, [c, C.c_int, C.c_size_t, C.POINTER(C.c_char_p)]),
            "fmi2SetupExperiment": (st, [c, C.c_int, C.c_double, C.c_double, C.c_int, C.c_double]),
            "fmi2EnterInitializationMode": (st, [c]),
            "fmi2ExitInitializationMode": (st, [c]),
            "fmi2Terminate": (st, [c]),
            "fmi2Reset": (st, [c]),
            "fmi2GetReal": (st, [c, vr, C.c_size_t, C.POINTER(C.c_double)]),
            "fmi2GetInteger": (st, [c, vr, C.c_size_t, C.POINTER(C.c_int)]),
            "fmi2GetBoolean": (st, [c, vr, C.c_size_t, C.POINTER(C.c_int)]),
            "fmi2GetString": (st, [c, vr, C.c_size_t, C.POINTER(C.c_char_p)]),
            "fmi2SetReal": (st, [c, vr, C.c_size_t, C.POINTER(C.c_double)]),
            "fmi2SetInteger": (st, [c, vr, C.c_size_t, C.POINTER(C.c_int)]),
            "fmi2SetBoolean": (st, [c, vr, C.c_size_t, C.POINTER(C.c_int)]),
            "fmi2SetString": (st, [c, vr, C.c_size_t, C.POINTER(C.c_char_p)]),
            "fmi2GetFMUstate": (st, [c, C.POINTER(C.c_void_p)]),
            "fmi2SetFMUstate": (st, [c, C.c_void_p]),
            "fmi2FreeFMUstate": (st, [c, C.POINTER(C.c_void_p)]),
            "fmi2SerializedFMUstateSize": (st, [c, C.c_void_p, C.POINTER(C.c_size_t)]),
            "fmi2SerializeFMUstate": (st, [c, C.c_void_p, C.c_char_p, C.c_size_t]),
            "fmi2DeSerializeFMUstate": (st, [c, C.c_char_p, C.c_size_t, C.POINTER(C.c_void_p)]),
            "fmi2DoStep": (st, [c, C.c_double, C.c_double, C.c_int]),
            "fmi2CancelStep": (st, [c]),
            "fmi2GetStatus": (st, [c, C.c_int, C.POINTER(C.c_int)]),
            "fmi2GetRealStatus": (st, [c, C.c_int, C.POINTER(C.c_double)]),
            "fmi2GetIntegerStatus": (st, [c, C.c_int, C.POINTER(C.c_int)]),
            "fmi2GetBooleanStatus": (st, [c, C.c_int, C.POINTER(C.c_int)]),
            "fmi2GetStringStatus": (st, [c, C.c_int, C.POINTER(C.c_char_p)]),
            "fmi2GetDirectionalDerivative": (
                st,
                [c, vr, C.c_size_t, vr, C.c_size_t, C.POINTER(C.c_double), C.POINTER(C.c_double)],
            ),
            "fmi2SetRealInputDerivatives": (st, [c, vr, C.c_size_t, C.POINTER(C.c_int), C.POINTER(C.c_double)]),
            "fmi2GetRealOutputDerivatives": (st, [c, vr, C.c_size_t, C.POINTER(C.c_int), C.POINTER(C.c_double)]),
            # model exchange
            "fmi2EnterEventMode": (st, [c]),
            "fmi2NewDiscreteStates": (st, [c, C.POINTER(EventInfo)]),
            "fmi2EnterContinuousTimeMode": (st, [c]),
            "fmi2CompletedIntegratorStep": (st, [c, C.c_int, C.POINTER(C.c_int), C.POINTER(C.c_int)]),
            "fmi2SetTime": (st, [c, C.c_double]),
            "fmi2SetContinuousStates": (st, [c, C.POINTER(C.c_double), C.c_size_t]),
            "fmi2GetDerivatives": (st, [c, C.POINTER(C.c_double), C.c_size_t]),
            "fmi2GetEventIndicators": (st, [c, C.POINTER(C.c_double), C.c_size_t]),
            "fmi2GetContinuousStates": (st, [c, C.POINTER(C.c_double), C.c_size_t]),
            "fmi2GetNominalsOfContinuousStates": (st, [c, C.POINTER(C.c_double), C.c_size_t]),
        }
        for name, (res, args) in sig.items():
            f = getattr(L, name)
            f.restype = res
            f.argtypes = args

    def instance(
        self, name: str = "test", guid: str | None = None, logging_on: bool = False, fmu_type: int = CO_SIMULATION
    ) -> Instance:
        return Instance(self, name, guid or self.md.guid, logging_on, fmu_type)


class Instance:
    """One instance; `log` collects (status, category, message)."""

    def __init__(self, fmu: Fmu, name: str, guid: str, logging_on: bool, fmu_type: int = CO_SIMULATION):
        self.fmu = fmu
        self.L = fmu.lib
        self.log: list[tuple[int, str, str]] = []

        def logger(_env, _inst, status, category, fmt, text):
            self.log.append((status, (category or b"").decode(), (text or b"").decode()))

        self._cb = Callbacks(
            LOGGER(logger), ALLOC(lambda n, s: _libc.calloc(n, s)), FREE(lambda p: _libc.free(p)), None, None
        )
        self.c = self.L.fmi2Instantiate(
            name.encode(), fmu_type, guid.encode(), b"file:///tmp", C.byref(self._cb), 0, int(logging_on)
        )

    def free(self):
        if self.c:
            self.L.fmi2FreeInstance(self.c)
            self.c = None

    def messages(self) -> str:
        return " | ".join(m for _, _, m in self.log)

    def vr(self, name: str) -> int:
        return self.fmu.vars[name].valueReference

    # --- lifecycle ---
    def setup(self, start=0.0, stop=None):
        return self.L.fmi2SetupExperiment(self.c, 0, 0.0, start, int(stop is not None), stop or 0.0)

    def enter(self):
        return self.L.fmi2EnterInitializationMode(self.c)

    def exit(self):
        return self.L.fmi2ExitInitializationMode(self.c)

    def init(self, params: dict | None = None, stop=None) -> int:
        """setup + enter + set params + exit; returns the first non-OK status (or OK)."""
        for s in (self.setup(stop=stop), self.enter()):
            if s != OK:
                return s
        for k, v in (params or {}).items():
            s = self.set(k, v)
            if s != OK:
                return s
        return self.exit()

    def step(self, t, h):
        return self.L.fmi2DoStep(self.c, t, h, 1)

    # --- values ---
    def get_real(self, names):
        vrs = (C.c_uint * len(names))(*[self.vr(n) for n in names])
        out = (C.c_double * len(names))()
        s = self.L.fmi2GetReal(self.c, vrs, len(names), out)
        return s, list(out)

    def get_bool(self, names):
        vrs = (C.c_uint * len(names))(*[self.vr(n) for n in names])
        out = (C.c_int * len(names))()
        s = self.L.fmi2GetBoolean(self.c, vrs, len(names), out)
        return s, [bool(x) for x in out]

    def get(self, name):
        """Reads one variable with the getter of its declared type."""
        v = self.fmu.vars[name]
        vrs = (C.c_uint * 1)(v.valueReference)
        if v.type == "Real":
            out = (C.c_double * 1)()
            s = self.L.fmi2GetReal(self.c, vrs, 1, out)
        elif v.type in ("Integer", "Enumeration"):
            out = (C.c_int * 1)()
            s = self.L.fmi2GetInteger(self.c, vrs, 1, out)
        elif v.type == "Boolean":
            out = (C.c_int * 1)()
            s = self.L.fmi2GetBoolean(self.c, vrs, 1, out)
            return s, bool(out[0])
        else:
            out = (C.c_char_p * 1)()
            s = self.L.fmi2GetString(self.c, vrs, 1, out)
            return s, (out[0] or b"").decode()
        return s, out[0]

    def set(self, name, value):
        v = self.fmu.vars[name]
        vrs = (C.c_uint * 1)(v.valueReference)
        if v.type == "Real":
            return self.L.fmi2SetReal(self.c, vrs, 1, (C.c_double * 1)(float(value)))
        if v.type in ("Integer", "Enumeration"):
            if isinstance(value, str):
                value = self.fmu.enums[name][value]
            return self.L.fmi2SetInteger(self.c, vrs, 1, (C.c_int * 1)(int(value)))
        if v.type == "Boolean":
            return self.L.fmi2SetBoolean(self.c, vrs, 1, (C.c_int * 1)(int(bool(value))))
        return self.L.fmi2SetString(self.c, vrs, 1, (C.c_char_p * 1)(str(value).encode()))

    def set_reals(self, names, values):
        vrs = (C.c_uint * len(names))(*[self.vr(n) for n in names])
        return self.L.fmi2SetReal(self.c, vrs, len(names), (C.c_double * len(values))(*values))

    # --- FMU state ---
    def get_state(self, state=None):
        p = C.c_void_p(state)
        s = self.L.fmi2GetFMUstate(self.c, C.byref(p))
        return s, p.value

    def set_state(self, state):
        return self.L.fmi2SetFMUstate(self.c, state)

    def free_state(self, state):
        p = C.c_void_p(state)
        return self.L.fmi2FreeFMUstate(self.c, C.byref(p))

    def serialize(self, state) -> tuple[int, bytes]:
        size = C.c_size_t()
        s = self.L.fmi2SerializedFMUstateSize(self.c, state, C.byref(size))
        if s != OK:
            return s, b""
        buf = C.create_string_buffer(size.value)
        s = self.L.fmi2SerializeFMUstate(self.c, state, buf, size.value)
        return s, buf.raw

    def deserialize(self, data: bytes):
        p = C.c_void_p()
        s = self.L.fmi2DeSerializeFMUstate(self.c, data, len(data), C.byref(p))
        return s, p.value

    # --- model exchange ---
    def set_time(self, t):
        return self.L.fmi2SetTime(self.c, t)

    def _vector(self, fn, n):
        out = (C.c_double * n)()
        s = fn(self.c, out, n)
        return s, list(out)

    def states(self, n=12):
        return self._vector(self.L.fmi2GetContinuousStates, n)

    def derivatives(self, n=12):
        return self._vector(self.L.fmi2GetDerivatives, n)

    def indicators(self, n=12):
        return self._vector(self.L.fmi2GetEventIndicators, n)

    def nominals(self, n=12):
        return self._vector(self.L.fmi2GetNominalsOfContinuousStates, n)

    def set_states(self, x):
        return self.L.fmi2SetContinuousStates(self.c, (C.c_double * len(x))(*x), len(x))

    def enter_event_mode(self):
        return self.L.fmi2EnterEventMode(self.c)

    def new_discrete_states(self):
        info = EventInfo()
        s = self.L.fmi2NewDiscreteStates(self.c, C.byref(info))
        return s, info

    def enter_continuous_time_mode(self):
        return self.L.fmi2EnterContinuousTimeMode(self.c)

    def completed_step(self):
        enter, stop = C.c_int(), C.c_int()
        s = self.L.fmi2CompletedIntegratorStep(self.c, 1, C.byref(enter), C.byref(stop))
        return s, bool(enter.value), bool(stop.value)

    def event_iteration(self, max_iterations=100):
        """fmi2NewDiscreteStates until no further iteration is asked; returns (status, last
        event info, iterations)."""
        for k in range(1, max_iterations + 1):
            s, info = self.new_discrete_states()
            if s != OK or not info.newDiscreteStatesNeeded:
                return s, info, k
        raise AssertionError(f"the event iteration did not end in {max_iterations} iterations")

    def directional_derivative(self, unknowns, knowns, seed):
        u = (C.c_uint * len(unknowns))(*[self.vr(n) for n in unknowns])
        k = (C.c_uint * len(knowns))(*[self.vr(n) for n in knowns])
        out = (C.c_double * len(unknowns))()
        s = self.L.fmi2GetDirectionalDerivative(
            self.c, u, len(unknowns), k, len(knowns), (C.c_double * len(seed))(*seed), out
        )
        return s, list(out)
