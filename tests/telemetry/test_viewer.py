"""What a user sees in the native viewer: the headless viewer renders a paper run in the default
layout; the link meshes sit in roboticstoolbox's frames; without meshes a stick figure."""

from __future__ import annotations

import os
import subprocess

import numpy as np

from tests.support.build import ROOT
from tests.support.telemetry import (
    RERUN,
    Sidecar,
    read_entities,
    run,
    verify,
)


def test_the_headless_viewer_renders_a_paper_run(fmus, sidecar_bin, tmp_path):
    """What a user sees when opening a recording: the default layout, not a blank window."""
    from PIL import Image

    rrd = tmp_path / "paper.rrd"
    sc = Sidecar(sidecar_bin, rrd)
    try:
        run(sc.addr + "/paper-case-1", t_end=6.0)
        assert sc.wait() == 0
    finally:
        sc.kill()
    # A 6 s run at 1 ms stays small (logger/README.md, "Recording size").
    assert rrd.stat().st_size <= 5_000_000, rrd.stat().st_size
    png = tmp_path / "shot.png"
    # RUST_LOG=error: the viewer shows its info and warning log lines (software rasterizer,
    # gRPC port, loading) as notifications over the top right corner; errors still show.
    # --new: with anything Rerun on port 9876 already (a viewer, another screenshot), the
    # viewer would stream the file there and exit 0 without a screenshot.
    p = subprocess.run(
        [
            str(RERUN),
            "--headless",
            "--bind",
            "127.0.0.1",
            "--new",
            "--window-size",
            "1400x900",
            "--screenshot-to",
            str(png),
            str(rrd),
        ],
        capture_output=True,
        text=True,
        timeout=300,
        env={**os.environ, "RUST_LOG": "error"},
    )
    assert p.returncode == 0 and png.exists(), p.stderr[-2000:]
    img = Image.open(png).convert("RGB")
    assert img.width >= 1400 and img.height >= 900
    small = np.asarray(img.resize((700, 450)))
    colours = len(np.unique(small.reshape(-1, 3), axis=0))
    assert colours > 2000, f"only {colours} distinct colours: the picture looks blank"
    # The plot colours of the layout are there: actual (blue), desired (orange), fault (red).
    px = np.asarray(img).reshape(-1, 3).astype(int)
    for rgb in ([31, 119, 180], [255, 127, 14], [214, 39, 40]):
        near = np.abs(px - rgb).sum(axis=1) < 40
        assert near.sum() > 200, f"colour {rgb} hardly visible"
    # The arm is the PUMA 560's meshes (light grey under the viewer's light) in the 3D view,
    # the top left of the layout: measured, the meshes cover about 3 % of it, the stick
    # figure of a sidecar without meshes 0.07 %.
    h, w = img.height, img.width
    arm = np.asarray(img)[int(h * 0.05) : int(h * 0.48), : int(w * 0.27)].astype(int)
    r_, g_, b_ = arm[..., 0], arm[..., 1], arm[..., 2]
    mesh = (r_ > 120) & (abs(r_ - g_) < 40) & (abs(g_ - b_) < 45)
    assert mesh.mean() > 0.01, f"the arm covers {mesh.mean():.2%} of its view: no meshes?"
    if os.environ.get("PUMA_SCREENSHOT"):  # logger/doc/screenshot.png, at the logical size
        img.resize((1400, 900), Image.LANCZOS).save(os.environ["PUMA_SCREENSHOT"], optimize=True)


