"""The foreign controllers of the tests (examples/foreign/: PidDeg, PdGravity, and PidDeg3, PidDeg
in FMI 3.0): their wirings, how two runs' metrics are compared, a batch line for one run and
fmpy's own verdicts at an envelope's boundary."""

from __future__ import annotations

from pumaftc import paths
from pumaftc.campaign.data import METRIC_ARRAYS, METRIC_SCALARS
from pumaftc.masters import cosim, rust

WIRINGS = {
    "PidDeg": {
        "controller.theta[i]": {"from": "plant.q[i]", "convert": True},
        "controller.omega[i]": {"from": "plant.qd[i]", "convert": True},
        "controller.theta_ref[i]": {"from": "reference.q[i]", "convert": True},
        "controller.omega_ref[i]": {"from": "reference.qd[i]", "convert": True},
        "plant.tau[i]": "controller.u[i]",
    },
    "PdGravity": {
        "controller.joint_angle[i]": "plant.q[i]",
        "controller.joint_rate[i]": "plant.qd[i]",
        "controller.angle_ref[i]": "reference.q[i]",
        "controller.rate_ref[i]": "reference.qd[i]",
        "plant.tau[i]": "controller.torque[i]",
    },
}
WIRINGS["PidDeg3"] = WIRINGS["PidDeg"]  # the same names and units in FMI 3.0


def toml_wiring(table: dict) -> str:
    """A wiring table as the [wiring] section of a TOML file."""
    lines = ["[wiring]"]
    for k, v in table.items():
        if isinstance(v, dict):
            lines.append(f'"{k}" = {{ from = "{v["from"]}", convert = {str(v["convert"]).lower()} }}')
        else:
            lines.append(f'"{k}" = "{v}"')
    return "\n".join(lines) + "\n"


def metric_values(m: dict) -> dict:
    """A run's metrics as flat scalars (arrays per joint: max_e_1 …)."""
    out = {k: m[k] for k in METRIC_SCALARS if k in m}
    for k in METRIC_ARRAYS:
        out.update({f"{k}_{j}": v for j, v in enumerate(m[k], 1)})
    return out


def worst(a: dict, b: dict) -> float:
    """The largest difference between two runs' metrics (booleans and absent values equal)."""
    worst = 0.0
    for k, x in metric_values(a).items():
        y = metric_values(b)[k]
        if x is None or y is None:
            assert x is None and y is None, k
            continue
        if isinstance(x, bool):
            assert x == y, k
            continue
        worst = max(worst, abs(x - y))
    return worst


def batch_spec(name: str, plant: dict, controller: dict, bench: dict, t_end: float, criterion: dict) -> dict:
    """The `puma-cosim batch` line of one run at 1 ms (parameters as the FMUs read them)."""
    return {
        "id": name,
        "plant": [f"{k}={rust.text(v)}" for k, v in plant.items()],
        "controller": [f"{k}={rust.text(v)}" for k, v in controller.items()],
        "reference": [f"{k}={rust.text(v)}" for k, v in bench.items()],
        "t_end": t_end,
        "step": 1e-3,
        "criterion": criterion,
    }


def fmpy_boundary_verdicts(cell: dict, fmu, controller: dict, wired) -> list[bool]:
    """fmpy's own verdicts (the paper's criterion, fault window 1.5–2.5 s) of a lock-in on the
    cell's joint at its last tolerated and its critical amplitude: [True, False] when the
    campaign's boundary holds."""
    j = int(cell["plant.fault.joint"])
    verdicts = []
    for amplitude in (cell["last_tolerated"], cell["critical"]):
        r = cosim.simulate_wired(
            {"fault.kind": "constant", "fault.joint": j, "fault.amplitude": amplitude},
            controller,
            wired,
            controller_fmu=fmu,
        )
        verdicts.append(rust.bench_metrics_of(paths.COSIM, r, {}, {"joint": j, "t_off": 2.5}, {})["tolerated"])
    return verdicts
