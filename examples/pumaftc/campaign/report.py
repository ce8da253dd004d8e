"""report.md of a campaign: the headline envelope table (with links to the recordings of the
runs just past the boundary), the ratios between the laws, every cell's table, the plots, the
Monte Carlo pass probabilities, the search's cost against the brute-force grid, and the fmpy
check."""

from __future__ import annotations

import pathlib
from collections import defaultdict
from itertools import pairwise

import numpy as np

from .search import wilson

LAW_COLORS = {"pid": "#1f77b4", "pole_placement": "#d62728", "hybrid": "#2ca02c"}


def _fmt(x, digits=3) -> str:
    if x is None:
        return "–"
    return f"{x:.{digits}g}"


def at_resolution(x: float, resolution: float) -> str:
    """A value of a searched axis to its lattice's resolution: as many decimals as the
    resolution has (0.25 -> 183.25, 0.005 -> 0.345, 2 -> 104), never fewer digits than it
    resolves."""
    decimals = 0
    while decimals < 9 and abs(resolution * 10**decimals - round(resolution * 10**decimals)) > 1e-9:
        decimals += 1
    return f"{x:.{decimals}f}"


def _entry(o: dict, unit: str, link: str | None = None) -> str:
    """One cell of an envelope table (values to the search's resolution)."""
    st = o.get("status")
    if st == "not_applicable":
        return "n/a"
    if st == "baseline_fails":
        b = o.get("baseline", {})
        worst = b.get("worst_error")
        return f"baseline fails ({b.get('verdict')}" + (f", worst {worst:.3g} rad)" if worst is not None else ")")
    lat = o["search"].lattice

    def v(x):
        return at_resolution(x, lat.resolution)

    if st == "whole_range":
        text = f"> {v(lat.hi)} (whole range)"
    elif st == "fails_at_start":
        text = f"fails at {v(lat.lo)}"
    elif st == "non_monotone":
        text = "non-monotone: tolerated " + " ∪ ".join(f"[{v(a)}, {v(b)}]" for a, b in o["tolerated"])
    else:
        text = v(o["critical"])
    if link:
        text += f" ([rrd]({link}))"
    return text


def _unit(axis: str) -> str:
    return {
        "plant.fault.amplitude": "N·m (|A|; fraction for loss)",
        "plant.fault.duration": "s",
        "plant.fault.stuck_offset": "N·m from the torque that tracks the reference at the onset, on the sign's side",
    }.get(axis, "")


def envelope_tables(c, outcomes, recordings) -> list[str]:
    """The envelope tables (Markdown lines): per combination of the other axes, rows × columns of critical values."""
    rows_axis, cols_axis = c.rows, c.columns
    others = [a for a, _ in c.axes if a not in (rows_axis, cols_axis)]
    groups = defaultdict(list)
    for o in outcomes:
        groups[tuple((a, o["cell"].labels.get(a)) for a in others)].append(o)
    row_values = [label for a, vals in c.axes if a == rows_axis for label, _ in vals]
    col_values = [label for a, vals in c.axes if a == cols_axis for label, _ in vals]
    lines = []
    for key, group in groups.items():
        title = ", ".join(f"{a.split('.')[-1]} = {v}" for a, v in key) or "every cell"
        headline = all(dict(key).get(k, v) == v for k, v in c.headline.items()) and bool(c.headline)
        axis = next((o.get("axis") for o in group if o.get("axis")), "")
        lines += [
            f"#### {title}{' (headline)' if headline else ''}",
            "",
            f"Critical value of {axis or 'the searched axis'} ({_unit(axis)}): the smallest that breaks the criterion.",
            "",
        ]
        lines.append(
            f"| {rows_axis.split('.')[-1]} | "
            + " | ".join(f"{cols_axis.split('.')[-1]} {v}" for v in col_values)
            + " |"
        )
        lines.append("| --- |" + " --- |" * len(col_values))
        table = {(o["cell"].labels.get(rows_axis), o["cell"].labels.get(cols_axis)): o for o in group}
        for r in row_values:
            cells = []
            for col in col_values:
                o = table.get((r, col))
                cells.append("–" if o is None else _entry(o, "", recordings.get(o["cell"].id)))
            lines.append(f"| {r} | " + " | ".join(cells) + " |")
        lines.append("")
    return lines


