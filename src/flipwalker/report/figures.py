"""The report page's figures, as PNG files in one folder, each from real runs (report/runs.py): trajectories
(x, z of both segments over time, a maneuver's phases shaded), energy traces, key frames from the chase
camera, and eq. (3)'s (d, L) surface with the twin's measured climbing heights on it.

matplotlib with the Agg backend, imported when a figure is drawn. `build` returns what the page shows:
[{"title", "what", "call", "seconds", "files": [PNG names], "captions": [one per file]}].
"""

from __future__ import annotations

import time
from pathlib import Path

from flipwalker.report import runs as figure_runs

SURFACE_GRID = {  # (servo offsets d, leg lengths L) m of the twin's climbing-height points, on Model L's segment
    False: ((0.020, 0.025, 0.030, 0.035), (0.130, 0.150, 0.170, 0.190)),
    True: ((0.020, 0.035), (0.130, 0.190)),
}
SURFACE_SEARCH = {False: (0.02, 0.002), True: (0.02, 0.005)}  # ledge scan step and bisection resolution, m


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _shade(ax, found: list, labelled: bool) -> None:
    """Shade each phase (name, start s, end s) in turn, numbered; the names go in the caption."""
    for i, (_, start, end) in enumerate(found):
        ax.axvspan(start, end, color=("0.85", "0.94")[i % 2], zorder=0)
        if labelled:
            ax.text(0.5 * (start + end), 1.0, str(i + 1), transform=ax.get_xaxis_transform(), ha="center",
                    va="bottom", fontsize=7)


