"""The shared prefix: runs whose inputs agree up to their fault's onset are the same run up to
there, so `puma-cosim batch` runs that stretch once per key and starts every run of the key
from a copy of its state (fmi2GetFMUstate / fmi2SetFMUstate on the FMU archives, a copy of
the models in the native loop; the formats are in fmu/cosim/src/prefix.rs). The first batch
that computes a prefix returns it serialized (fmi2SerializeFMUstate); the campaign keeps it
and ships it with later batches of that key (the bisection's waves), so a cell's prefix runs
once per campaign.

The key is derived from what the variables mean: `AFTER_ONSET` lists the plant parameters
that act only from `fault.t_on` on (each with the reason), and only those are left out of
it. Everything else — `fault.t_on` itself, the payload, every controller parameter (gains,
design, trajectory), the time grid, the criterion, the backend and the builds — is in the
key. Each run then sets its own values of `AFTER_ONSET` after the copy (they are tunable in
PumaPlant.fmu for that reason: the test checks both the XML and that the runs agree bit for
bit with runs made whole).
"""

from __future__ import annotations

import base64
import hashlib
import json
import struct

from . import task as tasks

# The plant parameters that act only from the fault's onset on: the fault is zero before
# fault.t_on whatever they are (puma::fault::Fault::apply_when is the identity outside the
# window [t_on, t_off]), no other part of the model reads them, and the metrics read only
# the window's end t_off, for points at or after it (puma::metrics::Accumulator::push).
AFTER_ONSET = {
    "fault.kind": "the fault's shape: what acts inside the window (none: nothing at all)",
    "fault.mode": "add to or replace the actuator's torque: inside the window only",
    "fault.joint": "which actuator the fault acts on, inside the window only",
    "fault.amplitude": "the fault's size, inside the window only",
    "fault.t_off": "the window's end, never before t_on; the metrics use it after itself",
    "fault.omega": "the sine fault's frequency, inside the window only",
    "fault.decay": "the exponential fault's rate, inside the window only",
}
# The onset itself decides where the prefix ends: in the key.
ONSET = "fault.t_on"


def _start(parameters: dict, name: str):
    return parameters["plant"][name].start


def t_on(run: tasks.Run, parameters: dict) -> float:
    """The run's fault onset (its value, or the FMU's start value)."""
    return float(run.plant.get(ONSET, _start(parameters, ONSET)))


def key(run: tasks.Run, builds: str, parameters: dict) -> str:
    """The prefix key: SHA-256 of every input of the run except `AFTER_ONSET`, with the
    onset resolved (so a default onset and the same onset given explicitly share)."""
    inputs = run.inputs()
    inputs["plant"] = {k: v for k, v in inputs["plant"].items() if k not in AFTER_ONSET}
    inputs["plant"][ONSET] = t_on(run, parameters)
    text = json.dumps(inputs, sort_keys=True, separators=(",", ":")) + "|" + builds
    return hashlib.sha256(text.encode()).hexdigest()


def tune(run: tasks.Run, parameters: dict) -> list[str]:
    """`NAME=VALUE` for every parameter of `AFTER_ONSET`: the run's value or the start value
    (the copy carries the values of the run that computed the prefix)."""
    out = []
    for name in sorted(AFTER_ONSET):
        v = run.plant.get(name, _start(parameters, name))
        out.append(f"{name}={tasks.fmu_value(v)}")
    return out


def plan(run: tasks.Run, builds: str, parameters: dict) -> dict:
    """The `prefix` of the run's batch line (without the state, which the engine adds)."""
    return {"key": key(run, builds, parameters), "t_on": t_on(run, parameters), "tune": tune(run, parameters)}


def decode_state(text: str) -> dict:
    """A serialized prefix (the `prefix_state` of a batch result) as its parts: the point k
    it ends at, the plant's and the controller's fmi2SerializeFMUstate bytes (the meter's
    sums and the residual it holds follow; Python does not need them)."""
    b = base64.b64decode(text)
    (k,) = struct.unpack_from("<Q", b, 0)
    (n,) = struct.unpack_from("<Q", b, 8)
    plant = b[16 : 16 + n]
    (m,) = struct.unpack_from("<Q", b, 16 + n)
    controller = b[24 + n : 24 + n + m]
    return {"k": k, "plant": plant, "controller": controller}


_CAN_SHARE: dict = {}


def can_share(fmu) -> bool:
    """Whether a (foreign) controller archive can share a prefix: it is an FMI 2.0 FMU whose
    co-simulation declares canGetAndSetFMUstate and canSerializeFMUstate (the prefix is kept
    with the first and shipped between batches with the second). An FMI 3.0 controller never
    does, whatever it declares: the Rust master's `fmi` crate (0.8) has no FMI 3.0 FMU-state
    calls, so its runs run whole (`puma-cosim batch` would also run them whole, saying so in
    each result's `prefix_note`). Read once per archive."""
    key = str(fmu)
    if key not in _CAN_SHARE:
        import fmpy

        md = fmpy.read_model_description(key)
        cs = md.coSimulation
        _CAN_SHARE[key] = bool(
            md.fmiVersion.startswith("2.") and cs and cs.canGetAndSetFMUstate and cs.canSerializeFMUstate
        )
    return _CAN_SHARE[key]
