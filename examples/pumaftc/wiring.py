"""How a controller FMU from any tool is connected to the plant and the bench: the `[wiring]`
table of a campaign or scenario file, checked against both model descriptions before any run.

    [campaign]
    controller = "../../out/foreign/PidDeg.fmu"      # relative to the file; default PumaController

    [wiring]                                          # input = source, one line per input
    "controller.theta[i]" = { from = "plant.q[i]", convert = true }      # rad -> deg, declared
    "controller.omega[i]" = { from = "plant.qd[i]", convert = true }
    "controller.theta_ref[i]" = { from = "reference.q[i]", convert = true }
    "controller.omega_ref[i]" = { from = "reference.qd[i]", convert = true }
    "plant.tau[i]" = "controller.u[i]"

Each key is an input: of the controller (its source a plant output or the bench's reference
`reference.q[i]` (rad), `reference.qd[i]` (rad/s), `reference.qdd[i]` (rad/s2)) or of the
plant (`tau[i]`, its source a controller output). `[i]` in a key and its source stands for
joints 1 … 6. Units come from the two modelDescription.xml files: different units are an
error naming both variables and their units, unless the line declares `convert = true`; then
the factor and offset come from the units' `BaseUnit` definitions (the same base units are
required: deg <-> rad yes, deg <-> N.m never). Every Real input of the controller and the
plant's tau[1..6] must be connected.

Or from an SSP file's connections (SSP 1.0; `from_ssp`):

    wiring = "system.ssp"        # or "system.ssd"; or { ssp = "…", plant = "Arm", controller = "Ctl" }

The <Connection>s between the plant's and the controller's components are the lines: the
components are those the file declares, else the ones whose `source` is the plant's (the
controller's) archive, else the ones named "plant" and "controller". The bench's reference
comes from the system's own connectors (a Connection without startElement) named
reference.q[i], reference.qd[i], reference.qdd[i]. Different units are converted (SSP's
implicit unit conversion; the same base units required) unless the Connection says
suppressUnitConversion="true"; an <ssc:LinearTransformation factor offset> is the conversion.
The checks and the errors are those of the table, naming the SSP file and the Connection.

The bench owns the reference trajectory (`puma::trajectory`, the paper's by default, changed by
`bench.traj.*` settings): it is what the metrics judge the plant's q against, and what the
wiring feeds to the controller's reference inputs.

Before any run the controller FMU must offer FMI 2.0 or FMI 3.0 co-simulation and carry a
binary for this platform (FMI 2.0: binaries/linux64/<modelIdentifier>.so, win64 .dll …;
FMI 3.0: binaries/x86_64-linux/<modelIdentifier>.so, x86_64-windows .dll, aarch64-darwin
.dylib …). An FMI 3.0 model description is read the same way: its `<Float64>` variables are
the Reals the wiring connects (units from `unit`, or from the `<Float64Type>` of their
declaredType, defined in `<UnitDefinitions>` by their `BaseUnit`); a variable with
`<Dimension>`s is an array under one value reference, which the wiring does not connect (an
error says so when a wired name is one or an element of one). Every problem is one
`WiringError` naming the file, the key and the variable.
The resolved wiring (`Wiring.links`: to, from, factor, offset) is what the Rust master reads
(`puma-cosim batch --wiring FILE`, fmu/cosim/src/wiring.rs) and what the fmpy master applies.
"""

from __future__ import annotations

import json
import pathlib
import platform
import re
import xml.etree.ElementTree as ET
import zipfile
from dataclasses import dataclass

JOINTS = range(1, 7)
# The bench's reference signals and their units.
REFERENCE = {"q": "rad", "qd": "rad/s", "qdd": "rad/s2"}
# Units used when an XML names a unit it does not define: exponents of (kg, m, s, A, K, mol,
# cd, rad) and the factor to the base unit.
KNOWN_UNITS = {
    "rad": ((0, 0, 0, 0, 0, 0, 0, 1), 1.0),
    "deg": ((0, 0, 0, 0, 0, 0, 0, 1), 0.017453292519943295),
    "rad/s": ((0, 0, -1, 0, 0, 0, 0, 1), 1.0),
    "deg/s": ((0, 0, -1, 0, 0, 0, 0, 1), 0.017453292519943295),
    "rad/s2": ((0, 0, -2, 0, 0, 0, 0, 1), 1.0),
    "N.m": ((1, 2, -2, 0, 0, 0, 0, 0), 1.0),
    "kN.m": ((1, 2, -2, 0, 0, 0, 0, 0), 1000.0),
    "s": ((0, 0, 1, 0, 0, 0, 0, 0), 1.0),
}
BASE = ("kg", "m", "s", "A", "K", "mol", "cd", "rad")


