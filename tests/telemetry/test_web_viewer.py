"""The browser view (logger/README.md, "Watching a run in a browser"): `rerun --serve-web` with the
sidecar connected to it, a closed loop through both FMUs streaming telemetry, and the page
opened in headless Chromium (Debian's `chromium`, driven by playwright; both installed by
`.ci/setup`). The page must load the live recording and render its plots.

The viewer is a WebAssembly canvas app: the test reads the recording's state from the page
itself (the viewer's `WebHandle`: active recording, timeline, time range) and checks the
pixels of a screenshot taken once the rendering has settled. Chromium renders with
SwiftShader (CPU), which is most of the test's wall time (≈ 20 s on the 2-core machine).
"""

from __future__ import annotations

import io
import os
import pathlib
import re
import shutil
import subprocess
import threading
import time

import numpy as np
import pytest
from PIL import Image

from pumaftc.masters.cosim import simulate
from tests.support.build import ROOT
from tests.support.telemetry import CONTROLLER, PLANT, Sidecar, free_port

T_END = 1.0
FAULT = {"fault.t_on": 0.4, "fault.t_off": 0.7}  # a fault window inside the short run
VIEWPORT = {"width": 1400, "height": 900}
CHROMIUM_ARGS = [
    "--no-sandbox",  # root in CI
    "--enable-unsafe-swiftshader",
    "--use-angle=swiftshader",  # WebGL on the CPU, no GPU or display
    # Offline and deterministic: the page asks for web fonts and the welcome screen's
    # examples on the internet; every host name but the loopback address fails at once.
    "--host-resolver-rules=MAP * ~NOTFOUND, EXCLUDE 127.0.0.1",
]

# Captures the viewer's WebHandle, which the page's own script keeps to itself: the script
# of wasm-bindgen (`re_viewer.js`) defines the global `wasm_bindgen`; its WebHandle class is
# replaced by a subclass that remembers the instance before the page constructs it.
CAPTURE_HANDLE = """(() => {
    const iv = setInterval(() => {
        if (typeof wasm_bindgen === 'undefined' || !wasm_bindgen.WebHandle) return;
        clearInterval(iv);
        const Base = wasm_bindgen.WebHandle;
        wasm_bindgen.WebHandle = class extends Base {
            constructor(options) { super(options); window.__puma_handle = this; }
        };
    }, 1);
})()"""

# The viewer's state as the page knows it; with `want`, null until that state is reached.
STATE = """(want) => {
    const h = window.__puma_handle;
    let s = {started: false};
    if (h) {
        if (h.has_panicked()) return {panic: h.panic_message()};
        s = {started: true, id: h.get_active_recording_id() ?? null};
        if (s.id) {
            s.timeline = h.get_active_timeline(s.id) ?? null;
            s.range = h.get_timeline_time_range(s.id, 'sim_time') ?? null;
            s.time = h.get_time_for_timeline(s.id, 'sim_time') ?? null;
        }
    }
    if (want === null) return s;
    if (want === 'started') return s.started ? s : null;
    return s.range && s.range.max >= want ? s : null;
}"""


def _browser_missing(why: str):
    msg = f"{why}: `bash .ci/setup` installs it (apt `chromium`, pip `playwright`)"
    if os.environ.get("CI") == "true":  # CI has run the setup: missing is a failure there
        pytest.fail(msg, pytrace=False)
    pytest.skip(msg)


@pytest.fixture
def chromium():
    """Headless Debian Chromium under playwright (no browser download: the system one)."""
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        _browser_missing("playwright is not installed in this Python")
    exe = shutil.which("chromium") or "/usr/bin/chromium"
    if not os.access(exe, os.X_OK):
        _browser_missing("no `chromium` on this machine")
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=exe, args=CHROMIUM_ARGS, timeout=60_000)
        try:
            yield browser
        finally:
            browser.close()


