"""A sweep's figure: the measured quantity over one or two swept params (mean over the seeds, their range
as bars), beside the design model's prediction where there is one (eq. (3) for the climbing height); and
the sweep figures the reproduction report shows, each with the command that made it."""

from __future__ import annotations

import math

from flipwalker.protocol import DONE
from flipwalker.experiments.spec import Axis


def groups(rows: list, columns: list) -> dict:
    """{tuple of the columns' values: [rows]} in first-seen order."""
    out = {}
    for r in rows:
        out.setdefault(tuple(r[c] for c in columns), []).append(r)
    return out


def finite(values) -> list:
    return [v for v in values if v is not None and math.isfinite(v)]


def draw(path, rows: list, measure, x: Axis, series: Axis | None = None, title: str = "") -> None:
    """Write the figure as PNG: measure (experiments.spec.Measure) against x, one colour per value of `series`; the
    twin's points joined by solid lines, the design model's prediction (where there is one) dashed."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D

    fig, ax = plt.subplots(figsize=(8.5, 4.5))
    ran = [r for r in rows if r["status"] == "ok"]
    lines = groups(ran, [series.column]) if series is not None else {(None,): ran}
    keys, failed = [], False
    for i, ((value,), mine) in enumerate(lines.items()):
        color = plt.cm.viridis(i / max(1, len(lines) - 1)) if len(lines) > 1 else "C0"
        if series is not None:
            keys.append(Line2D([], [], color=color, lw=3, label=f"{series.label} = {value * series.factor:g} {series.unit}"))
        xs, ys, lo, hi, model, short = [], [], [], [], [], []
        for (xv,), at in sorted(groups(mine, [x.column]).items()):
            got = finite(r[measure.column] for r in at)
            if got and any(r["outcome"] != DONE for r in at):
                short.append((xv * x.factor, sum(got) / len(got) * measure.factor))
            if measure.prediction is not None:
                model.append((xv * x.factor, at[0][measure.prediction] * measure.factor))
            if got:
                mean = sum(got) / len(got)
                xs.append(xv * x.factor)
                ys.append(mean * measure.factor)
                lo.append(max(0.0, mean - min(got)) * measure.factor)
                hi.append(max(0.0, max(got) - mean) * measure.factor)
        if model:
            ax.plot(*zip(*model), "--", color=color)
        if xs:
            ax.errorbar(xs, ys, yerr=[lo, hi], fmt="o-", color=color, capsize=2)
        if short:
            ax.plot(*zip(*short), "x", color="red", ms=9, mew=2, zorder=5)
            failed = True
    keys.append(Line2D([], [], color="0.4", marker="o", label="twin"))
    if failed:
        keys.append(Line2D([], [], color="red", marker="x", ls="", mew=2, label="not every run done\n(e.g. a flip failed)"))
    if measure.prediction is not None:
        keys.append(Line2D([], [], color="0.4", ls="--", label=measure.predicted_by))
    ax.legend(handles=keys, fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax.set_xlabel(f"{x.label} ({x.unit})" if x.unit else x.label)
    ax.set_ylabel(f"{measure.label} ({measure.unit})" if measure.unit else measure.label)
    seeds, invalid = len({r["seed"] for r in rows}), sum(r["status"] == "invalid" for r in rows)
    spread = "1 seed" if seeds == 1 else f"mean of {seeds} seeds, bars: their range"
    note = "" if not invalid else f"; {invalid} invalid design{'s' if invalid > 1 else ''} not drawn"
    ax.set_title(f"{title}\n({spread}{note})", fontsize=9)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


REPORT = (  # (figure under docs/, what it shows, the command that made it, run from the repository root)
    ("sweep-climb.png", "the twin's climbing height over (d, L), Model L, beside eq. (3)",
     "flipwalker sweep climb --model L --param leg=130:200:10 --param offset=20:35:5 "
     "--out build/sweeps/climb-L.parquet --plot docs/sweep-climb.png"),
    ("sweep-walk.png", "flip-walking speed over (L, servo torque), Model L on the floor, 2 cycles, seeds 0-2",
     "flipwalker sweep walk --model L --param leg=130:200:10 --param servo_torque=0.6,1,1.5,2.06 --seeds 3 "
     "--out build/sweeps/walk-L.parquet --plot docs/sweep-walk.png"),
)


def report_lines() -> list:
    """The reproduction report's lines for the sweep figures: each figure, what it shows, its command."""
    lines = ["**Sweeps of the twin** (figures made by `flipwalker sweep`, not rerun by this report: run the command "
             "under each to remake it; the rows go to the `--out` folder, as Parquet).", ""]
    for figure, what, command in REPORT:
        lines += [f"![{what}]({figure})", "", f"{what[0].upper()}{what[1:]}: `{command}`", ""]
    return lines
