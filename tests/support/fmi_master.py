"""Drives tests/support/fmi_master.c, our C master of FMI 2.0 and FMI 3.0, on linux64 (gcc) or
win64 (mingw-w64, under wine64).

The master knows no FMU: a `Script` names the libraries, GUIDs and value references, all read
here from each archive's modelDescription.xml (fmpy's reader), and the master's output is
parsed into an `Output` (statuses, logger messages, rows of values).

    master = Master.build("win64", workdir, wine)
    plant = Unpacked(PLANT_FMU, workdir / "plant")
    s = Script(master.platform).instantiate("plant", plant).init("plant", 1.0, {"payload": 4.0})
    s.add("exit", "plant").record("plant", ["q[1]", "q[2]"]).add("run", 0, 1000, 1e-3, "plant")
    out = master.run(s, workdir / "fall.txt")   # out.runs[0]: rows (t, q[1], q[2])
"""

from __future__ import annotations

import os
import pathlib
import shutil
import subprocess
import zipfile
from dataclasses import dataclass, field

import numpy as np
from fmpy import read_model_description

from pumaftc.masters.cosim import FmuHandle, choices

HERE = pathlib.Path(__file__).resolve().parent
SOURCE = HERE / "fmi_master.c"
PRNG_SHIM = HERE / "win64" / "bcryptprimitives.c"
MINGW_CC = "x86_64-w64-mingw32-gcc"
CFLAGS = ["-std=c11", "-O2", "-Wall", "-Wextra", "-Werror"]
EXTENSION = {"linux64": ".so", "win64": ".dll"}
# The FMI 3.0 archives' binary folders (platform tuples) of the two platforms.
FMI3_FOLDER = {"linux64": "x86_64-linux", "win64": "x86_64-windows"}


class Unpacked:
    """An FMU archive extracted into `directory`, with its variables by name."""

    def __init__(self, fmu: pathlib.Path, directory: pathlib.Path):
        self.path = pathlib.Path(fmu)
        self.dir = pathlib.Path(directory)
        with zipfile.ZipFile(self.path) as z:
            z.extractall(self.dir)
        self.md = read_model_description(str(self.path))
        self.ident = self.md.coSimulation.modelIdentifier
        self.handle = FmuHandle(self.path, self.ident)  # for its name expansion (arrays, enums)
        self.handle.variables = {v.name: v for v in self.md.modelVariables}
        self.handle.enums = {v.name: choices(v) for v in self.md.modelVariables if choices(v)}

    def library(self, platform: str) -> pathlib.Path:
        return self.dir / "binaries" / platform / (self.ident + EXTENSION[platform])

    def vr(self, name: str) -> int:
        return self.handle.variables[name].valueReference

    def vrs(self, names) -> list[int]:
        return [self.vr(n) for n in names]

    def outputs(self, type_: str = "Real") -> list[str]:
        return [v.name for v in self.md.modelVariables if v.causality == "output" and v.type == type_]

    def assignments(self, params: dict) -> list[tuple[str, str, int, object]]:
        """NAME=VALUE items (arrays, enumeration items by name) → (command, name, vr, value)."""
        out = []
        for name, value in params.items():
            for scalar, v in self.handle.expand(name, value):
                var = self.handle.variables[scalar]
                if var.type == "Real":
                    out.append(("setr", scalar, var.valueReference, repr(float(v))))
                elif var.type in ("Integer", "Enumeration"):
                    if isinstance(v, str):
                        v = self.handle.enums[scalar][v]
                    out.append(("seti", scalar, var.valueReference, int(v)))
                elif var.type == "Boolean":
                    out.append(("setb", scalar, var.valueReference, int(bool(v))))
                else:
                    raise ValueError(f"{scalar}: the C master sets no {var.type} variables")
        return out