class WebViewer:
    """`rerun --serve-web` on loopback: the web viewer over HTTP (a free port, printed) and
    the gRPC proxy the sidecar connects to (port `grpc`), no file: a live viewer."""

    def __init__(self):
        import rerun_cli

        # The executable itself, not .venv/bin/rerun (a Python wrapper running it as a child).
        exe = pathlib.Path(rerun_cli.__file__).parent / "rerun"
        self.grpc = free_port()
        self.proc = subprocess.Popen(
            [str(exe), "--serve-web", "--bind", "127.0.0.1", "--web-viewer-port", "0", "--port", str(self.grpc)],
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
            env={**os.environ, "RUST_LOG": "info"},
        )
        self.lines: list[str] = []
        ready = threading.Event()

        def read():
            for line in self.proc.stdout:
                self.lines.append(re.sub(r"\x1b\[[0-9;]*m", "", line))
                if "Hosting a web-viewer at" in self.log and "Listening for gRPC connections" in self.log:
                    ready.set()
            ready.set()

        threading.Thread(target=read, daemon=True).start()
        if not (ready.wait(60) and self.proc.poll() is None):
            self.close()
            pytest.fail(f"`rerun --serve-web` did not start:\n{self.log}")
        m = re.search(r"Hosting a web-viewer at http://127\.0\.0\.1:(\d+)", self.log)
        assert m, self.log
        self.http = int(m.group(1))
        self.grpc_url = f"rerun+http://127.0.0.1:{self.grpc}/proxy"
        # The address logger/README.md documents: the page, told where the data is.
        self.page_url = f"http://127.0.0.1:{self.http}/?url=" + self.grpc_url.replace(":", "%3A").replace(
            "/", "%2F"
        ).replace("+", "%2B")

    @property
    def log(self) -> str:
        return "".join(self.lines[-40:])

    def close(self):
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()


class Page:
    """The viewer's page, with what is needed to fail clearly: the server's and the page's
    log, the page's state, a screenshot of the moment."""

    def __init__(self, browser, viewer: WebViewer, tmp_path):
        self.viewer, self.tmp_path = viewer, tmp_path
        self.page = browser.new_page(viewport=VIEWPORT)
        self.errors: list[str] = []
        self.crashed = False
        self.page.on("console", lambda m: m.type == "error" and self.errors.append(m.text[:300]))
        self.page.on("pageerror", lambda e: self.errors.append(f"page error: {e}"))
        self.page.on("crash", lambda _: setattr(self, "crashed", True))
        self.page.add_init_script(CAPTURE_HANDLE)
        self.page.goto(viewer.page_url, timeout=60_000)

    def fail(self, what: str):
        try:
            state = self.page.wait_for_function(STATE, arg=None, timeout=5_000).json_value()
            self.page.screenshot(path=self.tmp_path / "failed.png", timeout=20_000)
            shot = f"screenshot: {self.tmp_path / 'failed.png'}"
        except Exception as e:  # noqa: BLE001 - the page itself may be what failed
            state, shot = f"unknown ({e.__class__.__name__})", "no screenshot"
        # Without the blocked internet hosts (fonts, the welcome screen's examples), once each.
        seen = [e for e in self.errors if "ERR_NAME_NOT_RESOLVED" not in e]
        errors = "\n".join(f"{seen.count(e)}× {e}" for e in dict.fromkeys(seen)) or "none"
        pytest.fail(
            f"{what}\npage state: {state}\n{shot}\npage errors:\n{errors}\nrerun --serve-web:\n{self.viewer.log}",
            pytrace=False,
        )

    def alive(self) -> str | None:
        if self.viewer.proc.poll() is not None:
            return f"`rerun --serve-web` exited with status {self.viewer.proc.returncode}"
        if self.crashed:
            return "the page crashed"
        return None

    def wait_state(self, want, what: str, timeout: float) -> dict:
        """Polls the page until STATE(want) holds; fails at once if the server or the page goes."""
        from playwright.sync_api import TimeoutError as PlaywrightTimeout

        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if gone := self.alive():
                self.fail(f"{gone} while waiting for {what}")
            try:
                s = self.page.wait_for_function(STATE, arg=want, polling=250, timeout=2_000).json_value()
            except PlaywrightTimeout:
                continue
            if "panic" in s:
                self.fail(f"the viewer panicked while waiting for {what}: {s['panic']}")
            return s
        self.fail(f"no {what} after {timeout:.0f} s")

    def shot(self):
        return Image.open(io.BytesIO(self.page.screenshot(timeout=30_000))).convert("RGB")

    def settled_screenshot(self, timeout: float):
        """Screenshots until two in a row agree (the viewer has drawn everything it received:
        while it ingests, every frame differs); the last one, as an RGB image."""
        deadline = time.monotonic() + timeout
        prev = None
        while time.monotonic() < deadline:
            if gone := self.alive():
                self.fail(f"{gone} while waiting for the rendering to settle")
            img = self.shot()
            now = np.asarray(img).astype(np.int16)
            # A few pixels of tolerance (a caret, say); ingesting changes thousands.
            if prev is not None and prev.shape == now.shape and (np.abs(now - prev).sum(axis=2) > 0).sum() <= 20:
                return img
            prev = now
        self.fail(f"the rendering did not settle within {timeout:.0f} s")


