"""Pictures of lander runs: landing paths coloured by thrust, touchdowns against the task's success
limits, Q-values along a landing, action frequencies, success by start condition, and a strip of
frames from an evaluation video. Each draws into a Matplotlib ``Axes`` from recorded
``rlpipe.analysis.landings.Landing`` episodes (or a video file)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.cm import ScalarMappable
from matplotlib.collections import LineCollection
from matplotlib.colors import Normalize
from matplotlib.lines import Line2D
from matplotlib.patches import Rectangle

from .landings import SCENES, Landing

THRUST_CMAP = "plasma"
OUTCOME_COLORS = {"success": "tab:green", "failure": "tab:red", "time limit": "tab:grey"}


def unit_of(task: str, quantity: str) -> str:
    """The unit of a decoded quantity (see rlpipe.analysis.landings.decode) in ``task``."""
    units = SCENES[task].units
    return {"vx": f"{units}/s", "vy": f"{units}/s", "tilt": "deg"}.get(quantity, units)


def outcome(landing: Landing) -> str:
    if landing.success:
        return "success"
    return "time limit" if landing.truncated else "failure"


def _outcome_legend(ax: Axes, **kwargs) -> None:
    handles = [
        Line2D([], [], marker="o", linestyle="", color=color, label=name)
        for name, color in OUTCOME_COLORS.items()
    ]
    ax.legend(handles=handles, fontsize="small", **kwargs)


def draw_paths(ax: Axes, landings: Sequence[Landing]) -> None:
    """x-y paths of the landings, each segment coloured by the main engine's throttle; the
    start a dot, the end coloured by outcome; the pad (land) or the ground (paper) drawn."""
    scene = SCENES[landings[0].task]
    norm = Normalize(0.0, 1.0)
    for landing in landings:
        state = landing.state
        points = np.stack([state["x"], state["y"]], axis=1)
        segments = np.stack([points[:-1], points[1:]], axis=1)
        lines = LineCollection(segments, cmap=THRUST_CMAP, norm=norm, linewidths=1.5)
        lines.set_array(landing.thrust)
        ax.add_collection(lines)
        ax.plot(*points[0], "o", color="black", markersize=3)
        ax.plot(*points[-1], "X", color=OUTCOME_COLORS[outcome(landing)], markersize=7)
    colorbar = ax.figure.colorbar(ScalarMappable(norm, THRUST_CMAP), ax=ax, shrink=0.8)
    colorbar.set_label("main engine throttle")
    ax.axhline(0.0, color="saddlebrown", lw=1)
    if scene.pad is not None:
        ax.plot(scene.pad, (0, 0), color="gold", lw=4, solid_capstyle="butt", label="pad")
        for flag in scene.pad:
            ax.plot((flag, flag), (0, 0.8), color="gold", lw=1.5)
    ax.set_xlim(*scene.x_range)
    top = max(float(np.nanmax(landing.state["y"])) for landing in landings)
    ax.set_ylim(-0.05 * top, min(top * 1.1, scene.y_top))
    ax.set_xlabel(f"x ({scene.units})")
    ax.set_ylabel(f"height ({scene.units})")
    ax.set_title(f"{len(landings)} greedy episodes")
    _outcome_legend(ax, loc="upper right")


def draw_touchdowns(ax_speed: Axes, ax_place: Axes, landings: Sequence[Landing]) -> int:
    """Touchdown velocity (vx, vy) and touchdown x or tilt, coloured by outcome, against the
    task's success limits (the paper's 30 px/s box and heading limit; land's pad between the
    flags). Returns how many landings touched down."""
    scene = SCENES[landings[0].task]
    touched = [(lnd, lnd.touchdown_state()) for lnd in landings]
    touched = [(lnd, s) for lnd, s in touched if s is not None]
    colors = [OUTCOME_COLORS[outcome(lnd)] for lnd, _ in touched]
    vx = [s["vx"] for _, s in touched]
    vy = [s["vy"] for _, s in touched]
    ax_speed.scatter(vx, vy, c=colors, s=18)
    if scene.touchdown_speed is not None:
        limit = scene.touchdown_speed
        ax_speed.add_patch(
            Rectangle((-limit, -limit), 2 * limit, 2 * limit, fill=False, ls="--", color="k")
        )
        ax_speed.text(limit, limit, f" |vx|, |vy| <= {limit:g}", fontsize=8, va="bottom")
    ax_speed.axhline(0, color="grey", lw=0.5)
    ax_speed.axvline(0, color="grey", lw=0.5)
    ax_speed.set_xlabel(f"vx at touchdown ({scene.units}/s)")
    ax_speed.set_ylabel(f"vy at touchdown ({scene.units}/s)")
    ax_speed.set_title("touchdown velocity")
    _outcome_legend(ax_speed, loc="best")
    if scene.pad is not None:
        xs = [s["x"] for _, s in touched]
        ax_place.scatter(xs, np.arange(len(xs)), c=colors, s=18)
        for flag in scene.pad:
            ax_place.axvline(flag, color="gold", lw=2)
        ax_place.set_xlabel(f"x at touchdown ({scene.units}); success: at rest between the flags")
        ax_place.set_ylabel("landing")
        ax_place.set_title("where it touched down")
    else:
        tilts = [s["tilt"] for _, s in touched]
        ax_place.scatter(tilts, np.arange(len(tilts)), c=colors, s=18)
        if scene.tilt_limit_deg is not None:
            for side in (-1, 1):
                ax_place.axvline(side * scene.tilt_limit_deg, color="k", ls="--")
        ax_place.set_xlabel("tilt from upright at touchdown (deg)")
        ax_place.set_ylabel("landing")
        ax_place.set_title("heading at touchdown")
    return len(touched)


def draw_q_values(ax: Axes, landing: Landing, action_names: Sequence[str]) -> None:
    """Q(s, a) of every action along one landing, the chosen action marked at the bottom."""
    if landing.q_values is None:
        ax.set_title("no Q-values (the policy is not a Q-network)")
        return
    steps = np.arange(len(landing.actions))
    for a, name in enumerate(action_names):
        ax.plot(steps, landing.q_values[:, a], label=name, lw=1.2)
    low = float(landing.q_values.min())
    ax.scatter(
        steps, np.full(len(steps), low), c=landing.actions, cmap="tab10", vmin=0, vmax=9, s=4
    )
    ax.set_xlabel("step")
    ax.set_ylabel("Q(s, a)")
    ax.set_title(
        f"Q-values along a landing ({outcome(landing)}, return {landing.episode_return:.0f})"
    )
    ax.legend(fontsize="small")


def draw_action_frequencies(
    ax: Axes, landings: Sequence[Landing], action_names: Sequence[str], bins: int = 4
) -> None:
    """How often each action is chosen, overall and by height band (lowest band first)."""
    heights = np.concatenate([lnd.state["y"][:-1] for lnd in landings])
    actions = np.concatenate([lnd.actions for lnd in landings]).astype(int)
    edges = np.quantile(heights, np.linspace(0, 1, bins + 1))
    band = np.clip(np.searchsorted(edges, heights, side="right") - 1, 0, bins - 1)
    labels = ["all"] + [f"{edges[b]:.3g}-{edges[b + 1]:.3g}" for b in range(bins)]
    shares = [np.bincount(actions, minlength=len(action_names)) / max(len(actions), 1)]
    for b in range(bins):
        chosen = actions[band == b]
        shares.append(np.bincount(chosen, minlength=len(action_names)) / max(len(chosen), 1))
    shares = np.array(shares)
    bottom = np.zeros(len(labels))
    for a, name in enumerate(action_names):
        ax.bar(labels, shares[:, a], bottom=bottom, label=name)
        bottom += shares[:, a]
    ax.set_ylabel("share of steps")
    ax.set_xlabel(f"height band ({SCENES[landings[0].task].units})")
    ax.set_title("action frequencies")
    ax.legend(fontsize="small", loc="center left", bbox_to_anchor=(1.0, 0.5))


def draw_success_by_start(
    ax: Axes, landings: Sequence[Landing], quantity: str, bins: int = 5
) -> None:
    """Success rate of the landings binned by one start quantity (x, y, vx, vy or tilt)."""
    values = np.array([lnd.start[quantity] for lnd in landings])
    wins = np.array([lnd.success for lnd in landings], dtype=float)
    edges = np.linspace(values.min(), values.max() + 1e-9, bins + 1)
    which = np.clip(np.searchsorted(edges, values, side="right") - 1, 0, bins - 1)
    centers = (edges[:-1] + edges[1:]) / 2
    counts = np.bincount(which, minlength=bins)
    rates = np.bincount(which, weights=wins, minlength=bins) / np.maximum(counts, 1)
    ax.bar(centers, rates, width=(edges[1] - edges[0]) * 0.9, color="tab:green")
    for c, r, k in zip(centers, rates, counts):
        ax.text(c, r, f"n={k}", ha="center", va="bottom", fontsize=7)
    ax.set_ylim(0, 1.1)
    ax.set_xlabel(f"start {quantity} ({unit_of(landings[0].task, quantity)})")
    ax.set_ylabel("success rate")
    ax.set_title(f"success by start {quantity}")


def video_frames(path: Path, count: int = 6) -> tuple[list[np.ndarray], list[float]]:
    """``count`` frames evenly spread over an mp4, and their times in seconds."""
    import imageio.v2 as imageio

    with imageio.get_reader(path) as reader:
        fps = float(reader.get_meta_data().get("fps", 30.0))
        total = reader.count_frames()
        picks = np.unique(np.linspace(0, max(total - 1, 0), count).round().astype(int))
        frames = [reader.get_data(int(i)) for i in picks]
    return frames, [i / fps for i in picks]


def draw_frame_strip(ax: Axes, frames: Sequence[np.ndarray], times: Sequence[float]) -> None:
    """Frames side by side with their times (halved in size: a strip, not a movie)."""
    small = [frame[::2, ::2] for frame in frames]
    gap = np.full((small[0].shape[0], 4, 3), 255, dtype=np.uint8)
    strip = np.concatenate([part for frame in small for part in (frame, gap)][:-1], axis=1)
    ax.imshow(strip)
    width = small[0].shape[1] + gap.shape[1]
    for k, t in enumerate(times):
        ax.text(k * width + 4, 12, f"t = {t:.1f} s", color="white", fontsize=8, va="top")
    ax.set_axis_off()