def read_transforms(path, entity: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The temporal Transform3D rows of an entity: (sim_time ns, translations, quaternions xyzw)."""
    import rerun as rr

    ts, ps, qs = [], [], []
    for c in rr.experimental.RrdReader(str(path)).stream().to_chunks():
        if c.entity_path.lstrip("/") != entity or c.is_static:
            continue
        rb = c.to_record_batch()
        if "Transform3D:translation" not in rb.schema.names:
            continue
        ts.append(rb.column("sim_time").cast("int64").to_numpy())
        ps += [x[0] for x in rb.column("Transform3D:translation").to_pylist()]
        qs += [x[0] for x in rb.column("Transform3D:quaternion").to_pylist()]
    return np.concatenate(ts), np.array(ps), np.array(qs)


def rotation(q) -> np.ndarray:
    """The rotation matrix of a unit quaternion (x, y, z, w), by hand."""
    x, y, z, w = q
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def test_the_link_meshes_sit_in_roboticstoolbox_frames_at_random_poses(sidecar_bin, tmp_path):
    """Each link mesh (rtb-data's, the ones rtb's DH Puma560 draws in its link frames) is
    placed at the DH frame rtb's fkine_all gives for that link, at random joint angles."""
    import roboticstoolbox as rtb

    rng = np.random.default_rng(7)
    poses = rng.uniform(-np.pi, np.pi, size=(25, 6))
    csv = tmp_path / "poses.csv"
    csv.write_text(
        "time,"
        + ",".join(f"q[{k}]" for k in range(1, 7))
        + "\n"
        + "".join(f"{0.02 * i!r}," + ",".join(map(repr, q.tolist())) + "\n" for i, q in enumerate(poses))
    )
    rrd = tmp_path / "poses.rrd"
    # (--arm-period below the rows' spacing: every row is a pose)
    p = subprocess.run(
        [str(sidecar_bin), "import", str(csv), "--model", "plant", "--arm-period", "0.01", "--save", str(rrd)],
        capture_output=True,
        text=True,
        cwd=ROOT,
    )
    assert p.returncode == 0, p.stderr
    assert "stick figure" not in p.stderr, p.stderr  # the meshes of the project's .venv were found
    verify(rrd)
    rows = read_entities(rrd)
    robot = rtb.models.DH.Puma560()
    frames = [robot.fkine_all(q) for q in poses]
    for j in range(1, 7):
        assert rows.get(f"arm/actual/link{j}", 0) == len(poses) + 1  # the static mesh + a frame per pose
        t, pos, quat = read_transforms(rrd, f"arm/actual/link{j}")
        np.testing.assert_array_equal(t, np.round(0.02 * np.arange(len(poses)) * 1e9).astype(np.int64))
        for i in range(len(poses)):
            want = frames[i][j]
            np.testing.assert_allclose(pos[i], want.t, atol=2e-7, err_msg=f"link {j}, pose {i}")
            np.testing.assert_allclose(rotation(quat[i]), want.R, atol=1e-6, err_msg=f"link {j}, pose {i}")


def test_without_meshes_the_arm_is_a_stick_figure_and_one_line_says_why(sidecar_bin, tmp_path):
    import shutil

    alone = tmp_path / "bin"
    alone.mkdir()
    exe = shutil.copy(sidecar_bin, alone / "puma-logger")  # far from any .venv
    csv = tmp_path / "q.csv"
    csv.write_text("time,q[1],q[2],q[3],q[4],q[5],q[6]\n0,0,0,0,0,0,0\n0.02,0.1,0.2,0.3,0.4,0.5,0.6\n")
    env = {k: v for k, v in os.environ.items() if k != "VIRTUAL_ENV"}
    p = subprocess.run(
        [exe, "import", str(csv), "--model", "plant", "--save", str(tmp_path / "s.rrd")],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        env=env,
    )
    assert p.returncode == 0, p.stderr
    info = [ln for ln in p.stderr.splitlines() if "stick figure" in ln]
    assert len(info) == 1 and "rtbdata/meshes/UNIMATE/puma560" in info[0] and "--meshes DIR" in info[0], p.stderr
    rows = read_entities(tmp_path / "s.rrd")
    assert rows.get("arm/actual/link3", 0) == 3  # the stick and two frames, no mesh
    bad = subprocess.run(
        [exe, "import", str(csv), "--model", "plant", "--meshes", str(tmp_path), "--save", str(tmp_path / "b.rrd")],
        capture_output=True,
        text=True,
        env=env,
    )
    assert bad.returncode != 0 and "--meshes" in bad.stderr and "link0.stl" in bad.stderr, bad.stderr
