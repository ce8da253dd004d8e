"""The study's scenario files (TOML, examples/scenarios/): a [study] table (name, title,
kind = "closed_loop" | "plant_only", figures), [defaults] (t_end, step, plant = {...},
controller = {...}), then either [[scenario]] entries (name, plant, controller overrides) or
a [matrix] of parameter lists ("controller.mode" = ["pid", ...], "plant.fault.kind" = [...])
expanded to their product, with optional [matrix_values."<key>"] extra parameters per value.
"""

from __future__ import annotations

import itertools
import pathlib
import tomllib
from dataclasses import dataclass, field


@dataclass
class Scenario:
    """One run: which FMUs run, with which parameters, for how long."""

    study: str
    name: str
    kind: str = "closed_loop"
    t_end: float = 6.0
    step: float = 1e-3
    plant: dict = field(default_factory=dict)
    controller: dict = field(default_factory=dict)

    @property
    def key(self) -> str:
        """The scenario's name in the whole study: "<study>/<name>"."""
        return f"{self.study}/{self.name}"

    @property
    def stem(self) -> str:
        """The file name of its outputs (names hold dots, e.g. "sample_period=0.005")."""
        return self.name.replace("/", "_")


@dataclass
class Study:
    """One scenario file: its name, title, kind, the figures its report draws and its
    scenarios."""

    name: str
    title: str
    kind: str
    figures: list
    scenarios: list
    source: str


def _merge(*dicts):
    out = {}
    for d in dicts:
        out.update(d or {})
    return out


def load_study(path: pathlib.Path) -> Study:
    """Reads one scenario file; raises ValueError with the file name on a malformed one."""
    try:
        spec = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as e:
        raise ValueError(f"{path}: {e}") from e
    st = spec.get("study", {})
    name = st.get("name") or path.stem
    kind = st.get("kind", "closed_loop")
    d = spec.get("defaults", {})
    base = dict(study=name, kind=kind, t_end=float(d.get("t_end", 6.0)), step=float(d.get("step", 1e-3)))
    scenarios = []
    for s in spec.get("scenario", []):
        scenarios.append(
            Scenario(
                name=s["name"],
                plant=_merge(d.get("plant"), s.get("plant")),
                controller=_merge(d.get("controller"), s.get("controller")),
                **{**base, **{k: s[k] for k in ("t_end", "step") if k in s}},
            )
        )
    matrix = spec.get("matrix", {})
    extra = spec.get("matrix_values", {})
    if matrix:
        keys = list(matrix)
        for values in itertools.product(*(matrix[k] for k in keys)):
            plant, ctrl = dict(d.get("plant", {})), dict(d.get("controller", {}))
            parts = []
            for k, v in zip(keys, values, strict=True):
                target, var = k.split(".", 1)
                if target not in ("plant", "controller"):
                    raise ValueError(f"{path}: matrix key {k!r} must start with plant. or controller.")
                (plant if target == "plant" else ctrl)[var] = v
                parts.append(f"{var.split('.')[-1]}={v}")
                more = extra.get(k, {}).get(str(v), {})
                plant.update(more.get("plant", {}))
                ctrl.update(more.get("controller", {}))
            scenarios.append(Scenario(name=",".join(parts), plant=plant, controller=ctrl, **base))
    if not scenarios:
        raise ValueError(f"{path}: no [[scenario]] and no [matrix]")
    return Study(name, st.get("title", name), kind, st.get("figures", []), scenarios, path.name)