class Unpacked3:
    """An FMI 3.0 archive extracted into `directory`: its variables by name (an array is one
    variable of several values)."""

    def __init__(self, fmu: pathlib.Path, directory: pathlib.Path):
        self.path = pathlib.Path(fmu)
        self.dir = pathlib.Path(directory)
        with zipfile.ZipFile(self.path) as z:
            z.extractall(self.dir)
        self.md = read_model_description(str(self.path))
        self.ident = self.md.coSimulation.modelIdentifier
        self.variables = {v.name: v for v in self.md.modelVariables}

    def library(self, platform: str) -> pathlib.Path:
        return self.dir / "binaries" / FMI3_FOLDER[platform] / (self.ident + EXTENSION[platform])

    def vr(self, name: str) -> int:
        return self.variables[name].valueReference

    def size(self, name: str) -> int:
        v = self.variables[name]
        return int(np.prod([int(d.start) for d in v.dimensions])) if v.dimensions else 1

    def items(self, name: str) -> dict:
        t = next(t for t in self.md.typeDefinitions if t.name == self.variables[name].declaredType.name)
        return {i.name: int(i.value) for i in t.items}

    def assignments(self, params: dict) -> list[tuple[str, int, list]]:
        """NAME=VALUE items (`Kp[3]` changes one element of the array's start values,
        Enumerations by item name) → (type, vr, values) of set3."""
        out = []
        for name, value in params.items():
            element = None
            if name not in self.variables and name.endswith("]"):
                name, element = name[:-1].split("[")
            v = self.variables[name]
            n = self.size(name)
            if element is not None:
                values = [float(x) for x in str(v.start).split()] * (n if len(str(v.start).split()) == 1 else 1)
                values[int(element) - 1] = value
            else:
                values = list(value) if isinstance(value, (list, tuple)) else [value] * n
            if v.type == "Enumeration":
                out.append(
                    ("i64", v.valueReference, [self.items(name)[x] if isinstance(x, str) else int(x) for x in values])
                )
            elif v.type == "Int32":
                out.append(("i32", v.valueReference, [int(x) for x in values]))
            elif v.type == "Boolean":
                out.append(("bool", v.valueReference, [int(bool(x)) for x in values]))
            elif v.type == "Float64":
                out.append(("f64", v.valueReference, [repr(float(x)) for x in values]))
            else:
                raise ValueError(f"{name}: the C master sets no {v.type} variables")
        return out


def native_path(path: pathlib.Path, platform: str) -> str:
    # wine maps the Unix root to drive Z:
    return "Z:" + str(path).replace("/", "\\") if platform == "win64" else str(path)


def resources_uri(directory: pathlib.Path, platform: str) -> str:
    """The resourceLocation fmpy passes: the file URI of the unpacked resources folder."""
    uri = pathlib.Path(directory, "resources").as_uri()
    return uri.replace("file://", "file:///Z:", 1) if platform == "win64" else uri


