"""The per-run sections of `rlpipe report` (see report.py): a finite world's tables drawn
on the world, and a lander run's landings and video frames. Each writes its PNGs into the
report's folder and returns its report.md lines."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from rlpipe.config import RlpipeError
from rlpipe.run import checkpoint, worlds
from rlpipe.run.reading import RunData, evaluation_video
from rlpipe.tabular import TabularResult, policy_evaluation
from rlpipe.tabular.runs import format_tables

from . import plots
from . import plots_finite as finite
from . import plots_lander as lander_plots
from .landings import SCENES, Scene, run_landings
from .policies import finite_policy_table

STRIP_FRAMES = 6


def finite_world(run: RunData, folder: Path, prefix: str) -> list[str]:
    """Q-table heatmap (and the DP reference of a DQN run) and the greedy policy on the world;
    the tables as text, states numbered as in the texts."""
    mdp = worlds.finite_world(run.cfg.env)
    found = _tables(run, mdp)
    if found is None:
        return ["No tables in summary.json and no checkpoint: the run has not finished.", ""]
    V, Q, policy, note = found
    lines = list(note)
    if Q is not None:
        panels = [("Q(s, a)", Q)]
        if "reference/Q" in run.summary:
            reference = finite.as_q_array(run.summary["reference/Q"])
            panels.append(("dynamic programming's Q(s, a)", reference))
        width = 7.5 if mdp.n_states > 6 else 5.0
        figure, axes = plots.new_figure(width * len(panels), 3.0, ncols=len(panels), squeeze=False)
        for ax, (title, table) in zip(axes[0], panels):
            finite.draw_q_table(ax, mdp, table, title)
        plots.save(figure, folder / f"{prefix}_q_table.png")
        lines += [f"![Q-table]({prefix}_q_table.png)", ""]
    figure, ax = plots.new_figure(6.0, 2.6 if mdp.n_states <= 6 else 5.0)
    finite.draw_policy(ax, mdp, V, Q=Q, policy=policy)
    plots.save(figure, folder / f"{prefix}_policy.png")
    lines += [f"![values and greedy policy]({prefix}_policy.png)", ""]
    if Q is not None:
        result = TabularResult(V, Q, policy, iterations=0)
        lines += ["```", format_tables(mdp, result, title=run.cfg.algo.name), "```", ""]
    return lines


def _tables(
    run: RunData, mdp
) -> tuple[np.ndarray, np.ndarray | None, np.ndarray, list[str]] | None:
    """(V, Q, policy, note): the run's own tables from summary.json, else those of its latest
    checkpoint's policy evaluated exactly on the world's model (a policy-gradient run keeps no
    Q-table; Q is None if that policy's values are infinite); None without either."""
    if "result/Q" in run.summary:
        Q = finite.as_q_array(run.summary["result/Q"])
        V = np.asarray(run.summary.get("result/V", Q.max(axis=1)), dtype=float)
        policy = np.asarray(run.summary.get("result/policy", Q.argmax(axis=1)), dtype=int)
        return V, Q, policy, []
    if checkpoint.latest(run.path / "checkpoints") is None:
        return None
    policy = finite_policy_table(str(run.path))
    gamma = getattr(run.cfg.algo, "gamma", 1.0)
    try:
        values = policy_evaluation(mdp, policy, gamma, method="exact")
    except RlpipeError as err:  # a policy that never ends, undiscounted: no values to show
        return np.zeros(mdp.n_states), None, policy, [f"The delivered policy: {err}.", ""]
    note = [
        f"The delivered greedy policy, its values computed exactly from the world's "
        f"model at gamma = {gamma:g} (the run keeps no Q-table).",
        "",
    ]
    return values.V, values.Q, policy, note


def lander(run: RunData, folder: Path, prefix: str, episodes: int) -> list[str]:
    """Greedy landings of the delivered policy (paths coloured by thrust, touchdowns against
    the success limits) and a strip of frames from an evaluation video."""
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
            f"{len(landings)} greedy test episodes of the delivered policy: {wins} successful.",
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
        why = run.summary.get("video/skipped")
        because = f": the run recorded none ({why})" if why else " in videos/ or the W&B files"
        return [*lines, f"No frame strip: no evaluation video{because}.", ""]
    try:
        frames, times = lander_plots.video_frames(video, STRIP_FRAMES)
    except Exception as err:  # noqa: BLE001 - an unreadable video costs the strip, not the report
        return [*lines, f"No frame strip: `{video.name}` could not be read ({err}).", ""]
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
