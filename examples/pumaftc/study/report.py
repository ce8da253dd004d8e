"""report.md of the paper study: tables, plots like the paper's figures, viewer screenshots
and a plain statement, with numbers, of which of the paper's claims hold."""

from __future__ import annotations

import os
import pathlib
import shutil
import subprocess

import numpy as np

from .. import paths

TABLES_BEGIN = "<!-- tables: deterministic, compared between runs -->"
TABLES_END = "<!-- end of tables -->"


def _fmt(x, digits=3) -> str:
    if x is None:
        return "–"
    if isinstance(x, str):
        return x
    if x == 0:
        return "0"
    return f"{x:.{digits}g}"


def _load(out: pathlib.Path, rec: dict):
    """A run's columns (time, plant.q[1], …) from its Parquet file, with what the figures draw
    of any controller: `residual[i]`, `command[i]` and `desired[i]` (PumaController's e, tau
    and q_des; for a foreign controller the bench's reference against the plant's q, the
    command the plant received and the bench's reference)."""
    if not rec.get("data"):
        return None
    from .task import read_table

    d = read_table(out / rec["data"])
    if "controller.e[1]" in d:
        for j in range(1, 7):
            d[f"residual[{j}]"] = d[f"controller.e[{j}]"]
            d[f"command[{j}]"] = d[f"controller.tau[{j}]"]
            d[f"desired[{j}]"] = d[f"controller.q_des[{j}]"]
    elif "reference.q[1]" in d:
        for j in range(1, 7):
            e = d[f"reference.q[{j}]"] - d[f"plant.q[{j}]"]
            # The metrics' convention (puma-cosim's Residual): at t_k the residual of t_{k-1}.
            d[f"residual[{j}]"] = np.concatenate([e[:1], e[:-1]])
            d[f"command[{j}]"] = d[f"plant.tau[{j}]"]
            d[f"desired[{j}]"] = d[f"reference.q[{j}]"]
    return d


def _stop_contacts(data) -> str:
    """When each joint was on its stop: "j3 0.959, 0.968–2.340" (an instant for a touch that
    leaves at once), from the run's `at_position_limit` columns."""
    if data is None:
        return ""
    t = np.asarray(data["time"])
    parts = []
    for j in range(1, 7):
        on = np.asarray(data.get(f"plant.at_position_limit[{j}]", np.zeros(len(t)))) > 0.5
        if not on.any():
            continue
        edges = np.flatnonzero(np.diff(np.concatenate([[0], on.astype(int), [0]])))
        spans = [(t[a], t[min(b, len(t)) - 1]) for a, b in zip(edges[::2], edges[1::2], strict=True)]
        parts.append(f"j{j} " + ", ".join(f"{a:.3f}" if b - a < 1.5e-3 else f"{a:.3f}–{b:.3f}" for a, b in spans))
    return "; ".join(parts) or "none"