class WiringError(ValueError):
    """A wiring or a controller FMU that cannot run; the message names the file, the key and
    the variable."""


@dataclass(frozen=True)
class Var:
    """One scalar variable of a model description."""

    name: str
    causality: str
    type: str
    unit: str  # "" when none is declared


@dataclass
class Description:
    """What the wiring needs of an FMU archive."""

    path: pathlib.Path
    model: str
    variables: dict  # name -> Var
    units: dict  # unit name -> (exponents, factor, offset)
    co_simulation: str | None  # modelIdentifier, None if the FMU has no CoSimulation
    fmi_version: str = "2.0"

    @staticmethod
    def read(path) -> Description:
        """Reads modelDescription.xml of the archive at `path` (FMI 2.0 or FMI 3.0)."""
        path = pathlib.Path(path)
        try:
            with zipfile.ZipFile(path) as z:
                root = ET.fromstring(z.read("modelDescription.xml"))
        except (OSError, KeyError, zipfile.BadZipFile, ET.ParseError) as e:
            raise WiringError(f"{path}: not an FMU archive with a modelDescription.xml ({e})") from e
        units = {}
        for u in root.iter("Unit"):
            b = u.find("BaseUnit")
            if b is None:
                continue
            exps = tuple(int(b.get(k, 0)) for k in BASE)
            units[u.get("name")] = (exps, float(b.get("factor", 1)), float(b.get("offset", 0)))
        version = root.get("fmiVersion", "")
        variables = _variables3(root) if version.startswith("3.") else _variables2(root)
        cs = root.find("CoSimulation")
        return Description(
            path,
            root.get("modelName", path.stem),
            variables,
            units,
            cs.get("modelIdentifier") if cs is not None else None,
            version,
        )

    def array_of(self, name: str) -> Var | None:
        """The FMI 3.0 array variable (with `<Dimension>`s) that a scalar name like `theta[1]`
        would be an element of, if there is one."""
        base = name.split("[", 1)[0]
        v = self.variables.get(base)
        return v if v is not None and v.type.endswith(" array") else None

    def unit(self, name: str):
        """(exponents, factor, offset) of a unit, from the XML or the known units; None if unknown."""
        if name in self.units:
            return self.units[name]
        if name in KNOWN_UNITS:
            exps, factor = KNOWN_UNITS[name]
            return exps, factor, 0.0
        return None


def _variables2(root) -> dict:
    """The ScalarVariables of an FMI 2.0 model description."""
    variables = {}
    for sv in root.iter("ScalarVariable"):
        e = next(iter(sv))
        unit = e.get("unit", "")
        if not unit and e.get("declaredType"):  # a unit given by the variable's type
            for t in root.iter("SimpleType"):
                if t.get("name") == e.get("declaredType") and len(t):
                    unit = t[0].get("unit", "")
        variables[sv.get("name")] = Var(sv.get("name"), sv.get("causality", "local"), e.tag, unit)
    return variables


# FMI 3.0 variable elements as the wiring names their types: a Float64 is what FMI 2.0 called
# a Real (the masters exchange them through fmi3Get/SetFloat64), an Int32 an Integer.
FMI3_TYPES = {"Float64": "Real", "Int32": "Integer", "Boolean": "Boolean", "String": "String"}
FMI3_ELEMENTS = {
    "Float32",
    "Float64",
    "Int8",
    "UInt8",
    "Int16",
    "UInt16",
    "Int32",
    "UInt32",
    "Int64",
    "UInt64",
    "Boolean",
    "String",
    "Binary",
    "Enumeration",
    "Clock",
}


def _variables3(root) -> dict:
    """The variables of an FMI 3.0 model description (`<ModelVariables>` with `<Float64>`,
    `<Int32>` … elements). A variable's unit is its own `unit`, else its declaredType's (a
    `<Float64Type unit=…>` of TypeDefinitions). A variable with `<Dimension>`s is an array
    under one value reference: its type is `Float64 array` (…), which no wiring accepts."""
    types = {}
    for t in root.iter("TypeDefinitions"):
        for d in t:
            types[d.get("name")] = d.get("unit", "")
    variables = {}
    mv = root.find("ModelVariables")
    for e in mv if mv is not None else []:
        if e.tag not in FMI3_ELEMENTS:
            continue
        ty = "Enumeration" if e.tag == "Enumeration" else FMI3_TYPES.get(e.tag, e.tag)
        if e.find("Dimension") is not None:
            ty = f"{e.tag} array"
        unit = e.get("unit", "") or types.get(e.get("declaredType"), "")
        variables[e.get("name")] = Var(e.get("name"), e.get("causality", "local"), ty, unit)
    return variables


