"""The design report: every prediction of Section III for one Design, in the user's units (mm, deg).

`design_report` is the one place that gathers the model's numbers, so the CLI's rich tables and its
--json object can never disagree. The surface figure lives here too (matplotlib, Agg, imported lazily).
"""

from __future__ import annotations

from pathlib import Path

from flipwalker.design import climbing, flipping, transport
from flipwalker.design.params import PRESETS, Design
from flipwalker.units import deg, mm

EXPLANATION = {
    "above": "the trial beats the static model: eq. (3) ignores the kinetic energy of the flip, which "
             "carries the segment higher (paper, Section III-A)",
    "below": "the trial falls short of the static model: the small leg-tip radius made the real "
             "leg-contact angle phi smaller than the model's (paper, Section III-A)",
}


def _mm(x):
    return None if x is None else round(mm(x), 3)


def _deg(x):
    return None if x is None else round(deg(x), 3)


def _round(x, n=4):
    return None if x is None else round(x, n)


def climbing_section(design: Design) -> dict:
    """Eq. (3) at theta_max and gamma_c, beside the trial where the paper measured one."""
    h = climbing.climbing_height(design)
    phi = climbing.leg_contact_angle(climbing.ALPHA_CRITICAL, design.theta_max)
    out = {"climbing_height_mm": _mm(h), "h_trial_mm": None, "difference_mm": None,
           "climbing_gamma_deg": _deg(float(climbing.gamma_of_alpha(climbing.ALPHA_CRITICAL))),
           "theta_max_deg": _deg(design.theta_max), "contact_angle_deg": _deg(phi),
           "implied_contact_angle_deg": None, "explanation": None}
    if phi <= 0:
        out["explanation"] = "at theta_max the leg does not reach below its servo (phi <= 0): no climb"
    elif h <= 0:
        out["explanation"] = "the leg is too short for this offset and joint: eq. (3) gives no climb"
    if design.trial is not None:
        trial = design.trial.h_trial
        out.update(h_trial_mm=_mm(trial), difference_mm=_mm(trial - h),
                   implied_contact_angle_deg=_deg(climbing.implied_contact_angle(design, trial)),
                   explanation=EXPLANATION["above" if trial > h else "below"])
    return out


def flip_section(design: Design, damping: float = 0.0, restitution: float = 0.0) -> dict:
    """Work condition, coupling angle, torques, margins and the simulated flip (ideal, servo-limited)."""
    out = {"gamma_deg": _deg(flipping.cutoff_angle(design)),
           "com_distance_mm": _mm(flipping.com_distance(design)),
           "inertia_kg_m2": _round(flipping.inertia(design), 7),
           "min_flip_torque_nm": _round(flipping.min_flip_torque(design), 5),
           "torque_margin": _round(flipping.torque_margin(design), 2),
           "lift_off_torque_nm": _round(flipping.lift_off_torque(design), 5),
           "lift_off_margin": _round(design.servo_stall_torque / flipping.lift_off_torque(design), 2),
           "servo_stall_torque_nm": design.servo_stall_torque,
           "damping_nms_per_rad": damping, "restitution": restitution}
    for key, limited in (("flip_ideal", False), ("flip_servo", True)):
        f = flipping.simulate_flip(design, damping=damping, restitution=restitution, speed_limited=limited)
        out[key] = {"made_it": f.made_it, "reason": f.reason, "flip_time_s": _round(f.flip_time),
                    "settle_time_s": _round(f.settle_time), "t_vertical_s": _round(f.t_vertical),
                    "omega_vertical_rad_s": _round(f.omega_vertical, 3), "bounces": f.bounces}
    out["flip_time_s"] = out["flip_servo"]["flip_time_s"]
    out["flip_walk_bound_bl_s"] = _round(flip_walk_bound(design, out["flip_time_s"]), 3)
    return out


def flip_walk_bound(design: Design, flip_time: float | None) -> float | None:
    """Our estimate of the fastest flip-walk, body lengths per second (the paper measured 0.2).

    A cycle is four flips and moves the robot two body lengths (each segment passes the other twice; a
    body length is one segment); each flip takes the simulated servo-limited flip plus the leg's return
    stroke at no-load speed. Operator pauses and settling are left out, so this is an upper bound.
    """
    if flip_time is None:
        return None
    return 2.0 / (4.0 * (flip_time + design.theta_max / design.servo_no_load_speed))


def transport_section(design: Design) -> list[dict] | None:
    """The paper's measured CoT as energy and power at Table 1's speeds; None but for Model L (measured)."""
    if design != PRESETS["L"]:
        return None
    return [{"mode": p.mode, "cot": p.cot, "distance_m": p.distance, "speed_m_s": round(p.speed, 4),
             "energy_j": round(p.energy, 2), "duration_s": round(p.duration, 2),
             "mean_power_w": round(p.mean_power, 3), "idle_energy_j": round(p.idle_energy, 2)}
            for p in transport.predictions(design)]