@dataclass
class Script:
    """The lines of one master script (see tests/support/fmi_master.c for the commands)."""

    platform: str
    lines: list = field(default_factory=list)
    fmus: dict = field(default_factory=dict)
    columns: list = field(default_factory=list)

    def add(self, *tokens) -> Script:
        self.lines.append(" ".join(str(t) for t in tokens))
        return self

    def instantiate(self, name: str, fmu: Unpacked, logging: bool = False, guid: str | None = None) -> Script:
        self.fmus[name] = fmu
        lib = native_path(fmu.library(self.platform), self.platform)
        uri = resources_uri(fmu.dir, self.platform)
        return self.add("instantiate", name, guid or fmu.md.guid, int(logging), uri, lib)

    def init(self, name: str, stop: float, params: dict | None = None) -> Script:
        """fmpy's sequence up to the parameters: setup, enter, the assignments."""
        self.add("setup", name, 0.0, repr(float(stop)))
        self.add("enter", name)
        return self.set(name, params or {})

    def set(self, name: str, params: dict) -> Script:
        for cmd, _, vr, value in self.fmus[name].assignments(params):
            self.add(cmd, name, vr, value)
        return self

    def connect(self, src: str, dst: str, out_names, in_names) -> Script:
        a, b = self.fmus[src].vrs(out_names), self.fmus[dst].vrs(in_names)
        return self.add("connect", src, dst, ",".join(map(str, a)), ",".join(map(str, b)))

    def record(self, name: str, names) -> Script:
        self.columns += [f"{name}.{n}" for n in names]
        return self.add("record", name, ",".join(map(str, self.fmus[name].vrs(names))))

    def clear(self) -> Script:
        """Forgets the connections and the columns (before wiring other instances)."""
        self.columns = []
        return self.add("clear")

    # --- FMI 3.0 instances (Unpacked3) ---
    def instantiate3(
        self,
        name: str,
        fmu: Unpacked3,
        logging: bool = False,
        event_mode: bool = False,
        early_return: bool = False,
        token: str | None = None,
        resources: str | None = "default",
    ) -> Script:
        self.fmus[name] = fmu
        lib = native_path(fmu.library(self.platform), self.platform)
        if resources == "default":
            resources = native_path(fmu.dir / "resources", self.platform) + ("\\" if self.platform == "win64" else "/")
        return self.add(
            "instantiate3",
            name,
            token or fmu.md.guid,
            int(logging),
            int(event_mode),
            int(early_return),
            resources or "-",
            lib,
        )

    def init3(self, name: str, stop: float, params: dict | None = None) -> Script:
        """fmi3EnterInitializationMode (start 0, `stop`) and the assignments."""
        self.add("setup", name, 0.0, repr(float(stop)))
        self.add("enter", name)
        return self.set3(name, params or {})

    def set3(self, name: str, params: dict) -> Script:
        for type_, vr, values in self.fmus[name].assignments(params):
            self.add("set3", type_, name, vr, *values)
        return self

    def connect3(self, src: str, dst: str, out_names, in_names) -> Script:
        a, b = self.fmus[src], self.fmus[dst]
        n = sum(a.size(x) for x in out_names)
        assert n == sum(b.size(x) for x in in_names)
        return self.add(
            "connect3", src, dst, n, ",".join(str(a.vr(x)) for x in out_names), ",".join(str(b.vr(x)) for x in in_names)
        )

    def record3(self, name: str, names) -> Script:
        f = self.fmus[name]
        for x in names:
            n = f.size(x)
            self.columns += (
                [f"{name}.{x}[{i}]" for i in range(1, n + 1)] if f.variables[x].dimensions else [f"{name}.{x}"]
            )
        return self.add("record3", name, sum(f.size(x) for x in names), ",".join(str(f.vr(x)) for x in names))

    def text(self) -> str:
        return "\n".join(self.lines) + "\n"


@dataclass
class Output:
    """What the master printed."""

    text: str
    columns: list
    statuses: list = field(default_factory=list)  # (call, name, code)
    logs: list = field(default_factory=list)  # (instance, status, category, message)
    runs: list = field(default_factory=list)  # one (rows × 1 + columns) array per `run`
    gets: list = field(default_factory=list)  # (name, [values])
    info: list = field(default_factory=list)
    steps: list = field(default_factory=list)  # FMI 3.0: (name, eventHandlingNeeded, earlyReturn, lastSuccessfulTime)
    updates: list = field(default_factory=list)  # FMI 3.0: (name, nextEventTime or None)

    @classmethod
    def parse(cls, text: str, columns: list) -> Output:
        out = cls(text, columns)
        rows = []
        for line in text.splitlines():
            kind, _, rest = line.partition(" ")
            if kind == "row":
                rows.append([float(x) for x in rest.split()])
            elif kind == "run":
                out.runs.append(np.array(rows))
                rows = []
            elif kind == "status":
                call, name, code = rest.split()
                out.statuses.append((call, name, int(code)))
            elif kind == "log":
                inst, status, cat, msg = (rest.split(" ", 3) + [""])[:4]
                out.logs.append((inst, int(status), cat, msg))
            elif kind == "get":
                name, *values = rest.split()
                out.gets.append((name, [float(v) for v in values]))
            elif kind in ("info", "serialized"):
                out.info.append(line)
            elif kind == "dostep":
                name, event, early, last = rest.split()
                out.steps.append((name, event == "1", early == "1", float(last)))
            elif kind == "update":
                name, t = rest.split()
                out.updates.append((name, None if t == "none" else float(t)))
            else:
                raise ValueError(f"unexpected master output: {line!r}")
        if rows:  # a run stopped by a failed call
            out.runs.append(np.array(rows))
        return out

    def column(self, run: int, name: str) -> np.ndarray:
        return self.runs[run][:, 1 + self.columns.index(name)]

    def failures(self) -> list:
        return [s for s in self.statuses if s[2] != 0]

    def messages(self, name: str | None = None) -> str:
        return " | ".join(m for i, _, _, m in self.logs if name is None or i == name)