def platform_dir() -> str:
    """The FMI 2.0 binaries folder of this machine."""
    system = {"Linux": "linux", "Windows": "win", "Darwin": "darwin"}.get(platform.system(), platform.system().lower())
    return f"{system}{64 if platform.architecture()[0] == '64bit' else 32}"


def platform_tuple() -> str:
    """The FMI 3.0 binaries folder of this machine (`x86_64-linux`, `x86_64-windows`,
    `aarch64-darwin` …)."""
    system = {"Linux": "linux", "Windows": "windows", "Darwin": "darwin"}.get(
        platform.system(), platform.system().lower()
    )
    machine = platform.machine().lower()
    arch = {"amd64": "x86_64", "x64": "x86_64", "arm64": "aarch64", "i386": "x86", "i686": "x86"}.get(machine, machine)
    if arch == "x86_64" and platform.architecture()[0] != "64bit":
        arch = "x86"
    return f"{arch}-{system}"


def binary_path(d: Description) -> str:
    """Where the archive's co-simulation binary for this platform must be."""
    if d.fmi_version.startswith("3."):
        folder = platform_tuple()
        system = folder.split("-", 1)[1]
    else:
        folder = platform_dir()
        system = re.sub(r"\d+$", "", folder)
    ext = {"linux": ".so", "win": ".dll", "windows": ".dll", "darwin": ".dylib"}[system]
    return f"binaries/{folder}/{d.co_simulation}{ext}"


def check_runnable(d: Description, where: str) -> None:
    """The FMU is FMI 2.0 or FMI 3.0, offers co-simulation and carries a binary for this
    platform (FMI 2.0: binaries/linux64/<modelIdentifier>.so, win64 .dll, darwin64 .dylib;
    FMI 3.0: binaries/x86_64-linux/<modelIdentifier>.so, x86_64-windows .dll,
    aarch64-darwin .dylib …)."""
    if not (d.fmi_version.startswith("2.") or d.fmi_version.startswith("3.")):
        raise WiringError(
            f"{where}: {d.path} ({d.model}) is an FMI {d.fmi_version or '(unknown version)'} FMU; a foreign "
            "controller must be FMI 2.0 or FMI 3.0 co-simulation"
        )
    version = "3.0" if d.fmi_version.startswith("3.") else "2.0"
    if d.co_simulation is None:
        raise WiringError(
            f"{where}: {d.path} ({d.model}) is not an FMI {version} co-simulation FMU (no <CoSimulation> in its "
            "modelDescription.xml); export it for co-simulation"
        )
    binary = binary_path(d)
    with zipfile.ZipFile(d.path) as z:
        names = z.namelist()
    if binary not in names:
        have = sorted({n.split("/")[1] for n in names if n.startswith("binaries/") and n.count("/") >= 2})
        raise WiringError(
            f"{where}: {d.path} ({d.model}) has no binary for this platform: {binary} is missing"
            + (f" (it has {', '.join(have)})" if have else " (it has no binaries)")
        )


@dataclass(frozen=True)
class Link:
    """One resolved connection: to = factor * from + offset."""

    to: str
    source: str
    factor: float = 1.0
    offset: float = 0.0

    def as_json(self) -> dict:
        """The link as the wiring file has it."""
        return {"to": self.to, "from": self.source, "factor": self.factor, "offset": self.offset}


@dataclass(frozen=True)
class Wiring:
    """A checked wiring: its links and the controller it is for."""

    links: tuple
    controller: str  # model name

    def to_json(self) -> str:
        """The wiring file `puma-cosim --wiring` reads."""
        return json.dumps({"links": [link.as_json() for link in self.links]}, sort_keys=True)

    @staticmethod
    def from_json(text: str) -> Wiring:
        """A wiring from `to_json`'s text (its links; checked when it was made)."""
        links = tuple(Link(x["to"], x["from"], x["factor"], x["offset"]) for x in json.loads(text)["links"])
        return Wiring(links, "")

    def write(self, path) -> pathlib.Path:
        """Writes the wiring file to `path`."""
        path = pathlib.Path(path)
        path.write_text(self.to_json())
        return path