def baseline_and_payload(c, outcomes) -> list[str]:
    """What "baseline fails" means here, and what the payload axis is (design payload =
    carried payload, or a mismatch between them)."""
    lines = []
    failing = [o for o in outcomes if o.get("status") == "baseline_fails"]
    if any("baseline" in o for o in outcomes):
        lines += [
            f"Every searched cell's fault-free baseline ran first (judged by the cell's fault window): "
            f"{len(failing)} break the criterion without any fault and are reported as *baseline fails* "
            "(with the baseline's verdict and worst |e|), apart from *fails at start* (the smallest fault "
            "of the range breaks it, the baseline does not).",
            "",
        ]
    for axis, values in c.axes:
        sets = [p for _, p in values if "plant.payload" in p]
        if not sets:
            continue
        designed = all(p.get("controller.payload") == p["plant.payload"] for p in sets)
        if designed:
            lines += [
                f"Payload (axis {axis}): the controller is designed for the payload it carries "
                "(controller.payload = plant.payload in every value).",
                "",
            ]
        else:
            fixed = c.fixed.get("controller.payload", c.parameters["controller"].get("payload"))
            design = getattr(fixed, "start", fixed)
            lines += [
                f"Payload (axis {axis}): the plant carries the axis's payload, the controller is designed "
                f"for {design} kg whatever it carries: the axis is the mismatch between design and actual "
                "payload.",
                "",
            ]
    return lines


def stuck_values(c, outcomes) -> list[str]:
    """Per law and joint (and every other axis but the sign): the interval of stuck torques
    tolerated, [h − d₋, h + d₊] around h, the torque that tracks the reference at the onset,
    from the last tolerated offsets of the −1 and +1 cells."""
    from .engine import hold_torque

    stuck = [o for o in outcomes if o.get("axis") == "plant.fault.stuck_offset"]
    if not stuck:
        return []
    groups = defaultdict(dict)
    for o in stuck:
        labels = o["cell"].labels
        rest = tuple((a, v) for a, v in labels.items() if a not in (c.rows, c.columns, "plant.fault.sign"))
        sign = int(float(o["cell"].params.get("plant.fault.sign", 1)))
        groups[rest][(labels.get(c.rows), labels.get(c.columns), sign)] = o
    row_values = [label for a, vals in c.axes if a == c.rows for label, _ in vals]
    col_values = [label for a, vals in c.axes if a == c.columns for label, _ in vals]
    lines = [
        "### Stuck actuators: the stuck torques tolerated",
        "",
        "A stuck actuator delivers a constant torque instead of the command over the fault window. "
        "The search runs over the torque it is stuck at, outward from h, the torque that tracks the "
        "reference at the onset (`puma-cosim hold`), on both sides: each entry is the interval of "
        "stuck torques tolerated, [h − d₋, h + d₊] N·m, with h in parentheses.",
        "",
    ]
    for rest, table in groups.items():
        title = ", ".join(f"{a.split('.')[-1]} = {v}" for a, v in rest) or "every cell"
        lines += [f"#### {title}", ""]
        lines.append(
            f"| {c.rows.split('.')[-1]} | " + " | ".join(f"{c.columns.split('.')[-1]} {v}" for v in col_values) + " |"
        )
        lines.append("| --- |" + " --- |" * len(col_values))
        for r in row_values:
            cells = []
            for col in col_values:
                up, down = table.get((r, col, 1)), table.get((r, col, -1))
                if up is None and down is None:
                    cells.append("–")
                    continue
                o = up or down
                if o.get("status") == "baseline_fails":
                    cells.append("baseline fails")
                    continue
                h = hold_torque(c, o["cell"].params)
                res = o["search"].lattice.resolution

                def side(x, s):
                    if x is None:
                        return None
                    if x.get("status") == "whole_range":
                        return x["search"].lattice.hi
                    return x.get("last_tolerated")

                dp, dm = side(up, 1), side(down, -1)
                if dp is None and dm is None:
                    cells.append(f"none, not even h ({at_resolution(h, res)})")
                    continue
                lo = at_resolution(h - dm, res) if dm is not None else "?"
                hi = at_resolution(h + dp, res) if dp is not None else "?"
                cells.append(f"[{lo}, {hi}] ({at_resolution(h, res)})")
            lines.append(f"| {r} | " + " | ".join(cells) + " |")
        lines.append("")
    return lines


def ratios(c, outcomes) -> list[str]:
    """Critical value of each law over the first law's, per column, in the headline cells."""
    sel = [o for o in outcomes if all(o["cell"].labels.get(k) == v for k, v in c.headline.items())]
    laws = [label for a, vals in c.axes if a == c.rows for label, _ in vals]
    cols = [label for a, vals in c.axes if a == c.columns for label, _ in vals]
    if len(laws) < 2 or not sel:
        return []
    crit = {
        (o["cell"].labels.get(c.rows), o["cell"].labels.get(c.columns)): o.get("critical")
        for o in sel
        if o.get("status") == "boundary"
    }
    base = laws[0]
    lines = [
        f"Ratio of each law's critical value to {base}'s (> 1: it tolerates larger faults):",
        "",
        f"| law / {base} | " + " | ".join(f"{c.columns.split('.')[-1]} {v}" for v in cols) + " |",
        "| --- |" + " --- |" * len(cols),
    ]
    for law in laws[1:]:
        vals = []
        for col in cols:
            a, b = crit.get((law, col)), crit.get((base, col))
            vals.append(_fmt(a / b) if a is not None and b else "–")
        lines.append(f"| {law} | " + " | ".join(vals) + " |")
    return lines + [""]