def design_report(design: Design, damping: float = 0.0, restitution: float = 0.0) -> dict:
    """The whole report as one JSON-ready dict (mm, degrees, N m, s)."""
    return {"model": design.name, "segment_length_mm": _mm(design.segment_length),
            "leg_mm": _mm(design.leg_length), "offset_mm": _mm(design.servo_offset),
            **climbing_section(design), **flip_section(design, damping, restitution),
            "cost_of_transport": transport_section(design)}


def solve_report(design: Design, target: float) -> dict:
    """The inverse of eq. (3) for one target height, JSON-ready (mm)."""
    s = climbing.solve(design, target)
    return {"height_mm": _mm(target), "offset_mm": _mm(s.offset), "leg_for_offset_mm": _mm(s.leg_for_design),
            "best_offset_mm": _mm(s.best_offset), "best_leg_mm": _mm(s.best_leg),
            "feasible_fraction": round(s.feasible_fraction, 4),
            "grid_d_mm": [_mm(float(s.d.min())), _mm(float(s.d.max()))],
            "grid_leg_mm": [_mm(float(s.leg.min())), _mm(float(s.leg.max()))]}


def surface_figure(path: Path | str, design: Design | None = None, d_range=climbing.D_RANGE,
                   leg_range=climbing.L_RANGE, n: int = 61, measured=(), note: str = "") -> Path:
    """Fig. 3(b): h over (d, L) at theta_max = 135 deg, gamma_c = pi/2, Models S and L marked. Writes PNG.

    A custom `design` is marked too, at its own eq. (3) height (the surface itself is the paper's).
    `measured`: [(d, L, h or None)] m, heights measured elsewhere (the twin's), drawn as black points
    labelled in mm (x: nothing climbed); `note` says how in the title.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    dd, ll, hh = climbing.surface(d_range, leg_range, n)
    dd, ll, hh = mm(dd), mm(ll), mm(hh)
    fig = plt.figure(figsize=(13, 5.5))
    ax3 = fig.add_subplot(1, 2, 1, projection="3d", computed_zorder=False)
    ax3.plot_surface(dd, ll, hh, cmap="coolwarm", alpha=0.6, linewidth=0, zorder=1)
    ax2 = fig.add_subplot(1, 2, 2)
    filled = ax2.contourf(dd, ll, hh, levels=20, cmap="coolwarm")
    fig.colorbar(filled, ax=ax2, label="climbing height h (mm)")
    for preset, color in ((PRESETS["S"], "tab:blue"), (PRESETS["L"], "tab:red")):
        d, leg = mm(preset.servo_offset), mm(preset.leg_length)
        model, trial = mm(climbing.climbing_height(preset)), mm(preset.trial.h_trial)
        label = f"Model {preset.name}: eq. (3) {model:.1f} mm, h_trial {trial:.1f} mm"
        ax3.scatter([d], [leg], [trial], color=color, s=45, depthshade=False, zorder=10, label=label)
        ax3.scatter([d], [leg], [model], color="white", edgecolors=color, s=45, depthshade=False, zorder=10)
        ax3.plot([d, d], [leg, leg], [model, trial], color=color, linewidth=2, zorder=10)
        ax2.contour(dd, ll, hh, levels=[trial], colors=color, linestyles="dashed", linewidths=1.5)
        ax2.plot([d], [leg], "o", color=color, markeredgecolor="white", markersize=8, label=label)
    if design is not None and design.trial is None:
        d, leg = mm(design.servo_offset), mm(design.leg_length)
        model = mm(climbing.climbing_height(design))
        label = f"{design.name}: eq. (3) {model:.1f} mm"
        ax3.scatter([d], [leg], [model], color="tab:green", marker="D", s=40, depthshade=False, zorder=10,
                    label=label)
        ax2.plot([d], [leg], "D", color="tab:green", markeredgecolor="white", markersize=7, label=label)
    for i, (d, leg, h) in enumerate(measured):
        d, leg, label = mm(d), mm(leg), "measured (mm)" if i == 0 else None
        ax2.plot([d], [leg], "kx" if h is None else "ks", markersize=9, markerfacecolor="none", label=label)
        ax2.annotate("none" if h is None else f"{mm(h):.0f}", (d, leg), textcoords="offset points",
                     xytext=(4, 3), fontsize=7)
        if h is not None:
            ax3.scatter([d], [leg], [mm(h)], color="black", marker="s", s=14, depthshade=False, zorder=11)
    ax3.set_xlabel("servo offset d (mm)")
    ax3.set_ylabel("leg length L (mm)")
    ax3.set_zlabel("h (mm)")
    ax3.legend(loc="upper left", fontsize=8)
    ax3.set_title("h(d, L): filled dots h_trial, hollow dots eq. (3)")
    ax2.set_xlabel("servo offset d (mm)")
    ax2.set_ylabel("leg length L (mm)")
    ax2.set_title("dashed: where eq. (3) equals each model's h_trial")
    ax2.legend(loc="lower right", fontsize=8)
    fig.suptitle("Eq. (3) at theta_max = 135 deg, gamma_c = 90 deg (Fig. 3(b))")
    if note:
        fig.text(0.5, 0.0, note, ha="center", va="top", fontsize=9)
    path = Path(path)
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)
    return path