class Wine:
    """A throwaway wine64 prefix with one wineserver of its own for the whole session.

    The server is started persistent and in the foreground (its pid is ours, close() ends it)
    with its output to /dev/null: a server started by a wine process would inherit that
    process's pipes and linger after it (some seconds per run)."""

    def __init__(self, binary: str, prefix: pathlib.Path):
        self.binary = binary
        self.env = dict(
            os.environ,
            WINEPREFIX=str(prefix),
            WINEDEBUG="-all",
            WINEDLLOVERRIDES="mscoree,mshtml=;winemenubuilder.exe=d",
        )  # no Mono, Gecko, menu entries
        server = pathlib.Path(binary).with_name("wineserver")
        self.server_binary = str(server) if server.exists() else (shutil.which("wineserver") or "wineserver")
        quiet = {
            "env": self.env,
            "stdin": subprocess.DEVNULL,
            "stdout": subprocess.DEVNULL,
            "stderr": subprocess.DEVNULL,
        }
        self.server = subprocess.Popen([self.server_binary, "--foreground", "--persistent"], **quiet)
        try:
            subprocess.run([binary, "wineboot", "--init"], check=True, timeout=300, **quiet)
        except BaseException:
            self.close()
            raise

    def close(self) -> None:
        subprocess.run(
            [self.server_binary, "--kill"],
            env=self.env,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            timeout=60,
        )
        try:
            self.server.wait(timeout=30)
        except subprocess.TimeoutExpired:
            self.server.kill()
            self.server.wait()


def find_wine() -> str | None:
    for candidate in ("wine64", "/usr/lib/wine/wine64"):
        path = shutil.which(candidate)
        if path:
            return path
    return None


@dataclass
class Master:
    """tests/support/fmi_master.c compiled for one platform."""

    platform: str
    exe: pathlib.Path
    wine: Wine | None = None

    @classmethod
    def build(cls, platform: str, directory: pathlib.Path, wine: Wine | None = None) -> Master:
        directory.mkdir(parents=True, exist_ok=True)
        if platform == "linux64":
            exe = directory / "fmi_master"
            subprocess.run(["gcc", *CFLAGS, str(SOURCE), "-ldl", "-o", str(exe)], check=True)
        else:
            exe = directory / "fmi_master.exe"
            subprocess.run([MINGW_CC, *CFLAGS, str(SOURCE), "-o", str(exe)], check=True)
            # Wine 8 has no bcryptprimitives.dll (Rust's std imports ProcessPrng from it); the
            # loader finds this stand-in in the application's directory.
            subprocess.run(
                [
                    MINGW_CC,
                    "-shared",
                    *CFLAGS,
                    str(PRNG_SHIM),
                    "-ladvapi32",
                    "-o",
                    str(directory / "bcryptprimitives.dll"),
                ],
                check=True,
            )
        return cls(platform, exe, wine)

    def run(self, script: Script, path: pathlib.Path, timeout: float = 300) -> Output:
        assert script.platform == self.platform
        path.write_text(script.text())
        if self.platform == "win64":
            cmd, env = [self.wine.binary, str(self.exe), native_path(path, "win64")], self.wine.env
        else:
            cmd, env = [str(self.exe), str(path)], None
        # Files, not pipes: a helper process of wine holding a pipe open would delay the EOF.
        out, err = path.with_suffix(".out"), path.with_suffix(".err")
        with open(out, "w") as o, open(err, "w") as e:
            code = subprocess.run(
                cmd, env=env, stdin=subprocess.DEVNULL, stdout=o, stderr=e, timeout=timeout
            ).returncode
        assert code == 0, f"{self.platform} master exited {code}: {err.read_text()[-2000:]}"
        return Output.parse(out.read_text(), list(script.columns))
