"""The envelope's figures, one per question, each readable at 100 %:

- `map.png`: law × joint maps of the critical values, a panel per fault shape, at the
  headline's payload and sign (each map cell says its value or its status);
- `payload.png`: the critical value against the payload, a panel per joint, a line per law
  (headline shape and sign);
- `sign.png`: the critical value of +A against −A, a panel per joint, a pair of bars per law
  (headline shape and payload).

A panel without a single value (loss with the negative sign, a shape every cell of which fails
at start) is left out, and said so under the figure's title; a figure whose question the
campaign does not ask (no payload or sign axis) is not drawn.
"""

from __future__ import annotations

import pathlib

import numpy as np

from .report import LAW_COLORS, at_resolution

SIGN = "plant.fault.sign"


def _labels(c, axis):
    return [label for a, vals in c.axes if a == axis for label, _ in vals]


def payload_axis(c) -> str | None:
    """The axis that sets plant.payload, if any."""
    for axis, values in c.axes:
        if any("plant.payload" in p for _, p in values):
            return axis
    return None


def _value(o):
    """(number or None, short text) of a cell's outcome."""
    st = o.get("status")
    if st == "boundary":
        return o["critical"], at_resolution(o["critical"], o["search"].lattice.resolution)
    if st == "whole_range":
        return o["search"].lattice.hi, "whole\nrange"
    if st == "non_monotone":
        return o.get("critical"), "non-\nmonotone"
    return None, {"fails_at_start": "fails\nat start", "baseline_fails": "baseline\nfails"}.get(st, "n/a")


def _pick(c, outcomes, fixed: dict) -> dict:
    """(row label, column label) -> outcome, of the cells with the `fixed` labels."""
    return {
        (o["cell"].labels.get(c.rows), o["cell"].labels.get(c.columns)): o
        for o in outcomes
        if all(o["cell"].labels.get(a) == v for a, v in fixed.items())
    }