def monte_carlo_section(out, c, outcomes) -> list[str]:
    """The Monte Carlo section (Markdown lines): pass probability per cell with its Wilson interval, and its plot."""
    lines = ["| cell | runs | passed | pass probability | 95 % Wilson interval |", "| --- | --- | --- | --- | --- |"]
    for d in outcomes:
        lo, hi = d["ci"]
        lines.append(
            f"| {d['cell'].id} | {d['n']} | {d['passed']} | {d['passed'] / d['n']:.3f} | [{lo:.3f}, {hi:.3f}] |"
        )
    lines.append("")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    amp = "plant.fault.amplitude"
    if all(amp in s[0] for d in outcomes for s in d["samples"]):
        fig, ax = plt.subplots(figsize=(7.5, 4))
        for d in outcomes:
            xs = np.array([abs(s[0][amp]) for s in d["samples"]])
            ok = np.array([s[1] for s in d["samples"]])
            edges = np.quantile(xs, np.linspace(0, 1, 9))
            centres, p, lo, hi = [], [], [], []
            for a, b in pairwise(edges):
                m = (xs >= a) & (xs <= b)
                if m.sum() == 0:
                    continue
                centres.append(xs[m].mean())
                p.append(ok[m].mean())
                w = wilson(int(ok[m].sum()), int(m.sum()))
                lo.append(w[0])
                hi.append(w[1])
            law = d["cell"].labels.get(c.rows, d["cell"].id)
            color = LAW_COLORS.get(law)
            ax.plot(centres, p, "o-", color=color, label=d["cell"].id)
            ax.fill_between(centres, lo, hi, color=color, alpha=0.15)
        ax.set(
            xlabel="|fault amplitude| (N·m)",
            ylabel="pass probability",
            ylim=(-0.02, 1.02),
            title="pass probability against the fault's size (bands: 95 % Wilson)",
        )
        ax.grid(alpha=0.3)
        ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize=8, frameon=False)
        fig.tight_layout()
        path = out / "plots" / "pass_probability.png"
        path.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(path, dpi=100)
        plt.close(fig)
        lines += [f"![pass probability]({path.relative_to(out)})", ""]
    return lines


def write(out: pathlib.Path, c, outcomes, dataset, summary, recordings) -> None:
    """Writes out/report.md (and its plots) of a finished campaign."""
    out.mkdir(parents=True, exist_ok=True)
    lines = [
        f"# {c.title}",
        "",
        f"Campaign `{c.path.name}` (mode {c.mode}, backend {c.backend}): {summary['runs']} runs in the dataset "
        f"({summary['ran']} run now, {summary['cached']} taken from it), {summary['wall_s']:.1f} s on "
        f"{summary['where']}. Criterion: |e| ≤ {c.criterion['max_error']} rad on every joint throughout, the "
        f"faulty joint back below {c.criterion['recovery_error']} rad within {c.criterion['recovery_time']} s "
        f"after the fault window and staying there, no divergence (|e| > {c.criterion['divergence_error']} "
        f"rad){', no position stop touched' if c.criterion['forbid_stops'] else ''}.",
        "",
    ]
    chk = summary["check"]
    lines += [
        f"fmpy check: {chk['checked']} of {chk['of']} runs re-run through fmpy; worst metric difference "
        f"{chk['worst']:.2e} (must be ≤ 1e-9)"
        + (
            f"; **{len(chk['mismatched'])} disagree**: {chk['mismatched'][:5]}"
            if chk["mismatched"]
            else ", every verdict the same"
        )
        + ".",
        "",
    ]
    if c.mode == "monte_carlo":
        lines += ["## Pass probability of random faults", ""] + monte_carlo_section(out, c, outcomes)
    else:
        searched = [o for o in outcomes if "search" in o]
        runs = sum(o["runs"] for o in searched)
        grid = sum(o["grid_runs"] for o in searched)
        counts = defaultdict(int)
        for o in outcomes:
            counts[o["status"]] += 1
        lines += [
            "## The envelope",
            "",
            f"{len(outcomes)} cells: "
            + ", ".join(f"{n} {k.replace('_', ' ')}" for k, n in sorted(counts.items()))
            + f". The searches took {runs} runs where the grid at the same resolution takes {grid} "
            f"({runs / max(1, grid):.3f} of it).",
            "",
        ]
        lines += baseline_and_payload(c, outcomes)
        lines += stuck_values(c, outcomes)
        if c.headline:
            lines += ["### Headline: " + ", ".join(f"{k.split('.')[-1]} = {v}" for k, v in c.headline.items()), ""]
            head = [o for o in outcomes if all(o["cell"].labels.get(k) == v for k, v in c.headline.items())]
            lines += envelope_tables(c, head, recordings)
            lines += ratios(c, outcomes)
        from .figures import figures

        for caption, p in figures(out, c, outcomes):
            lines += [f"![{caption}]({p})", ""]
        lines += ["### Every cell", ""] + envelope_tables(c, outcomes, recordings)
    (out / "report.md").write_text("\n".join(lines) + "\n")
