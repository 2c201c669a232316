"""The per-run sections of `rlpipe report` (see rlpipe/report.py): a finite world's tables drawn
on the world, and a lander run's landings and video frames. Each writes its PNGs into the
report's folder and returns its report.md lines."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from rlpipe import make, plots
from rlpipe import plots_finite as finite
from rlpipe import plots_lander as lander_plots
from rlpipe.landings import Scene
from rlpipe.run_data import RunData, evaluation_video

STRIP_FRAMES = 6


def finite_world(run: RunData, folder: Path, prefix: str) -> list[str]:
    """Q-table heatmap (and the DP reference of a DQN run) and the greedy policy on the world,
    from the tables in summary.json; the tables as text, states numbered as in the texts."""
    from rlpipe.tabular import TabularResult
    from rlpipe.tabular_runs import format_tables

    if "result/Q" not in run.summary:
        return ["summary.json holds no tables (the run has not finished).", ""]
    mdp = make.finite_world(run.cfg.env)
    Q = finite.as_q_array(run.summary["result/Q"])
    V = np.asarray(run.summary.get("result/V", Q.max(axis=1)), dtype=float)
    policy = np.asarray(run.summary.get("result/policy", Q.argmax(axis=1)), dtype=int)
    panels = [("Q(s, a)", Q)]
    if "reference/Q" in run.summary:
        panels.append(
            ("dynamic programming's Q(s, a)", finite.as_q_array(run.summary["reference/Q"]))
        )
    wide = mdp.n_states > 6
    figure, axes = plots.new_figure(
        (7.5 if wide else 5.0) * len(panels), 3.0, ncols=len(panels), squeeze=False
    )
    for ax, (title, table) in zip(axes[0], panels):
        finite.draw_q_table(ax, mdp, table, title)
    name = f"{prefix}_q_table.png"
    plots.save(figure, folder / name)
    figure, ax = plots.new_figure(6.0, 2.6 if mdp.n_states <= 6 else 5.0)
    finite.draw_policy(ax, mdp, V, Q=Q)
    policy_name = f"{prefix}_policy.png"
    plots.save(figure, folder / policy_name)
    text = format_tables(mdp, TabularResult(V, Q, policy, iterations=0), title=run.cfg.algo.name)
    return [
        f"![Q-table]({name})",
        "",
        f"![values and greedy policy]({policy_name})",
        "",
        "```",
        text,
        "```",
        "",
    ]


def lander(run: RunData, folder: Path, prefix: str, episodes: int) -> list[str]:
    """Greedy landings of the latest checkpoint (paths coloured by thrust, touchdowns against
    the success limits) and a strip of frames from an evaluation video."""
    from rlpipe import checkpoint
    from rlpipe.landings import SCENES, run_landings

    lines: list[str] = []
    if checkpoint.latest(run.path / "checkpoints") is None:
        lines += ["No checkpoint yet: no landings to draw.", ""]
    else:
        landings = run_landings(str(run.path), episodes=episodes)
        wins = sum(landing.success for landing in landings)
        figure, ax = plots.new_figure(7.0, 4.2)
        lander_plots.draw_paths(ax, landings)
        plots.save(figure, folder / f"{prefix}_landings.png")
        lines += [
            f"{len(landings)} greedy episodes of the latest checkpoint on the evaluation seeds: "
            f"{wins} successful.",
            "",
            f"![greedy episodes]({prefix}_landings.png)",
            "",
        ]
        scene = SCENES[run.cfg.env.task]
        if scene.lands:
            figure, (speed, place) = plots.new_figure(10.0, 3.8, ncols=2)
            touched = lander_plots.draw_touchdowns(speed, place, landings)
            lines += [f"{touched} of them touched down.", ""]
            if touched:
                plots.save(figure, folder / f"{prefix}_touchdowns.png")
                lines += [
                    f"Success limits drawn: {success_limits(scene)}.",
                    "",
                    f"![touchdowns]({prefix}_touchdowns.png)",
                    "",
                ]
    video = evaluation_video(run.path)
    if video is None:
        return [*lines, "No evaluation video in videos/ or the W&B files.", ""]
    frames, times = lander_plots.video_frames(video, STRIP_FRAMES)
    height, width = frames[0].shape[:2]
    figure, ax = plots.new_figure(12.0, 12.0 * height / (width * len(frames)) + 0.1)
    lander_plots.draw_frame_strip(ax, frames, times)
    plots.save(figure, folder / f"{prefix}_frames.png")
    shown = video.relative_to(run.path)
    return [*lines, f"Frames of `{shown}`:", "", f"![frames]({prefix}_frames.png)", ""]


def success_limits(scene: Scene) -> str:
    """The task's success test at touchdown, in words (see rlpipe.landings.SCENES)."""
    if scene.pad is not None:
        low, high = scene.pad
        return (
            f"the flags at x = {low:g} and {high:g} {scene.units}: success is coming to rest "
            "with both feet between them (the task sets no touchdown speed)"
        )
    return (
        f"|vx|, |vy| <= {scene.touchdown_speed:g} {scene.units}/s (dashed box) and a tilt "
        f"within {scene.tilt_limit_deg:.1f} deg of upright (dashed lines)"
    )