# The first colours of the palette the layout draws its series in (matplotlib's tab10).
PALETTE = {"blue": 205, "orange": 28, "green": 120, "red": 359}  # hue in degrees


def curves(img) -> dict[str, tuple[int, int]]:
    """Per palette colour: its pixels (by hue and saturation: antialiased lines keep their
    hue) and the image columns they cover. A drawn curve spans hundreds of columns; the
    empty layout has a few dozen (legend dots, the pole plane's axes and outline)."""
    hsv = np.asarray(img.convert("HSV")).astype(float)
    h, s, v = hsv[..., 0] * 360 / 255, hsv[..., 1] / 255, hsv[..., 2] / 255
    strong = (s > 0.35) & (v > 0.35)
    out = {}
    for name, hue in PALETTE.items():
        m = strong & (np.abs((h - hue + 180) % 360 - 180) < 10)
        out[name] = (int(m.sum()), int(m.any(axis=0).sum()))
    return out


def drawn(img) -> list[str]:
    """The palette colours drawn as curves: over 1000 pixels and 300 columns each."""
    return [k for k, (pixels, columns) in curves(img).items() if pixels > 1000 and columns > 300]


def test_the_browser_view_shows_a_live_run(fmus, logger_bin, chromium, tmp_path):
    started = time.monotonic()
    viewer = WebViewer()
    sc = None
    try:
        page = Page(chromium, viewer, tmp_path)
        # The viewer runs in the page and has no recording yet: what follows arrives live.
        before = page.wait_state("started", "the viewer starting in the page", timeout=90)
        assert before["id"] is None, before
        phases = {"page started": time.monotonic()}
        empty = page.shot()  # the welcome screen
        empty.save(tmp_path / "before-the-run.png")
        sc = Sidecar(logger_bin, None, "--connect", viewer.grpc_url)
        p, c = {**PLANT, **FAULT}, dict(CONTROLLER)
        p["telemetry"] = c["telemetry"] = sc.addr + "/browser"
        r = simulate(p, c, t_end=T_END)
        assert r.status == "ok"
        assert sc.wait() == 0, sc.stderr
        phases["run"] = time.monotonic()
        n = len(r.time)
        assert (
            f"2 producers, {2 * n} frames, 0 connections with errors; recorded to viewer {viewer.grpc_url}" in sc.stderr
        ), sc.stderr
        t_end_ns = int(round(T_END * 1e9))
        page.wait_state(t_end_ns, f"recording reaching sim_time {T_END} s in the page", timeout=120)
        phases["recording in the page"] = time.monotonic()
        img = page.settled_screenshot(timeout=90)
        phases["drawn"] = time.monotonic()
        # The page's own account, after everything was drawn: one recording, on the run's
        # timeline, all of it, the view following the latest time.
        s = page.wait_state(None, "the page's state", timeout=30)
        assert s["timeline"] == "sim_time", s
        assert s["range"] == {"min": 0, "max": t_end_ns}, s
        assert s["time"] == t_end_ns, s
    finally:
        if sc is not None:
            sc.kill()
        viewer.close()
    png = tmp_path / "web-viewer.png"
    img.save(png)
    (ROOT / "out").mkdir(exist_ok=True)
    shutil.copyfile(png, ROOT / "out" / "web-viewer.png")  # to look at after a run (out/ is not committed)
    if os.environ.get("PUMA_WEB_SCREENSHOT"):  # logger/doc/web-viewer.png
        img.save(os.environ["PUMA_WEB_SCREENSHOT"], optimize=True)
    print("browser view: " + ", ".join(f"{k} {t - started:.1f} s" for k, t in phases.items()) + f"; screenshot {png}")

    # Not the loading page ("Loading Application Bundle…", a few hundred colours) …
    assert img.size == (VIEWPORT["width"], VIEWPORT["height"]), img.size
    small = np.asarray(img.resize((700, 450)))
    colours = len(np.unique(small.reshape(-1, 3), axis=0))
    assert colours > 2000, f"only {colours} distinct colours: the page looks blank or still loading ({png})"
    # … and curves in the layout's colours, which the same page without the run has none of.
    assert len(drawn(empty)) < 3, f"the check finds curves in the page before the run: {curves(empty)}"
    assert len(drawn(img)) >= 3, f"the plots show no curves: {curves(img)} (pixels, columns) per colour ({png})"