def trajectory(path: Path, trace, found: list, title: str) -> None:
    """x and z of both segments (each robot's) over time, the phases shaded and numbered."""
    plt = _pyplot()
    fig, (ax_x, ax_z) = plt.subplots(2, 1, figsize=(8, 5), sharex=True)
    t = trace.t
    for i, robot in enumerate(trace.robots):
        who = "" if len(trace.robots) == 1 else ("assistant ", "climber ")[i]
        for s, style in (("a", "-"), ("b", "--")):
            color = f"C{2 * i + (s == 'b')}"
            ax_x.plot(t, robot[s + "x"], style, color=color, label=f"{who}segment {s}")
            ax_z.plot(t, [1e3 * z for z in robot[s + "z"]], style, color=color)
    for ax in (ax_x, ax_z):
        _shade(ax, found, ax is ax_x)
        ax.grid(alpha=0.3)
    ax_x.set_ylabel("x (m)")
    ax_z.set_ylabel("z of the centre (mm)")
    ax_z.set_xlabel("time (s)")
    ax_x.legend(fontsize=7, loc="upper left")
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def energy(path: Path, panels: list) -> None:
    """Energy drawn over time: one panel per (title, [(label, trace)]), e.g. flip beside drive on one ground."""
    plt = _pyplot()
    fig, axes = plt.subplots(1, len(panels), figsize=(4.5 * len(panels), 3.6), squeeze=False)
    for ax, (title, lines) in zip(axes[0], panels):
        for label, trace in lines:
            ax.plot([t - trace.t[0] for t in trace.t], trace.robots[0]["energy"], label=label)
        ax.set_title(title, fontsize=9)
        ax.set_xlabel("time (s)")
        ax.set_ylabel("energy drawn (J)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def key_frames(folder: Path, key: str, shots: list, found: list) -> tuple[list, list]:
    """Each key frame as its own small PNG: (file names, captions: the time and the phase it starts)."""
    plt = _pyplot()
    files, captions = [], []
    starts = {round(start, 2): name for name, start, _ in found}
    for i, (t, image) in enumerate(shots):
        name = f"{key}-frame-{i + 1}.png"
        plt.imsave(folder / name, image)
        files.append(name)
        captions.append(f"{t:.2f} s" + (f": {starts[round(t, 2)]}" if round(t, 2) in starts else ""))
    return files, captions


def measured_surface(design, quick: bool, seed: int = 0, progress=None) -> list:
    """The twin's climbing height (experiments.measured_climbing_height, coarse) at each (d, L) of
    SURFACE_GRID on `design`'s segment, and at Models S and L themselves: [(d, L, h m or None)]; a (d, L)
    that makes no valid Design (a leg that does not fold inside its segment) is left out."""
    from flipwalker.design.params import PRESETS, DesignError
    from flipwalker.experiments import measured_climbing_height

    offsets, legs = SURFACE_GRID[quick]
    scan, resolution = SURFACE_SEARCH[quick]
    designs = []
    for d in offsets:
        for leg in legs:
            try:
                designs.append(design.with_(name=f"d {1e3 * d:g} L {1e3 * leg:g}", trial=None, servo_offset=d,
                                            leg_length=leg))
            except DesignError:
                continue
    designs += [PRESETS["S"], PRESETS["L"]]
    out = []
    for i, one in enumerate(designs):
        found = measured_climbing_height(one, seed, scan, resolution)
        out.append((one.servo_offset, one.leg_length, found["climb_height_m"]))
        if progress is not None:
            progress("the (d, L) surface: climbing flips from ledges", i + 1, len(designs))
    return out


def build(folder: Path, design, quick: bool = False, seed: int = 0, progress=None) -> list:
    """Run every figure's experiments and draw them into `folder`; see the module docstring."""
    from flipwalker.design.report import surface_figure

    folder, shown, traces = Path(folder), [], {}
    plan = figure_runs.experiments(design, quick, seed)
    for i, (key, title, call, run, follow) in enumerate(plan):
        if progress is not None:
            progress("figure runs (trace, then key frames)", i, len(plan))
        got = figure_runs.traced(run, follow, figure_runs.FRAMES[quick])
        traces[key] = got["trace"]
        t0 = time.perf_counter()
        trajectory(folder / f"{key}-trajectory.png", got["trace"], got["phases"], title)
        frames, captions = key_frames(folder, key, got["frames"], got["phases"])
        numbered = "; ".join(f"{j + 1}: {name} ({start:g}-{end:g} s)"
                             for j, (name, start, end) in enumerate(got["phases"]))
        outcome = getattr(got["result"], "outcome", "")
        shown.append({"title": title, "call": f"experiments.{call}",
                      "seconds": got["seconds"] + time.perf_counter() - t0,
                      "what": f"outcome: {outcome}" + (f"; phases {numbered}" if numbered else ""),
                      "files": [f"{key}-trajectory.png", *frames], "captions": ["x and z over time", *captions]})
    if progress is not None:
        progress("figure runs (trace, then key frames)", len(plan), len(plan))
    t0 = time.perf_counter()
    energy(folder / "energy.png", [("on the floor", [("flip-walk", traces["walk"]), ("drive", traces["drive"])]),
                                   ("on grass", [("flip-walk", traces["grass"]), ("drive", traces["grass-drive"])])])
    shown.append({"title": "Energy drawn, flip-walking beside driving", "call": "the runs above",
                  "seconds": time.perf_counter() - t0, "files": ["energy.png"],
                  "captions": ["twin.power.energy every gait tick (the idle draw included)"],
                  "what": "the same runs as the trajectories: the floor walk and drive, and the grass trials"})
    t0 = time.perf_counter()
    points = measured_surface(design, quick, seed, progress)
    scan, resolution = SURFACE_SEARCH[quick]
    note = (f"squares: the twin's climbing height (highest ledge climbed, {1e3 * scan:g} mm scan then "
            f"{1e3 * resolution:g} mm bisection, seed {seed}; on Model {design.name}'s segment, and Models S, L)")
    surface_figure(folder / "surface.png", measured=points, note=note)
    shown.append({"title": "Eq. (3)'s (d, L) surface with the twin's climbing heights",
                  "call": "experiments.measured_climbing_height at each point", "seconds": time.perf_counter() - t0,
                  "files": ["surface.png"], "captions": [note],
                  "what": "eq. (3) at theta_max (Fig. 3(b)); the twin pushes at the gait's push angle, so its "
                          "heights are the flip's, not eq. (3)'s static reach"})
    return shown
