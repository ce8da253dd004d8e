"""Memory: a thousand instantiate/free cycles of each FMU under valgrind."""

from __future__ import annotations

import pathlib

import pytest

Q = [f"q[{i}]" for i in range(1, 7)]
QD = [f"qd[{i}]" for i in range(1, 7)]
TAU = [f"tau[{i}]" for i in range(1, 7)]
DER_Q = [f"der(q[{i}])" for i in range(1, 7)]
DER_QD = [f"der(qd[{i}])" for i in range(1, 7)]


@pytest.mark.parametrize("which", ["plant_fmu", "controller_fmu"])
def test_thousand_instantiate_free_cycles_leak_nothing(request, which, tmp_path):
    """valgrind over 1000 cycles of instantiate, initialize, 3 steps, FMU state get /
    serialize / deserialize / set / free, terminate, a rejected wrong-GUID instantiation and
    free: no definite or indirect leak, no memory error."""
    import shutil
    import subprocess

    fmu = request.getfixturevalue(which)
    exe = tmp_path / "fmu_cycles"
    subprocess.run(
        [
            "gcc",
            "-O1",
            "-g",
            "-Wall",
            "-Werror",
            str(pathlib.Path(__file__).parents[1] / "support" / "fmu_cycles.c"),
            "-ldl",
            "-o",
            str(exe),
        ],
        check=True,
    )
    so = pathlib.Path(fmu.tmp.name, "binaries", "linux64", fmu.md.coSimulation.modelIdentifier + ".so")
    assert shutil.which("valgrind"), "valgrind is installed by .ci/setup"
    r = subprocess.run(
        [
            "valgrind",
            "--leak-check=full",
            "--errors-for-leak-kinds=definite,indirect",
            "--error-exitcode=9",
            str(exe),
            str(so),
            fmu.md.guid,
            "1000",
        ],
        capture_output=True,
        text=True,
        timeout=900,
    )
    assert r.returncode == 0, r.stdout + r.stderr[-3000:]
    assert "1000 cycles done" in r.stdout
    assert "definitely lost" not in r.stderr or "definitely lost: 0 bytes" in r.stderr