def _expand(key: str, value) -> list:
    """(key, source, convert) per joint for `[i]` lines, else one."""
    if isinstance(value, str):
        source, convert = value, False
    elif isinstance(value, dict) and set(value) <= {"from", "convert"} and isinstance(value.get("from"), str):
        source, convert = value["from"], value.get("convert", False)
        if not isinstance(convert, bool):
            raise TypeError("convert must be true or false")
    else:
        raise TypeError('must be "fmu.variable" or { from = "fmu.variable", convert = true }')
    if "[i]" in key or "[i]" in source:
        return [(key.replace("[i]", f"[{j}]"), source.replace("[i]", f"[{j}]"), convert) for j in JOINTS]
    return [(key, source, convert)]


TABLE_CONVERT = "declare the conversion with { from = ..., convert = true } if it is meant"
SSP_CONVERT = 'drop suppressUnitConversion="true" or give an <ssc:LinearTransformation> if a conversion is meant'


def _conversion(src_unit, dst_unit, src_desc, dst_desc, where, to, source, convert, hint=TABLE_CONVERT):
    if src_unit == dst_unit:
        return 1.0, 0.0
    mismatch = (
        f"{where}: unit mismatch: {source} is in {src_unit or 'no unit'}, {to} in {dst_unit or 'no unit'}; {hint}"
    )
    if not convert:
        raise WiringError(mismatch)
    a = src_desc.unit(src_unit) if src_unit else None
    b = dst_desc.unit(dst_unit) if dst_unit else None
    if a is None or b is None:
        unknown = src_unit if a is None else dst_unit
        raise WiringError(
            f"{where}: cannot convert {source} ({src_unit or 'no unit'}) to {to} ({dst_unit or 'no unit'}): "
            f"the unit {unknown or '(none)'} has no BaseUnit definition"
        )
    if a[0] != b[0]:
        raise WiringError(f"{where}: cannot convert {source} ({src_unit}) to {to} ({dst_unit}): different base units")
    # base = f_a * x + o_a; y = (base - o_b) / f_b
    return a[1] / b[1], (a[2] - b[2]) / b[1]


def resolve(table: dict, plant, controller, file) -> Wiring:
    """Checks the `[wiring]` table of `file` against the plant's and the controller's model
    descriptions (`Description`); the resolved links."""
    where_file = str(file)
    if not isinstance(table, dict) or not table:
        raise WiringError(f"{where_file}: wiring: must be a table of input = source lines")
    entries = []
    for key, value in table.items():
        where = f"{where_file}: wiring.{key}"
        try:
            lines = _expand(key, value)
        except TypeError as e:
            raise WiringError(f"{where}: {e}") from e
        entries += [(where, f"wiring.{key}", to, source, convert, None) for to, source, convert in lines]
    return _resolve(entries, plant, controller, f"{where_file}: wiring", "add a line for it", TABLE_CONVERT)


def _no_variable(where: str, desc: Description, name: str):
    """Raises the error for a name the description does not have: an element of an FMI 3.0
    array is named as such."""
    array = desc.array_of(name)
    if array is not None:
        raise WiringError(
            f"{where}: {desc.model} has no scalar {name!r}: {array.name} is an FMI 3.0 {array.type} (with "
            f"<Dimension>s, one value reference for every element) ({desc.path}); the wiring connects scalar "
            f"variables only: export {array.name} as scalars {array.name}[1] … (one variable per element)"
        )
    raise WiringError(f"{where}: {desc.model} has no variable {name!r} ({desc.path})")