def figures(out: pathlib.Path, c, outcomes) -> list[tuple[str, str]]:
    """Writes the figures into out/plots/; [(caption, path relative to out)]."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plt.rcParams.update({"font.size": 11, "axes.titlesize": 12})
    laws, joints = _labels(c, c.rows), _labels(c, c.columns)
    others = [a for a, _ in c.axes if a not in (c.rows, c.columns)]
    pay = payload_axis(c)
    shape_axes = [a for a in others if a not in (SIGN, pay)]
    shape = shape_axes[0] if shape_axes else None
    head = {a: c.headline.get(a, _labels(c, a)[0]) for a in others}
    done = []
    plots = out / "plots"
    plots.mkdir(parents=True, exist_ok=True)
    unit = "N·m"

    # 1. The map: a panel per shape.
    shapes = _labels(c, shape) if shape else [None]
    panels, skipped = [], []
    for s in shapes:
        fixed = {a: v for a, v in head.items() if a != shape} | ({shape: s} if shape else {})
        table = _pick(c, outcomes, fixed)
        if any(_value(o)[0] is not None for o in table.values()):
            panels.append((s, table))
        else:
            skipped.append(s)
    if panels:
        ncol = min(3, len(panels))
        nrow = -(-len(panels) // ncol)
        w, h = 0.85 * len(joints) + 1.9, 0.62 * len(laws) + 1.3
        # At least wide enough for the two-line title.
        fig, axes = plt.subplots(nrow, ncol, figsize=(max(w * ncol, 9.0), h * nrow + 0.9), squeeze=False)
        for k, (s, table) in enumerate(panels):
            ax = axes[k // ncol][k % ncol]
            frac = np.full((len(laws), len(joints)), np.nan)
            for i, law in enumerate(laws):
                for j, jt in enumerate(joints):
                    o = table.get((law, jt))
                    if o is None or "search" not in o:
                        text = "–"
                    else:
                        v, text = _value(o)
                        lat = o["search"].lattice
                        if v is not None:
                            frac[i, j] = (v - lat.lo) / (lat.hi - lat.lo)
                    dark = not np.isnan(frac[i, j]) and frac[i, j] > 0.6
                    ax.text(
                        j,
                        i,
                        text,
                        ha="center",
                        va="center",
                        fontsize=9 if "\n" in text else 10,
                        color="white" if dark else "black",
                    )
            ax.imshow(frac, cmap="YlGn", vmin=0, vmax=1, aspect="auto")
            ax.set_xticks(range(len(joints)), [f"j{j}" for j in joints])
            ax.set_yticks(range(len(laws)), laws)
            stuck = any(o.get("axis") == "plant.fault.stuck_offset" for o in table.values())
            name = f"{shape.split('.')[-1]} = {s}" if shape else "every cell"
            ax.set_title(name + (" (offset from h)" if stuck else ""))
        for k in range(len(panels), nrow * ncol):
            axes[k // ncol][k % ncol].set_visible(False)
        fixed_text = ", ".join(f"{a.split('.')[-1]} = {v}" for a, v in head.items() if a != shape)
        title = f"Critical fault ({unit}; loss: lost fraction) per law and joint" + (
            f", {fixed_text}" if fixed_text else ""
        )
        if skipped:
            title += f"\n(no value at all, left out: {', '.join(map(str, skipped))}); colour: critical / searched range"
        else:
            title += "\ncolour: critical value / searched range"
        fig.suptitle(title, fontsize=12)
        fig.tight_layout()
        path = plots / "map.png"
        fig.savefig(path, dpi=100)
        plt.close(fig)
        done.append(("critical values per law and joint, per fault shape", str(path.relative_to(out))))

    def per_joint(axis, draw, name, caption, ylabel):
        values = _labels(c, axis)
        if axis is None or len(values) < 2:
            return
        used = [jt for jt in joints if draw(None, jt, dry=True)]
        if not used:
            return
        ncol = min(3, len(used))
        nrow = -(-len(used) // ncol)
        fig, axes = plt.subplots(nrow, ncol, figsize=(max(4.2 * ncol, 7.0), 3.0 * nrow + 1.2), squeeze=False)
        for k, jt in enumerate(used):
            ax = axes[k // ncol][k % ncol]
            draw(ax, jt)
            ax.set_title(f"joint {jt}")
            ax.grid(alpha=0.3)
            if k % ncol == 0:
                ax.set_ylabel(ylabel)
        for k in range(len(used), nrow * ncol):
            axes[k // ncol][k % ncol].set_visible(False)
        handles = [
            plt.Line2D([], [], color=LAW_COLORS.get(law, f"C{i}"), lw=2, ls=("-", "--", ":", "-.")[i % 4], label=law)
            for i, law in enumerate(laws)
        ]
        top = 1 - 0.85 / (3.0 * nrow + 1.2)  # the title and the legend above the panels
        fig.suptitle(caption, fontsize=12, y=0.995)
        fig.legend(
            handles=handles, loc="upper center", bbox_to_anchor=(0.5, 1 - 0.4 / (3.0 * nrow + 1.2)), ncol=len(laws)
        )
        fig.tight_layout(rect=(0, 0, 1, top))
        path = plots / name
        fig.savefig(path, dpi=100)
        plt.close(fig)
        done.append((caption, str(path.relative_to(out))))

    # 2. The payload.
    def draw_payload(ax, jt, dry=False):
        values = _labels(c, pay)
        any_value = False
        for i, law in enumerate(laws):
            ys = []
            for pv in values:
                fixed = {a: v for a, v in head.items() if a != pay} | {pay: pv}
                o = _pick(c, outcomes, fixed).get((law, jt))
                ys.append(np.nan if o is None or "search" not in o else (_value(o)[0] or np.nan))
            any_value |= not all(np.isnan(ys))
            if not dry:  # markers and dashes differ, so that equal lines stay visible
                style = ("o-", "s--", "^:", "D-.")[i % 4]
                ax.plot(values, ys, style, color=LAW_COLORS.get(law, f"C{i}"), lw=2, ms=8 - 2 * (i % 3))
        if not dry:
            ax.set_xlabel("payload (kg)")
        return any_value

    fixed_text = ", ".join(f"{a.split('.')[-1]} = {v}" for a, v in head.items() if a != pay)
    per_joint(
        pay,
        draw_payload,
        "payload.png",
        "Critical fault against the payload" + (f" ({fixed_text})" if fixed_text else ""),
        f"critical ({unit})",
    )

    # 3. The sign.
    def draw_sign(ax, jt, dry=False):
        signs = _labels(c, SIGN)
        width = 0.8 / len(signs)
        any_value = False
        for i, law in enumerate(laws):
            for k, sv in enumerate(signs):
                fixed = {a: v for a, v in head.items() if a != SIGN} | {SIGN: sv}
                o = _pick(c, outcomes, fixed).get((law, jt))
                v = None if o is None or "search" not in o else _value(o)[0]
                any_value |= v is not None
                if not dry and v is not None:
                    ax.bar(
                        i + (k - (len(signs) - 1) / 2) * width,
                        v,
                        width=width,
                        color=LAW_COLORS.get(law, f"C{i}"),
                        alpha=1.0 if k == 0 else 0.45,
                        hatch=None if k == 0 else "//",
                    )
        if not dry:
            ax.set_xticks(range(len(laws)), [law.replace("_", "\n") for law in laws])
        return any_value

    fixed_text = ", ".join(f"{a.split('.')[-1]} = {v}" for a, v in head.items() if a != SIGN)
    per_joint(
        SIGN if SIGN in others else None,
        draw_sign,
        "sign.png",
        "Critical fault for +A (solid) and −A (hatched)" + (f" ({fixed_text})" if fixed_text else ""),
        f"critical |A| ({unit})",
    )
    return done
