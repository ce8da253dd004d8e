"""The paper's run, fault case 1 (a constant 40 N·m on joint 2 from 1.5 s to 2.5 s) under the
tuned PID, through fmpy and through the Rust master, measured by the same run metrics:

    .venv/bin/python examples/paper_run.py [--mode pid|pole_placement|hybrid]
"""

import argparse

from pumaftc import paths
from pumaftc.masters import cosim, rust

ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
ap.add_argument("--mode", default="pid", choices=["pid", "pole_placement", "hybrid"])
args = ap.parse_args()

plant = {"fault.kind": "constant", "fault.joint": 2, "fault.amplitude": 40.0}
controller = {"mode": args.mode, "preset": "tuned"}
fault = {"joint": 2, "t_off": 2.5}  # the window the recovery is measured after

run = cosim.simulate(plant, controller, t_end=6.0, step=1e-3)  # fmpy, both FMUs connected
by_fmpy = rust.metrics_of(paths.COSIM, run, fault)
spec = {
    "id": "paper",
    "plant": [f"{k}={v}" for k, v in plant.items()],
    "controller": [f"{k}={v}" for k, v in controller.items()],
    "t_end": 6.0,
    "step": 1e-3,
    "criterion": {},
}
(by_rust,) = rust.run_batch(paths.COSIM, [spec], plant=paths.PLANT_FMU, controller=paths.CONTROLLER_FMU)

for name, m in (("fmpy", by_fmpy), ("Rust master", by_rust["metrics"])):
    print(
        f"{name:>11}: worst |e| {m['worst_error']:.4f} rad, recovered {m['recovery_time']} s after the fault, "
        f"verdict {m['verdict']}"
    )