def _resolve(entries: list, plant, controller, where_all: str, hint: str, convert_hint: str) -> Wiring:
    """The checks of every wiring, on its entries (where, key, to, source, convert, explicit):
    `where` names the file and the key of the entry, `explicit` is a declared (factor,
    offset) or None; `where_all` and `hint` are for what is missing, `convert_hint` says how
    to declare a conversion."""
    descs = {"plant": plant, "controller": controller}
    links, seen = [], {}
    for where, key, to, source, convert, explicit in entries:
        to_fmu, _, to_name = to.partition(".")
        src_fmu, _, src_name = source.partition(".")
        if to_fmu not in descs or not to_name:
            raise WiringError(f"{where}: {to!r} must be controller.<input> or plant.<input>")
        if src_fmu not in ("plant", "controller", "reference") or not src_name:
            raise WiringError(
                f"{where}: {source!r} must be plant.<output>, controller.<output> or reference.<q|qd|qdd>[i]"
            )
        dst_desc = descs[to_fmu]
        var = dst_desc.variables.get(to_name)
        if var is None:
            _no_variable(where, dst_desc, to_name)
        if var.causality != "input" or var.type != "Real":
            array = " (an FMI 3.0 array: the wiring connects scalars)" if var.type.endswith(" array") else ""
            raise WiringError(
                f"{where}: {to} is a {var.type} {var.causality}, not a Real input{array}: wiring goes into inputs"
            )
        if src_fmu == "reference":
            m = re.fullmatch(r"(q|qd|qdd)\[([1-6])\]", src_name)
            if not m:
                raise WiringError(
                    f"{where}: the bench's reference offers reference.q[i], reference.qd[i], "
                    f"reference.qdd[i] (i = 1 … 6), not {source!r}"
                )
            src_unit, src_desc = REFERENCE[m.group(1)], plant
        else:
            if src_fmu == to_fmu:
                raise WiringError(f"{where}: {to} cannot take a value of its own FMU ({source})")
            src_desc = descs[src_fmu]
            sv = src_desc.variables.get(src_name)
            if sv is None:
                _no_variable(where, src_desc, src_name)
            if sv.causality != "output" or sv.type != "Real":
                array = " (an FMI 3.0 array: the wiring connects scalars)" if sv.type.endswith(" array") else ""
                raise WiringError(f"{where}: {source} is a {sv.type} {sv.causality}, not a Real output{array}")
            src_unit = sv.unit
        if to in seen:
            raise WiringError(f"{where}: {to} is already connected by {seen[to]}")
        seen[to] = key
        if explicit is not None:
            factor, offset = explicit
        else:
            factor, offset = _conversion(
                src_unit, var.unit, src_desc, dst_desc, where, to, source, convert, convert_hint
            )
        links.append(Link(to, source, factor, offset))
    for name, v in controller.variables.items():
        if v.causality == "input" and v.type.endswith(" array"):
            raise WiringError(
                f"{where_all}: the controller input {name} ({controller.model}) is an FMI 3.0 {v.type} (with "
                "<Dimension>s, one value reference for every element); the wiring connects scalar inputs only: "
                f"export {name} as scalars {name}[1] … (one variable per element)"
            )
        if v.causality == "input" and f"controller.{name}" not in seen:
            raise WiringError(
                f"{where_all}: the controller input {name} ({controller.model}, {v.unit or 'no unit'}) is "
                f"not connected; {hint}"
            )
    for j in JOINTS:
        if f"plant.tau[{j}]" not in seen:
            raise WiringError(f"{where_all}: plant.tau[{j}] is not connected to a controller output")
    return Wiring(tuple(links), controller.model)


# ------------------------------------------------------------------------------------------
# A wiring from an SSP file's connections.


def _local(tag: str) -> str:
    return tag.rsplit("}", 1)[-1]


def _children(e, name: str) -> list:
    return [c for c in e if _local(c.tag) == name]


def ssp_path(file, value) -> pathlib.Path:
    """The .ssp or .ssd a `wiring = "…"` names, relative to `file` (or to the working directory)."""
    for p in (pathlib.Path(file).parent / value, pathlib.Path(value)):
        if p.is_file():
            return p.resolve()
    raise WiringError(f"{file}: wiring: {value} does not exist (looked beside {file} and in {pathlib.Path.cwd()})")


def _read_ssd(path: pathlib.Path, where: str):
    """The <System> of an .ssd file, or of SystemStructure.ssd in an .ssp archive."""
    try:
        if path.suffix == ".ssp":
            with zipfile.ZipFile(path) as z:
                text = z.read("SystemStructure.ssd")
        else:
            text = path.read_bytes()
        root = ET.fromstring(text)
    except (OSError, KeyError, zipfile.BadZipFile, ET.ParseError) as e:
        raise WiringError(f"{where}: {path} is not an SSP archive or .ssd file with a system structure ({e})") from e
    systems = _children(root, "System")
    if _local(root.tag) != "SystemStructureDescription" or len(systems) != 1:
        raise WiringError(f"{where}: {path} has no <ssd:System> in a <ssd:SystemStructureDescription>")
    return systems[0]