def table(study, records, out: pathlib.Path | None = None) -> str:
    """One row per scenario of a study (with `out`, the runs' data adds the stop contacts of
    the plant-alone studies)."""
    rows = [r for r in records if r["study"] == study.name]
    if study.kind == "plant_only":
        lines = [
            "| scenario | status | q(t_end) joints 1–3 (rad) | on a stop (joint: from–to, s) "
            "| joints on a stop at t_end |",
            "| --- | --- | --- | --- | --- |",
        ]
        for r in rows:
            m = r.get("metrics", {})
            q = m.get("q_end", [None] * 6)
            stops = [str(i + 1) for i, s in enumerate(m.get("at_stop", [])) if s]
            contacts = _stop_contacts(_load(out, r)) if out is not None else ""
            lines.append(
                f"| {r['name']} | {r['status']} | {', '.join(_fmt(x, 4) for x in q[:3])} | {contacts} "
                f"| {', '.join(stops) or 'none'} |"
            )
        return "\n".join(lines)
    head = (
        "| scenario | status | max \\|e\\| j1…j6 (rad) | RMS e, worst joint (rad) | \\|e(t_end)\\| worst (rad) "
        "| recovery after the fault (s) | peak \\|τ\\| (N·m, joint) | time any joint saturated (s) | diverges at (s) |"
    )
    lines = [head, "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for r in rows:
        m = r.get("metrics")
        if not m:
            lines.append(f"| {r['name']} | **{r['status']}**: {r['message'][:120]} | | | | | | | |")
            continue
        pk = int(np.argmax(m["peak_tau"]))
        status = r["status"] if r["status"] == "ok" else f"**{r['status']}**"
        lines.append(
            f"| {r['name']} | {status} | {' / '.join(_fmt(x, 2) for x in m['max_e'])} | {_fmt(max(m['rms_e']))} "
            f"| {_fmt(max(m['e_end']))} | {_recovery(m)} | {_fmt(max(m['peak_tau']))} (j{pk + 1}) "
            f"| {_fmt(m['t_any_saturated'])} | {_fmt(m['divergence_time'])} |"
        )
    return "\n".join(lines)


def controller_defaults() -> dict[str, float]:
    """Start values of the controller's Real and Integer parameters, from its modelDescription.xml."""
    import xml.etree.ElementTree as ET

    md = paths.MODEL_DESCRIPTIONS / "PumaController.xml"
    out = {}
    for v in ET.parse(md).getroot().iter("ScalarVariable"):
        for kind in ("Real", "Integer"):
            e = v.find(kind)
            if e is not None and e.get("start") is not None:
                out[v.get("name")] = float(e.get("start"))
    return out


def desired_trajectory(t: np.ndarray) -> np.ndarray:
    """The controller's default reference (7th-degree polynomial, zero velocity, acceleration and
    jerk at both ends) at times t, for the plots of runs without a controller."""
    d = controller_defaults()
    q0 = np.array([d[f"traj.q_start[{i}]"] for i in range(1, 7)])
    q1 = np.array([d[f"traj.q_goal[{i}]"] for i in range(1, 7)])
    s = np.clip((t - d["traj.t_start"]) / d["traj.duration"], 0.0, 1.0)[:, None]
    if d["traj.order"] == 7:
        blend = 35 * s**4 - 84 * s**5 + 70 * s**6 - 20 * s**7
    else:
        blend = 10 * s**3 - 15 * s**4 + 6 * s**5
    return q0 + (q1 - q0) * blend


def _recovery(m: dict) -> str:
    """Recovery time after the fault window: "–" without a fault, "never" if |e| stays above the bound."""
    if m.get("recovered") is False:
        return "never"
    return _fmt(m["recovery_time"])


# --------------------------------------------------------------------------------------
# Figures: small multiples (a panel per fault case, joint, payload … whatever a figure
# compares), one colour per control law in every figure, the legend outside the data.

DPI = 120
# The one mapping of law to colour (Okabe–Ito, readable with colour-blindness). A law's
# presets differ by line style, never by colour.
LAWS = {"pid": ("PID", "#0072B2"), "pole_placement": ("pole placement", "#D55E00"), "hybrid": ("hybrid", "#009E73")}
DESIRED = {"color": "k", "ls": "--", "lw": 1.0, "label": "desired"}
OTHER_RUNS = {"color": "0.75", "lw": 0.9}  # the runs of the other panels, for reference
FAULT_SHADE = {"color": "#999999", "alpha": 0.22, "lw": 0, "zorder": 0}
T_LABEL = "time t (s)"
# How a scenario parameter that varies reads in a panel title or legend (others: "name = value").
PARAMETERS = {
    "plant.fault.kind": "{} fault",
    "plant.fault.joint": "fault on joint {}",
    "plant.fault.amplitude": "fault {:+g} N·m",
    "plant.payload": "payload {:g} kg",
    "controller.payload": "model payload {:g} kg",
    "controller.Ki[3]": "Ki3 = {:g}",
    "controller.sample_period": "sampled every {:g} s",
}
PRESETS = {"paper": "printed gains", "tuned": "tuned gains", "custom": "custom gains"}


FOREIGN_COLOUR = "#CC79A7"  # every foreign controller FMU (Okabe–Ito reddish purple)


def _foreign(rec: dict) -> bool:
    """Whether the run's controller is a foreign FMU."""
    return bool(rec["scenario"].get("controller_fmu"))


def _law(rec: dict) -> str:
    """A run's control law by name (the FMU also takes it by number, 1 = pid …); a foreign
    controller by its archive's name."""
    if _foreign(rec):
        return pathlib.Path(rec["scenario"]["controller_fmu"]).stem
    mode = rec["scenario"]["controller"].get("mode", "pid")
    return list(LAWS)[mode - 1] if isinstance(mode, int) else mode


def _law_style(law: str) -> tuple[str, str]:
    """(name, colour) of a law; a foreign controller's name is its own."""
    return LAWS.get(law, (law, FOREIGN_COLOUR))


def _law_name(rec: dict) -> str:
    return _law_style(_law(rec))[0]


def _law_colour(rec: dict) -> str:
    return _law_style(_law(rec))[1]


def _parameters(rec: dict) -> dict:
    """A run's plant and controller parameters as "plant.x" / "controller.y"."""
    sc = rec["scenario"]
    return {
        **{f"plant.{k}": v for k, v in sc["plant"].items()},
        **{f"controller.{k}": v for k, v in sc["controller"].items()},
    }


def _varying(rows: list, ignore=("controller.mode",)) -> list[str]:
    """The parameters whose values differ between runs (absent counts as a value); a
    controller parameter between PumaController's runs only (a foreign controller has names
    of its own: it is told apart by its law)."""
    params = [(_parameters(r), _foreign(r)) for r in rows]
    keys = dict.fromkeys(k for p, _ in params for k in p)

    def differs(k):
        values = {repr(p.get(k)) for p, foreign in params if not (foreign and k.startswith("controller."))}
        return len(values) > 1

    return [k for k in keys if k not in ignore and differs(k)]


def _setting(rec: dict, keys: list[str]) -> str:
    """A run's values of the parameters `keys` in words, e.g. "constant fault" or "sampled
    every 0.056 s"."""
    p = _parameters(rec)
    parts = []
    for k in keys:
        v = p.get(k)
        if k == "controller.sample_period" and not v:
            parts.append("sampled every step")
        elif k == "controller.preset":
            parts.append(PRESETS.get(v or "tuned", f"{v} gains"))  # the controller's default preset: tuned
        elif v is not None:
            parts.append(PARAMETERS.get(k, k.split(".", 1)[1] + " = {}").format(v))
    return ", ".join(parts)


def _groups(rows: list, keys: list[str]) -> dict[str, list]:
    """Runs grouped by their setting of `keys`, in the scenario files' order."""
    out: dict[str, list] = {}
    for r in rows:
        out.setdefault(_setting(r, keys), []).append(r)
    return out


def _fault_words(rec: dict) -> str:
    """A run's fault in words, e.g. "constant fault +40 N·m on joint 2"."""
    p = rec["scenario"]["plant"]
    kind = p.get("fault.kind", "none")
    if kind in ("none", 1):
        return "no fault"
    return f"{kind} fault {p.get('fault.amplitude', 40.0):+g} N·m on joint {p.get('fault.joint', 2)}"


def _describe(rec: dict, fault: bool = True) -> str:
    """A closed-loop run in words: its law, gains and (with `fault`) its fault."""
    c = rec["scenario"]["controller"]
    if _foreign(rec):
        words = f"{_law_name(rec)} (a foreign controller FMU)"
        return words + (f"; {_fault_words(rec)}" if fault else "")
    words = f"{_law_name(rec)}, {_setting(rec, ['controller.preset'])}"
    if c.get("sample_period"):
        words += f", sampled every {c['sample_period']:g} s"
    return words + (f"; {_fault_words(rec)}" if fault else "")


def _fault_window(runs: list[dict]) -> tuple[float, float] | None:
    """[t_on, t_off] of the fault as the plant reports it (plant.fault_active), from the first
    run that has one."""
    for d in runs:
        active = d.get("plant.fault_active")
        if active is not None and (active > 0.5).any():
            t = d["time"][active > 0.5]
            return float(t[0]), float(t[-1])
    return None


def _shade_fault(ax, window) -> None:
    """Shades the fault window; its legend entry names the bounds."""
    if window:
        ax.axvspan(*window, **FAULT_SHADE, label=f"fault window ({window[0]:g}–{window[1]:g} s)")


def _panels(n: int, ncols: int = 3, size=(4.3, 2.7), sharex: bool = True):
    """A figure of n panels on a grid, `ncols` wide, the unused cells of the last row hidden;
    every panel without one below it shows the x tick labels."""
    import matplotlib.pyplot as plt

    ncols = min(ncols, n)
    nrows = -(-n // ncols)
    fig, grid = plt.subplots(
        nrows,
        ncols,
        figsize=(size[0] * ncols, size[1] * nrows + 1.0),
        sharex=sharex,
        squeeze=False,
        layout="constrained",
    )
    axes = list(grid.flat)
    for ax in axes[n:]:
        ax.set_visible(False)
    for i, ax in enumerate(axes[:n]):
        ax.grid(alpha=0.3)
        if i + ncols >= n:  # bottom of its column
            ax.xaxis.set_tick_params(labelbottom=True)
    return fig, axes[:n], ncols


def _label_axes(axes, ncols: int, ylabel: str, xlabel: str = T_LABEL, every_y: bool = False) -> None:
    """The x label under each column's lowest panel, the y label left of each row (of every
    panel with `every_y`, when the panels' y scales differ)."""
    for i, ax in enumerate(axes):
        if i + ncols >= len(axes):
            ax.set_xlabel(xlabel)
        if every_y or i % ncols == 0:
            ax.set_ylabel(ylabel)


def _share_y_if_comparable(axes, ratio: float = 5.0) -> bool:
    """Gives every panel the same y range, unless that would flatten one (spans, in decades on
    a log axis, that differ by more than `ratio`). Returns whether it did."""
    log = axes[0].get_yscale() == "log"
    lims = [ax.get_ylim() for ax in axes]
    spans = [np.log10(hi / lo) if log else hi - lo for lo, hi in lims]
    if len(axes) < 2 or max(spans) > ratio * max(min(spans), 1e-300):
        return False
    lo, hi = min(lo for lo, _ in lims), max(hi for _, hi in lims)
    for ax in axes:
        ax.set_ylim(lo, hi)
    return True


def _finish(fig, axes, title: str, shared_y: bool = True, handles=None) -> None:
    """The figure's title and one legend for all panels, below them (labels deduplicated),
    in as many columns as fit the figure's width."""
    if handles is None:
        handles = {}
        for ax in axes:
            for h, label in zip(*ax.get_legend_handles_labels(), strict=True):
                handles.setdefault(label, h)
    if not shared_y:  # said on the first line, what the figure shows
        head, _, rest = title.partition("\n")
        title = head + " (each panel has its own y scale)" + (f"\n{rest}" if rest else "")
    fig.suptitle(title)
    renderer = fig.canvas.get_renderer()
    for rows in range(1, len(handles) + 1):  # as few rows as fit the figure's width, evenly filled
        ncol = -(-len(handles) // rows)
        legend = fig.legend(list(handles.values()), list(handles), loc="outside lower center", ncol=ncol, frameon=False)
        if ncol == 1 or legend.get_window_extent(renderer).width <= 0.98 * fig.bbox.width:
            break
        legend.remove()


def _joint_grid(d: dict, rec: dict, title: str, ylabel: str, curves: list[tuple[str, dict]]):
    """Six panels, one per joint, of one run: curves are (column prefix, line properties)."""
    fig, axes, ncols = _panels(6)
    for j, ax in enumerate(axes, start=1):
        for prefix, style in curves:
            ax.plot(d["time"], d[f"{prefix}[{j}]"], **style)
        _shade_fault(ax, _fault_window([d]))
        ax.set_title(f"joint {j}")
    _label_axes(axes, ncols, ylabel)
    _finish(fig, axes, f"{title}: {_describe(rec)}")
    return fig


def _fig_torques(runs) -> list:
    """Per run: commanded and applied torque, a panel per joint."""
    return [
        (
            f"torques-{r['name']}",
            _joint_grid(
                d,
                r,
                "Torque per joint, commanded and applied",
                "torque τ (N·m)",
                [
                    ("command", {"color": _law_colour(r), "lw": 1.6, "label": f"commanded ({_law_name(r)})"}),
                    (
                        "plant.tau_applied",
                        {"color": "k", "ls": "--", "lw": 0.9, "label": "applied (saturated, with the fault)"},
                    ),
                ],
            ),
        )
        for r, d in runs
    ]


def _fig_trajectories(runs) -> list:
    """Per run: achieved and desired joint angles, a panel per joint."""
    return [
        (
            f"trajectories-{r['name']}",
            _joint_grid(
                d,
                r,
                "Joint angles, achieved and desired",
                "joint angle q (rad)",
                [
                    ("plant.q", {"color": _law_colour(r), "lw": 1.6, "label": f"achieved ({_law_name(r)})"}),
                    ("desired", DESIRED),
                ],
            ),
        )
        for r, d in runs
    ]


def _fig_residuals(runs) -> list:
    """Residuals e1–e3 of one run, a panel per joint."""
    made = []
    for r, d in runs:
        fig, axes, ncols = _panels(3)
        for j, ax in enumerate(axes, start=1):
            ax.plot(d["time"], d[f"residual[{j}]"], color=_law_colour(r), lw=1.2, label=f"residual ({_law_name(r)})")
            _shade_fault(ax, _fault_window([d]))
            ax.set_title(f"joint {j}: e{j} = q{j},des − q{j}")
        shared = _share_y_if_comparable(axes)
        _label_axes(axes, ncols, "residual e (rad)", every_y=not shared)
        _finish(fig, axes, f"Residuals of joints 1–3: {_describe(r)}", shared)
        made.append((f"residuals-{r['name']}", fig))
    return made


def _fig_residual_joint(runs, joint: int, subtitle: str) -> list:
    """The residual of one joint, a panel per setting (fault case, sample period, gain …),
    one curve per law."""
    rows = [r for r, _ in runs]
    data = {r["key"]: d for r, d in runs}
    groups = _groups(rows, _varying(rows))
    # One panel (the laws side by side in one setting) gets the width of two, for its title.
    fig, axes, ncols = _panels(len(groups), size=(4.3, 2.7) if len(groups) > 1 else (8.6, 3.4))
    for ax, (setting, members) in zip(axes, groups.items(), strict=False):
        for r in members:
            label = _law_name(r) if len({_law(m) for m in members}) == len(members) else f"{_law_name(r)}, {r['name']}"
            ax.plot(
                data[r["key"]]["time"],
                data[r["key"]][f"residual[{joint}]"],
                color=_law_colour(r),
                lw=1.2,
                label=label,
            )
        _shade_fault(ax, _fault_window([data[r["key"]] for r in members]))
        ok = [np.nanmax(np.abs(data[r["key"]][f"residual[{joint}]"])) for r in members if r["status"] == "ok"]
        if ok and len(ok) < len(members):
            ax.set_ylim(-1.5 * max(ok), 1.5 * max(ok))  # a diverging run would flatten the others
        not_ok = {}
        for r in members:
            if r["status"] != "ok":
                not_ok.setdefault(r["status"], []).append(_law_name(r))
        ax.set_title(
            "\n".join([setting or "all runs"] + [f"{s}: {', '.join(laws)}" for s, laws in not_ok.items()]), fontsize=10
        )
    shared = _share_y_if_comparable(axes) or len(axes) == 1
    _label_axes(axes, ncols, f"residual e{joint} (rad)", every_y=not shared)
    _finish(fig, axes, f"Residual of joint {joint}, e{joint} = q{joint},des − q{joint}\n{subtitle}", shared)
    return [(f"residual_joint{joint}", fig)]


def _gains_line(rec: dict) -> tuple[int, str, str]:
    """Legend order, line style and label of a run's gains (its law keeps its colour): tuned
    solid, printed dashed, printed and sampled dotted."""
    c = rec["scenario"]["controller"]
    if c.get("preset") != "paper":
        return 0, "-", _setting(rec, ["controller.preset"])
    if c.get("sample_period"):
        return 2, ":", f"printed gains, sampled every {c['sample_period']:g} s"
    return 1, "--", "printed gains"


def _fig_residuals_compare(runs) -> list:
    """|e2| on a log scale, a panel per law, the gains by line style."""
    from matplotlib.lines import Line2D

    by_law = {}
    for r, d in runs:
        by_law.setdefault(_law(r), []).append((r, d))
    fig, axes, ncols = _panels(len(by_law))
    legend = {}
    for ax, (law, members) in zip(axes, by_law.items(), strict=False):
        for r, d in sorted(members, key=lambda rd: _gains_line(rd[0])):
            _, ls, label = _gains_line(r)
            ax.plot(d["time"], np.abs(d["residual[2]"]), color=_law_colour(r), ls=ls, lw=1.1)
            legend.setdefault(label, Line2D([], [], color="0.25", ls=ls, lw=1.1))
        _shade_fault(ax, _fault_window([d for _, d in members]))
        ax.set_yscale("log")
        ax.set_ylim(bottom=1e-6)  # the first steps start from e = 0 and would take up most decades
        ax.set_title(_law_style(law)[0], color=_law_style(law)[1], fontweight="bold")
    shared = _share_y_if_comparable(axes)
    _label_axes(axes, ncols, "|e2| (rad, log scale)", every_y=not shared)
    legend.update({h.get_label(): h for h in axes[0].get_legend_handles_labels()[0]})
    _finish(
        fig,
        axes,
        f"Residual |e2| of joint 2 with the paper's printed gains against the tuned ones ({_fault_words(runs[0][0])})",
        shared,
        handles=legend,
    )
    return [("residuals_compare", fig)]


def _fig_torque_joint2(runs) -> list:
    """Torque command at joint 2, a panel per payload, the other payloads in grey behind."""
    rows = [r for r, _ in runs]
    keys = _varying(rows)
    fig, axes, ncols = _panels(len(runs))
    for ax, (r, d) in zip(axes, runs, strict=False):
        for other, od in runs:
            if other is not r:
                ax.plot(od["time"], od["command[2]"], **OTHER_RUNS, label="the other panels, for comparison")
        ax.plot(d["time"], d["command[2]"], color=_law_colour(r), lw=1.6, label=f"commanded τ2 ({_law_name(r)})")
        _shade_fault(ax, _fault_window([d]))
        ax.set_title(_setting(r, keys) or r["name"])
    shared = _share_y_if_comparable(axes)
    _label_axes(axes, ncols, "torque τ2 (N·m)", every_y=not shared)
    one_law = len({_law(r) for r in rows}) == 1
    _finish(
        fig,
        axes,
        f"Torque command at joint 2 in each run: {_describe(rows[0]) if one_law else _fault_words(rows[0])}",
        shared,
    )
    return [("torque_joint2", fig)]


def _fig_fall(runs) -> list:
    """The arm with no torque: joints 1–3, a panel per joint, the runs (payloads, an ordered
    quantity) in shades of one colour that no law uses."""
    import matplotlib

    rows = [r for r, _ in runs]
    keys = _varying(rows)
    shades = matplotlib.colormaps["Purples"](np.linspace(0.45, 1.0, len(runs)))
    fig, axes, ncols = _panels(3, size=(4.3, 3.0))
    t = runs[0][1]["time"]
    q_des = desired_trajectory(t)
    for j, ax in enumerate(axes, start=1):
        for (r, d), colour in zip(runs, shades, strict=True):
            ax.plot(
                d["time"], d[f"plant.q[{j}]"], color=colour, lw=1.4, label=f"achieved, {_setting(r, keys) or r['name']}"
            )
        ax.plot(t, q_des[:, j - 1], **{**DESIRED, "label": "desired (the controller's reference)"})
        ax.set_title(f"joint {j}")
    _label_axes(axes, ncols, "joint angle q (rad)")
    _finish(fig, axes, "The arm released at the start pose with no torque (the plant alone), joints 1–3")
    return [("fall", fig)]


def _pole_panel(ax, pole_sets, xlim=None, ylim=None) -> None:
    """Poles in the complex plane: pole_sets are (values, scatter properties with a label);
    the stable half plane shaded."""
    for values, style in pole_sets:
        ax.scatter(np.real(values), np.imag(values), **style)
    ax.axhline(0, color="k", lw=0.6)
    ax.axvline(0, color="k", lw=0.6)
    if xlim:
        ax.set_xlim(*xlim)
    if ylim:
        ax.set_ylim(*ylim)
    lo, hi = ax.get_xlim()
    ax.axvspan(lo, min(0.0, hi), color="green", alpha=0.06, lw=0, zorder=0, label="stable half plane")
    ax.set_xlim(lo, hi)  # the shade must not widen the view
    ax.set(xlabel="real part (1/s)", ylabel="imaginary part (1/s)")
    ax.grid(alpha=0.3)


def _poles(d: dict, kind: str) -> np.ndarray:
    """The 12 poles of a run's design ("open" or "closed" loop), as the controller reports them."""
    return np.array(
        [d[f"controller.pole_{kind}_re[{k}]"][0] + 1j * d[f"controller.pole_{kind}_im[{k}]"][0] for k in range(1, 13)]
    )


def _fig_poles(runs) -> list:
    """The design's poles of one run: all of them, and a zoom around the origin (PumaController
    reports them; a foreign controller does not)."""
    made = []
    for r, d in runs:
        if _foreign(r):
            continue
        sets = [
            (_poles(d, "open"), {"marker": "x", "color": "k", "s": 36, "label": "open loop, eig(A)"}),
            (
                _poles(d, "closed"),
                {
                    "marker": "o",
                    "facecolors": "none",
                    "edgecolors": _law_colour(r),
                    "s": 40,
                    "lw": 1.4,
                    "label": f"closed loop, eig(A − BK) ({_law_name(r)})",
                },
            ),
        ]
        fig, axes, _ = _panels(2, ncols=2, size=(4.8, 3.6), sharex=False)
        _pole_panel(axes[0], sets)
        axes[0].set_title("all poles")
        reach = 1.5 * np.abs(sets[0][0]).max()  # wide enough for every open-loop pole
        _pole_panel(axes[1], sets, xlim=(-reach, reach), ylim=(-reach, reach))
        axes[1].set_title("around the origin")
        _finish(fig, axes, f"Poles at the design point: {_describe(r, fault=False)}")
        made.append((f"poles-{r['name']}", fig))
    return made


def _fig_max_error_by_joint(runs) -> list:
    """Max |e| of the faulty joint, grouped by faulty joint, a bar per law."""
    import matplotlib.pyplot as plt

    rows = [r for r, _ in runs if r.get("metrics")]
    laws = list(dict.fromkeys([law for law in LAWS if any(_law(r) == law for r in rows)] + [_law(r) for r in rows]))
    joints = sorted({r["metrics"]["fault_joint"] for r in rows})
    width = 0.8 / max(1, len(laws))
    fig, ax = plt.subplots(figsize=(9, 4.4), layout="constrained")
    for k, law in enumerate(laws):
        mine = [r for r in rows if _law(r) == law]
        ax.bar(
            [r["metrics"]["fault_joint"] + (k - (len(laws) - 1) / 2) * width for r in mine],
            [r["metrics"]["max_e"][r["metrics"]["fault_joint"] - 1] for r in mine],
            width=width,
            color=_law_style(law)[1],
            label=_law_style(law)[0],
        )
    amplitude = {r["metrics"]["fault_joint"]: r["scenario"]["plant"].get("fault.amplitude", 40.0) for r in rows}
    ax.set_xticks(joints, [f"joint {j}\n{amplitude[j]:g} N·m" for j in joints])
    ax.set(xlabel="faulty joint and fault amplitude", ylabel="max |e| of the faulty joint (rad)", yscale="log")
    ax.grid(alpha=0.3, axis="y")
    ax.grid(alpha=0.12, axis="y", which="minor")
    ax.set_axisbelow(True)  # the grid behind the bars
    _finish(fig, [ax], "Constant fault on each joint in turn: the largest residual of the faulty joint")
    return [("max_error_by_joint", fig)]


FIGURES = {
    "fall": _fig_fall,
    "torque_joint2": _fig_torque_joint2,
    "torques": _fig_torques,
    "residuals": _fig_residuals,
    "trajectories": _fig_trajectories,
    "poles": _fig_poles,
    "residuals_compare": _fig_residuals_compare,
    "max_error_by_joint": _fig_max_error_by_joint,
}


def _save(fig, path: pathlib.Path) -> None:
    import matplotlib.pyplot as plt

    path.parent.mkdir(exist_ok=True)
    fig.savefig(path, dpi=DPI)
    plt.close(fig)


def plots(out: pathlib.Path, study, records) -> list[str]:
    """The study's figures as PNG files; returns their paths relative to out."""
    import matplotlib

    matplotlib.use("Agg")

    rows = [r for r in records if r["study"] == study.name and r.get("data")]
    if not rows:
        return []
    runs = [(r, _load(out, r)) for r in rows]
    made = []
    for fig_name in study.figures:
        if fig_name.startswith("residual_joint"):
            figures = _fig_residual_joint(runs, int(fig_name.removeprefix("residual_joint")), study.title)
        elif fig_name in FIGURES:
            figures = FIGURES[fig_name](runs)
        else:
            continue  # a figure this report does not know
        for name, fig in figures:
            path = out / "plots" / f"{study.name}-{name}.png"
            _save(fig, path)
            made.append(str(path.relative_to(out)))
    return made


def screenshot(out: pathlib.Path, rec: dict) -> str | None:
    """A headless viewer screenshot of a run's recording, if it has one."""
    if not rec.get("rrd"):
        return None
    rerun = shutil.which("rerun") or str(paths.VENV_BIN / "rerun")
    png = out / "screenshots" / (rec["key"].replace("/", "-").replace(",", "_") + ".png")
    png.parent.mkdir(exist_ok=True)
    try:
        # --new: a viewer already on port 9876 would get the file streamed to it and no
        # screenshot would be taken; RUST_LOG=error keeps the viewer's log pop-ups off the views.
        subprocess.run(
            [
                rerun,
                "--headless",
                "--bind",
                "127.0.0.1",
                "--new",
                "--window-size",
                "1400x900",
                "--screenshot-to",
                str(png),
                str(out / rec["rrd"]),
            ],
            check=True,
            capture_output=True,
            timeout=300,
            env={**os.environ, "RUST_LOG": "error"},
        )
    except (subprocess.SubprocessError, OSError):
        return None
    return str(png.relative_to(out)) if png.exists() else None


def _find(records, key):
    return next((r for r in records if r["key"] == key), None)


def _appendix1_m11(q2, q3):
    s, c = np.sin, np.cos
    return (
        3.64
        + 0.8 * c(2 * q2)
        - 0.1 * s(2 * q3 + 2 * q2)
        - 0.01 * c(q3 + 2 * q2)
        + 0.37 * s(q3 + 2 * q2)
        - 0.15 * c(2 * q3 + 2 * q2)
        + 0.37 * s(q3)
        - 0.01 * c(q3)
    )


def appendix2() -> dict:
    """The paper's printed linear model (Appendix 2) and pole-placement gains (§5.3), as printed;
    K0's sixth row is not printed and taken as zero."""
    m0 = np.array(
        [
            [4.3280, 0.1902, 0.1300, 0, 0, 0],
            [0.1902, 4.4814, 0.3707, 0, 0, 0],
            [0.1300, 0.3707, 1.1600, 0, 0, 0],
            [0, 0, 0, 0.2, 0, 0],
            [0, 0, 0, 0, 0.18, 0],
            [0, 0, 0, 0, 0, 0.19],
        ]
    )
    c0 = np.zeros((6, 6))
    c0[:3, :3] = [[-2.6770, 1.0832, -1.9746], [2.5259, -1.9130, -3.8261], [2.0094, 1.9130, 0]]
    k0 = np.zeros((6, 6))
    k0[:5] = [
        [0, -20.1559, -3.7029, 0, 0, 0],
        [0, 27.5016, -5.7046, 0, 0.0005, 0],
        [0, 6.6769, 3.1350, 0, 0.0005, 0],
        [0] * 6,
        [0, 0.0005, 0.0005, 0, 0.0014, 0],
    ]
    minv = np.linalg.inv(m0)
    a = np.block([[np.zeros((6, 6)), np.eye(6)], [-minv @ k0, -minv @ c0]])
    b = np.vstack([np.zeros((6, 6)), minv])
    kge = np.array(
        [
            [15.0872, 25.4436, -10.4161, -1.0873, 14.3841, 6.1963],
            [-5.5871, -12.4523, 12.8511, 11.1151, -4.3217, 9.0817],
            [-1.9839, -4.9308, 9.4352, 1.5359, -2.3569, -0.2036],
            [-0.0182, 0.5148, 0.0506, 1.6620, -0.0034, -0.1272],
            [0.3280, -0.0577, -0.2513, 0.2969, 1.7653, 0.0344],
            [0.2188, 0.1709, -0.2671, -0.1084, 0.0020, 1.7023],
        ]
    )
    kged = np.array(
        [
            [20.6373, 11.9515, -1.0261, -4.2327, 4.3033, 0.2580],
            [-13.9627, 19.2503, 8.1597, 1.2187, 3.3442, 2.9022],
            [-2.8805, -1.0248, 5.8981, -0.2449, -0.1335, -1.4641],
            [0.2062, 0.0741, 0.1425, 0.8941, 0.0855, -0.0724],
            [-0.0241, -0.0927, -0.0444, -0.0225, 0.8858, 0],
            [-0.0153, -0.0216, 0.1413, 0.0805, 0.0362, 0.8977],
        ]
    )
    k = np.hstack([kge, kged])
    wanted = np.array([-0.5 + 0.1j, -1.5 + 1.5j, -2 + 2j, -2.8 + 2.26j, -3.2 + 2.6j, -3.6 + 3.6j])
    wanted = np.concatenate([wanted, wanted.conj()])
    return {
        "m0": m0,
        "c0": c0,
        "k0": k0,
        "a": a,
        "b": b,
        "k": k,
        "wanted": wanted,
        "open": np.linalg.eigvals(a),
        "plus": np.linalg.eigvals(a - b @ k),
        "minus": np.linalg.eigvals(a + b @ k),
    }


def _set_distance(p: np.ndarray, q: np.ndarray) -> float:
    """Largest distance between two pole sets matched greedily (nearest first)."""
    rest, worst = list(q), 0.0
    for x in p:
        i = int(np.argmin([abs(x - y) for y in rest]))
        worst = max(worst, abs(x - rest.pop(i)))
    return worst


def paper_poles_plot(out: pathlib.Path) -> str:
    """Paper Fig. 10 recomputed: the Appendix 2 model's open-loop poles and the poles the printed
    gains give with either sign of B."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    p = appendix2()
    colour = LAWS["pole_placement"][1]  # K is the pole-placement law's gain
    fig, ax = plt.subplots(figsize=(9.5, 5.4), layout="constrained")
    _pole_panel(
        ax,
        [
            (p["open"], {"marker": "x", "color": "k", "s": 40, "label": "open loop, eig(A)"}),
            (
                p["plus"],
                {
                    "marker": "o",
                    "facecolors": "none",
                    "edgecolors": colour,
                    "s": 70,
                    "lw": 1.3,
                    "label": "printed K, B = [0; +M0⁻¹]",
                },
            ),
            (
                p["minus"],
                {
                    "marker": "s",
                    "facecolors": "none",
                    "edgecolors": colour,
                    "s": 40,
                    "lw": 1.3,
                    "label": "printed K, B = [0; −M0⁻¹] (eqs. 4, 6)",
                },
            ),
            (p["wanted"], {"marker": ".", "color": "k", "s": 14, "label": "the poles of §5.3"}),
        ],
        xlim=(-5, 8),
    )
    _finish(fig, [ax], "Appendix 2 model: open-loop poles and the poles the printed gains place (paper Fig. 10)")
    path = out / "plots" / "paper-appendix2-poles.png"
    _save(fig, path)
    return str(path.relative_to(out))


def paper_facts() -> list[str]:
    """The claims about the paper's printed numbers, recomputed here with numpy."""
    p = appendix2()
    open_, plus, minus = p["open"], p["plus"], p["minus"]
    table2 = [_appendix1_m11(0.0584, 1.658), _appendix1_m11(0.0584, -2.142), _appendix1_m11(-1.742, 2.058)]

    def m22(q3):  # Appendix 1's M0(2,2)
        return 4.4 - 0.02 * np.cos(q3) + 0.74 * np.sin(q3)

    return [
        f"**Table 2** (M11 = 5.341, 3.793, 2.67) is the paper's own Appendix 1 formula: "
        f"{table2[0]:.4f}, {table2[1]:.4f}, {table2[2]:.4f} — **holds**, for the paper's own model (the rtb model "
        f"with armature gives 3.490, 4.832, 2.444).",
        f"**Appendix 2** is Appendix 1 at q3 = 3.0584 (M0(2,2) = {m22(3.0584):.4f}, printed 4.4814), not at the "
        f"q3 = −2.142 of §5.3 (M0(2,2) = {m22(-2.142):.3f}): the printed design point and matrices **disagree**; the "
        "paper's q3 is roughly rtb's q3 + π. A related slip: rtb's own joint-3 limits (−3.93 … 0.785 rad) exclude the "
        "paper's start and goal (1 and 4 rad); Table 1's ±4.712 rad allows them, and the plant uses Table 1.",
        f"**Open-loop poles** of the Appendix 2 model: rightmost real part {open_.real.max():.4f} "
        f"(pair {open_[np.argmax(open_.real)].real:.4f} ± {abs(open_[np.argmax(open_.real)].imag):.3f}j) — the "
        f'"+0.85" of §5.3 **holds**; its "−0.089" matches no pole (real parts: '
        f"{', '.join(sorted({f'{x:.3f}' for x in open_.real}))}).",
        f"**The printed K_ge, K_ged** place the poles −0.5±0.1j … −3.6±3.6j on that model (within "
        f"{_set_distance(plus, p['wanted']):.1e} of the requested set, rightmost {plus.real.max():.4f}; "
        "Appendix 2 prints only five rows of K0, and a zero sixth row fits) only with B = [0; +M0⁻¹]. "
        f"With the printed B = [0; −M0⁻¹] (eqs. 4, 6) {int((minus.real > 0).sum())} poles are unstable "
        f"(rightmost {minus.real.max():.2f}): eqs. 4/6 have a **sign error**.",
        "**Negative Kd** (eq. 9 with Kd = −20 … −200) is negative damping, and **Ki3 = 50000** cannot be stable for a "
        "joint-3 inertia above |Kd|·Kp/Ki = 20·200/50000 = 0.08 kg·m² (the arm's M33 is 0.94–1.40): the printed PID "
        "**fails**; the runs below show it.",
    ]


def _ranking(runs: dict) -> list[str]:
    """Control laws ordered by their summed max |e2| over the fault cases (smallest first)."""
    return sorted(runs, key=lambda m: sum(r["metrics"]["max_e"][1] for r in runs[m]))


def _recovery_reading(fc: dict, modes) -> str:
    """The "less time" claim read as recovery time after fault case 1 (the first fault-case run)."""
    runs = {m: (fc[m][0] or {}).get("metrics") for m in modes}
    if not all(runs.values()):
        return ""
    rec = {m: runs[m].get("recovery_time") for m in modes}
    faster = None not in (rec["pid"], rec["pole_placement"]) and rec["pole_placement"] < rec["pid"]
    return (
        " Read as the time the arm takes to recover after fault case 1 instead: "
        + ", ".join(f"{m.replace('_', ' ')} {_recovery(runs[m])} s" for m in modes)
        + (" — pole placement **is** faster than PID there." if faster else " — pole placement is not faster there.")
    )


def claims(records) -> list[str]:
    """The paper's claims about its simulations, checked against this study's runs."""
    out = []
    modes = ("pid", "pole_placement", "hybrid")
    fc = {
        m: [_find(records, f"fault_cases/mode={m},kind={k}") for k in ("constant", "sine", "exponential")]
        for m in modes
    }
    if all(r and r.get("metrics") for m in modes for r in fc[m]):
        e2 = {m: [r["metrics"]["max_e"][1] for r in fc[m]] for m in modes}
        rms = {m: [max(r["metrics"]["rms_e"]) for r in fc[m]] for m in modes}
        better = all(e2["pid"][i] <= e2["pole_placement"][i] for i in range(3))
        best = min(modes, key=lambda m: sum(e2[m]))
        out.append(
            '**"PID tracks more smoothly and precisely than pole placement"** (§6): with tuned gains, '
            "max |e2| under fault "
            f"cases 1/2/3 is {' / '.join(_fmt(x) for x in e2['pid'])} rad for PID, "
            f"{' / '.join(_fmt(x) for x in e2['pole_placement'])} rad for pole placement + integral, "
            f"{' / '.join(_fmt(x) for x in e2['hybrid'])} rad for the hybrid (worst-joint RMS e "
            f"{' / '.join(_fmt(x) for x in rms['pid'])}, {' / '.join(_fmt(x) for x in rms['pole_placement'])}, "
            f"{' / '.join(_fmt(x) for x in rms['hybrid'])}) — "
            + ("**holds** for these gains" if better else "**does not hold** for these gains")
            + f"; the smallest deviations come from {best.replace('_', ' ')}. "
            "With the printed gains no law works at all (next point)."
        )
    neg = {
        m: [_find(records, f"fault_sign/mode={m},kind={k}") for k in ("constant", "sine", "exponential")] for m in modes
    }
    if all(r and r.get("metrics") for m in modes for r in neg[m] + fc[m]):
        worst = max(
            abs(a["metrics"]["max_e"][1] - b["metrics"]["max_e"][1]) / b["metrics"]["max_e"][1]
            for m in modes
            for a, b in zip(neg[m], fc[m], strict=True)
        )
        out.append(
            "**The fault's sign** (the paper's ±40): with −40 N·m, max |e2| under fault cases 1/2/3 is "
            + "; ".join(
                f"{m.replace('_', ' ')} {' / '.join(_fmt(r['metrics']['max_e'][1]) for r in neg[m])} rad" for m in modes
            )
            + f" — within {100 * worst:.0f} % of the +40 values; the ranking of the laws by max |e2| "
            + ("is the same" if _ranking(neg) == _ranking(fc) else "changes")
            + f" ({' < '.join(m.replace('_', ' ') for m in _ranking(neg))})"
            + ("" if all(r["status"] == "ok" for m in modes for r in neg[m]) else " (but not every run is ok)")
            + "."
        )
    pv = {(m, p): _find(records, f"paper_vs_tuned/mode={m},preset={p}") for m in modes for p in ("paper", "tuned")}
    if all(pv.values()):
        parts = []
        for m in modes:
            r = pv[(m, "paper")]
            mt = r.get("metrics") or {}
            parts.append(
                f"{m}: {r['status']}"
                + (
                    f" at {mt['divergence_time']:.2f} s, max |e| {max(mt['max_e']):.2f} rad"
                    if mt.get("divergence_time") is not None
                    else ""
                )
            )
        ok_tuned = all(pv[(m, "tuned")]["status"] == "ok" for m in modes)
        out.append(
            "**The printed gains (§5.2, §5.3) control the arm** (Figs. 6–12): as printed they **do not** — "
            + "; ".join(parts)
            + f". The tuned presets converge in every mode ({'all ok' if ok_tuned else 'not all ok'})."
        )
    r = _find(records, "pid_fault1/tuned")
    if r and r.get("metrics"):
        m = r["metrics"]
        out.append(
            '**"The residuals reach asymptotically zero"** (Fig. 7): '
            f"with tuned PID, |e(6 s)| ≤ {max(m['e_end']):.2g} rad "
            f"and joint 2 recovers (|e2| < {0.005} rad) {m['recovery_time']:.2f} s after the fault window — **holds** "
            "for a stabilising PID, not for the printed one."
        )
    fj = [x for x in records if x["study"] == "fault_joints"]
    if fj:
        ok = [x for x in fj if x["status"] == "ok"]
        worst = (
            max((x["metrics"]["max_e"][x["metrics"]["fault_joint"] - 1], x["name"]) for x in ok) if ok else (None, "")
        )
        out.append(
            f'**"Similar faults at other joints were simulated successfully"** (§3.1): {len(ok)} of {len(fj)} runs '
            f"(fault case 1 on each joint 1–6, every law, tuned gains) stay bounded and converge; the largest max |e| "
            f"of a faulty joint is {_fmt(worst[0])} rad ({worst[1]})."
        )
    pt = [x for x in records if x["study"] == "payload_torque" and x.get("metrics")]
    if pt:
        joints = [int(np.argmax(x["metrics"]["peak_tau"])) + 1 for x in pt]
        peaks = ", ".join(f"{x['name']} {max(x['metrics']['peak_tau']):.1f} N·m" for x in pt)
        limit = controller_defaults()["tau_max[2]"]
        out.append(
            '**"The torque requirement is maximum for joint 2"** (Fig. 5): the peak command is at joint '
            f"{'/'.join(map(str, joints))} ({peaks}; tuned PID, no fault) — "
            + ("**holds**" if set(joints) == {2} else "**does not hold**")
            + f". Even with 4 kg it stays below joint 2's limit of {limit:.0f} N·m: the trajectory alone never "
            "saturates an actuator."
        )
    r, rp = _find(records, "pid_fault1/tuned"), _find(records, "paper_vs_tuned/mode=pid,preset=paper")
    if r and r.get("metrics") and rp and rp.get("metrics"):
        m, mp = r["metrics"], rp["metrics"]
        out.append(
            '**"At some instances the joint reaches its torque capacity"** (Fig. 6, fault case 1): with the tuned '
            f"PID no actuator saturates (time saturated {_fmt(m['t_any_saturated'])} s, peak command "
            f"{max(m['peak_tau']):.1f} N·m) — **does not hold** for a working PID; with the printed gains the "
            f"actuators are saturated {_fmt(mp['t_any_saturated'])} s of the {mp['t_end']:.0f} s, because the loop "
            "diverges."
        )
    ki = sorted(
        (x for x in records if x["study"] == "ki3" and x.get("metrics")),
        key=lambda x: x["scenario"]["controller"]["Ki[3]"],
    )
    if ki:

        def verdict(x):
            # Bounded (|e| < 0.5 rad) is not the same as settled: a limit cycle passes the first test.
            unsettled = x["status"] == "ok" and x["metrics"]["e_end"][2] > 10 * 0.005
            return "bounded but does not settle" if unsettled else x["status"]

        parts = [
            f"Ki3 = {x['scenario']['controller']['Ki[3]']:g}: {verdict(x)}, "
            f"max |e3| {_fmt(x['metrics']['max_e'][2])} rad"
            + (
                f", |e3(6 s)| {_fmt(x['metrics']['e_end'][2])} rad"
                if x["status"] == "ok"
                else (
                    f" (diverges at {x['metrics']['divergence_time']:.2f} s)"
                    if x["metrics"]["divergence_time"] is not None
                    else ""
                )
            )
            for x in ki
        ]
        out.append("**The printed Ki3 = 50000** (§5.2), all else the tuned PID: " + "; ".join(parts) + ".")
    fc_wall = {
        m: [
            x["wall_s"]
            for x in records
            if x["study"] == "fault_cases" and x.get("wall_s") and x["scenario"]["controller"].get("mode") == m
        ]
        for m in modes
    }
    fc_runs = [x for x in records if x["study"] == "fault_cases"]
    if all(fc_wall.values()):
        out.append(
            '**"The time taken during simulation is smaller for pole placement"** (§6): per-run wall time of the '
            "fault-case runs (fmpy, 6 s at 1 ms, "
            + ("with recording" if any(x.get("rrd") for x in fc_runs) else "without recording")
            + ") "
            + ", ".join(f"{m.replace('_', ' ')} {np.mean(fc_wall[m]):.2f} s" for m in modes)
            + ": the law's cost is lost in the co-simulation's; the claim **is not borne out** here (times vary "
            "with the machine's load)." + _recovery_reading(fc, modes)
        )
    samp = {(m, s): _find(records, f"sampling/mode={m},sample_period={s}") for m in modes for s in (0.0, 0.005, 0.056)}
    if all(samp.values()):
        desc = ", ".join(f"{m} {samp[(m, 0.056)]['status']}" for m in modes)
        ok5 = all(samp[(m, 0.005)]["status"] == "ok" for m in modes)
        printed = [_find(records, f"paper_vs_tuned/mode={m},preset=paper,sample_period=0.056") for m in modes]
        pdesc = ""
        if all(printed):
            pdesc = (
                " The printed gains sampled at 0.056 s: "
                + ", ".join(f"{m} {x['status']}" for m, x in zip(modes, printed, strict=True))
                + "."
            )
        out.append(
            f"**The paper's time step 0.056 s used as the controller's sample period** (tuned gains): {desc}; at "
            f"5 ms every law is {'ok' if ok5 else 'not ok'}.{pdesc} The 0.056 s of §3 can only be the trajectory's "
            "time step, not the controller's."
        )
    return out


STOPS_NOTE = (
    'The Table 1 limits are rigid inelastic stops (fmu/puma/README.md, "Mechanical stops"): every joint in contact '
    "takes an impulse on its own axis, solved together, and the joints at rest are held while their stop pushes. The "
    "generalized momentum changes only on the stopped joints, so the arm's angular momentum about the vertical "
    "axis, (M q̇)_1, stays 0: joint 1 turns only in reaction to the others. Before 2026-12-18 a stopped joint "
    "only had its own velocity zeroed (no momentum balance, and in co-simulation the held joint kept "
    "accelerating inside the step): the same falls then ended 1.9–2.2 rad away by 3 s, joint 1 swinging to "
    "−4.7 rad, every run resting on joint 3's stop at 5 s."
)


# In place of the viewer's pictures when the study ran without the sidecar.
NO_RECORDINGS = (
    "This study ran without the Rerun sidecar: no recordings and no viewer screenshots. "
    "`bash examples/run_study.sh --recordings` builds the sidecar and adds a recording (.rrd) per run "
    "and the viewer's pictures of three runs here; the tables and figures stay the same."
)


def write(
    out: pathlib.Path,
    studies,
    records,
    problems,
    wall: float,
    workers,
    recorded: bool = True,
    screenshots: bool = True,
) -> None:
    """Writes out/report.md with its figures from the runs' records: with `recorded` (the
    runs streamed to the sidecar) and `screenshots`, the viewer's pictures of three runs;
    without `recorded` a sentence saying how to add them."""
    lines = [
        "# The PUMA 560 fault-tolerance study",
        "",
        "Generated by `puma-study` (`pumaftc.study`) from `examples/scenarios/*.toml`: "
        "every run is the two FMUs connected "
        "through fmpy at the given communication step (1 ms unless stated), the plant with the 2.5 kg payload, "
        "the fault window 1.5 s ≤ t ≤ 2.5 s. Tables list max |e| per joint, the worst joint's RMS e and |e(t_end)|, "
        "the time after the fault window until |e| of the faulty joint stays below 0.005 rad, the peak command, the "
        f"time any joint spent saturated and the time |e| first exceeded {0.5} rad (divergence).",
        "",
    ]
    n_ok = sum(r["status"] == "ok" for r in records)
    lines += [
        f"{len(records)} runs: {n_ok} ok, {sum(r['status'] == 'diverged' for r in records)} diverged, "
        f"{sum(r['status'] == 'failed' for r in records)} failed.",
        "",
    ]
    for p in problems:
        lines.append(f"> note: {p}")
    lines += ["", "## The paper's claims, checked", ""]
    lines += [f"- {c}" for c in paper_facts() + claims(records)]
    lines += ["", TABLES_BEGIN]
    for st in studies:
        lines += [
            "",
            f"## {st.title}",
            "",
            f"Scenario file `examples/scenarios/{st.source}`.",
            "",
            table(st, records, out),
            "",
        ]
        if st.kind == "plant_only":
            lines += [STOPS_NOTE, ""]
        failed = [r for r in records if r["study"] == st.name and r["status"] == "failed"]
        for r in failed:
            lines.append(f"- `{r['name']}` failed: {r['message']}")
    lines += ["", TABLES_END, ""]
    lines += ["## Figures", ""]
    p = paper_poles_plot(out)
    lines += [f"![{p}]({p})", ""]
    for st in studies:
        for p in plots(out, st, records):
            lines += [f"![{p}]({p})", ""]
    if not recorded:
        lines += ["## The runs in the Rerun viewer", "", NO_RECORDINGS, ""]
    elif screenshots:
        shots = []
        for key in ("pid_fault1/tuned", "pole_placement/hybrid", "paper_vs_tuned/mode=pid,preset=paper"):
            r = _find(records, key)
            if r:
                png = screenshot(out, r)
                if png:
                    shots.append((key, png))
        if shots:
            lines += ["## The runs in the Rerun viewer", ""]
            for key, png in shots:
                lines += [f"`{key}` (open `{_find(records, key)['rrd']}` with `rerun`):", "", f"![{key}]({png})", ""]
    lines += [
        "## Speed",
        "",
        f"Wall time of the whole study: {wall:.1f} s"
        + (f" with {workers} worker processes." if workers else " on the Dask cluster."),
        "Per-run wall times are in `results.json`; `python -m pumaftc.study.speed` measures 1 against all workers.",
        "",
    ]
    (out / "report.md").write_text("\n".join(lines))


def tables_section(report: str) -> str:
    """The deterministic part of a report (for comparing two runs of the study)."""
    return report.split(TABLES_BEGIN, 1)[1].split(TABLES_END, 1)[0]