def _roles(system, path, where, plant: Description, controller: Description, names: dict) -> dict:
    """Component name -> "plant" | "controller": the names the campaign file declares, else
    the component whose source is the plant's (the controller's) archive, else the
    components named "plant" and "controller"."""
    elements = next(iter(_children(system, "Elements")), [])
    components = {c.get("name"): c.get("source", "") for c in elements if _local(c.tag) == "Component"}
    roles = {}
    for role, desc in (("plant", plant), ("controller", controller)):
        if names.get(role) is not None:
            name = names[role]
            if name not in components:
                raise WiringError(
                    f"{where}: {path} has no component {name!r} (the {role}); its components are "
                    + ", ".join(sorted(components))
                )
        else:
            by_source = [n for n, src in components.items() if pathlib.PurePosixPath(src).name == desc.path.name]
            if len(by_source) == 1:
                name = by_source[0]
            elif role in components:
                name = role
            else:
                raise WiringError(
                    f"{where}: {path}: no component references {desc.path.name} and none is named {role!r} "
                    f"(components: {', '.join(sorted(components)) or 'none'}); declare it as "
                    f'wiring = {{ ssp = "…", {role} = "<component>" }}'
                )
        roles[name] = role
    if len(roles) != 2:
        raise WiringError(f"{where}: {path}: the plant and the controller are the same component")
    return roles


def from_ssp(value, plant: Description, controller: Description, file) -> Wiring:
    """The wiring of `file`'s `wiring = "system.ssp"` (or .ssd, or { ssp = "…", plant =
    "<component>", controller = "<component>" }): the <Connection>s between the plant's and
    the controller's components, checked as a [wiring] table is. The bench's reference enters
    through the system's own connectors (a Connection without startElement) named
    reference.q[i], reference.qd[i], reference.qdd[i]. Different units are converted (SSP's
    implicit unit conversion) when their base units agree, unless the Connection says
    suppressUnitConversion="true"; an <ssc:LinearTransformation factor offset> is the declared
    conversion itself. Connections of other components are not the wiring's."""
    where_file = f"{file}: wiring"
    if isinstance(value, dict):
        extra = set(value) - {"ssp", "plant", "controller"}
        if extra or not isinstance(value.get("ssp"), str):
            raise WiringError(
                f'{where_file}: an SSP wiring is "system.ssp" or {{ ssp = "…", plant = …, controller = … }}'
            )
        names = {k: value.get(k) for k in ("plant", "controller")}
        value = value["ssp"]
    else:
        names = {}
    path = ssp_path(file, value)
    system = _read_ssd(path, where_file)
    roles = _roles(system, path, where_file, plant, controller, names)
    entries = []
    for c in next(iter(_children(system, "Connections")), []):
        if _local(c.tag) != "Connection":
            continue
        start, end = c.get("startElement"), c.get("endElement")
        sc, ec = c.get("startConnector", ""), c.get("endConnector", "")
        label = f"{start + '.' if start else ''}{sc} -> {end + '.' if end else ''}{ec}"
        where = f"{where_file}: {path}: Connection {label}"
        if end not in roles or (start is not None and start not in roles):
            continue  # another component's connection
        source = f"{roles[start]}.{sc}" if start is not None else sc
        explicit = None
        for t in c:
            if _local(t.tag) == "LinearTransformation":
                explicit = (float(t.get("factor", 1)), float(t.get("offset", 0)))
        suppress = c.get("suppressUnitConversion", "false") == "true"
        entries.append(
            (where, f"{path.name}: Connection {label}", f"{roles[end]}.{ec}", source, not suppress, explicit)
        )
    if not entries:
        raise WiringError(f"{where_file}: {path} has no Connection between the plant and the controller")
    return _resolve(entries, plant, controller, f"{where_file}: {path}", "add a Connection for it", SSP_CONVERT)


def load(table, plant_fmu, controller_fmu, file, key: str = "campaign.controller") -> Wiring:
    """Reads both FMUs, checks that the controller can run here, resolves the wiring: a
    `[wiring]` table, or an SSP file's connections (`wiring = "system.ssp"`, `from_ssp`);
    `key` is where `file` names the controller (for the errors)."""
    controller = Description.read(controller_fmu)
    check_runnable(controller, f"{file}: {key}")
    plant = Description.read(plant_fmu)
    if isinstance(table, str) or (isinstance(table, dict) and "ssp" in table):
        return from_ssp(table, plant, controller, file)
    return resolve(table, plant, controller, file)
