"""rlpipe's DQN against Stable-Baselines3's DQN on Gymnasium's LunarLander-v3 (Box2D), like for
like: the same frame budgets (the RL Zoo's 100k, and 300k), the same evaluation protocol
(rlpipe/run/protocol.py for both: validation every 10k frames on the same 100 episodes, the best
checkpoint, goals confirmed on 1000 fresh held-out episodes, the delivered policy on the same
1000 test episodes), 5 seeds each, interleaved seed by seed on the same machine, training clocks
stopped during evaluation in both.

SB3 runs with the RL Zoo's tuned hyperparameters (bench/sb3_protocol.py: lr 6.3e-4, batch 128,
buffer 50000, train_freq 4, gradient_steps -1, target_update_interval 250, exploration 0.12 of
the budget to 0.1, net_arch [256, 256]); rlpipe with lunarlander_box2d_dqn, which trains its whole
budget here (eval.stop_at_goal=false). Writes its section of bench/results.md, the curves
(dqn_vs_sb3.png: IQM and 95% interval of the validation return against frames and against
training seconds) and the runs' summaries (bench/records/dqn_vs_sb3.json).

    .venv/bin/python -m bench.dqn_vs_sb3 [--seeds 5] [--budgets 100000 300000]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from bench import records
from bench.common import (
    RUN_INPUTS,
    RunStore,
    add_fresh_option,
    markdown_table,
    run_experiment,
    write_section,
)

EXPERIMENT = "lunarlander_box2d_dqn"
GOAL = 200.0
HERE = Path(__file__).parent


def rlpipe_overrides(frames: int) -> list[str]:
    return [f"collector.total_frames={frames}", "eval.stop_at_goal=false"]


def run_rlpipe(seed: int, frames: int) -> dict:
    extra = tuple(rlpipe_overrides(frames))
    return run_experiment(EXPERIMENT, seed, ("eval.video_episodes=0", *extra))


def run_sb3(seed: int, frames: int) -> dict:
    from bench.sb3_protocol import run_sb3 as run

    return run(seed, frames)


LIBRARIES = {"rlpipe": run_rlpipe, "SB3 (RL Zoo)": run_sb3}


def _fmt_interval(s: dict, key: str, fmt: str) -> str:
    return f"{s[key]:{fmt}} [{s[key + '_low']:{fmt}}, {s[key + '_high']:{fmt}}]"


def _solve(s: dict) -> str:
    if "goal/frames" not in s:
        return "not confirmed"
    return f"{int(s['goal/frames']):,} frames, {s['goal/train_seconds']:.0f} s"


def tables(results: dict) -> tuple[str, list[str], dict]:
    """The per-run table, the aggregate lines and the goal figures."""
    from rlpipe.analysis.seeds import iqm_interval, probability_of_improvement

    rows, lines, figures = [], [], {}
    for (budget, library), runs in results.items():
        for seed, s in enumerate(runs):
            rows.append(
                [
                    f"{budget:,}",
                    library,
                    seed,
                    _fmt_interval(s, "eval/mean_return", ".1f"),
                    "yes" if s["eval/mean_return"] >= GOAL else "no",
                    _solve(s),
                    f"{s['time/train_s']:.0f}",
                    f"{s['delivered/kind']} ({int(s['delivered/frames']):,})",
                ]
            )
        finals = [s["eval/mean_return"] for s in runs]
        iqm, low, high = iqm_interval(finals)
        train_s = float(np.median([s["time/train_s"] for s in runs]))
        confirmed = sum("goal/frames" in s for s in runs)
        figures[budget, library] = {"iqm": iqm, "train_s": train_s, "confirmed": confirmed}
        lines.append(
            f"- {budget:,} frames, {library}: final test return IQM {iqm:.1f} [{low:.1f}, "
            f"{high:.1f}] over {len(runs)} seeds (mean {np.mean(finals):.1f}, sd "
            f"{np.std(finals, ddof=1):.1f}); {confirmed} of {len(runs)} seeds with a confirmed "
            f"solve; median training {train_s:.0f} s"
        )
    for budget in sorted({b for b, _ in results}):
        ours, theirs = results[budget, "rlpipe"], results[budget, "SB3 (RL Zoo)"]
        p, low, high = probability_of_improvement(
            [s["eval/mean_return"] for s in ours], [s["eval/mean_return"] for s in theirs]
        )
        lines.append(
            f"- {budget:,} frames: P(rlpipe > SB3) on the final test return {p:.2f} "
            f"[{low:.2f}, {high:.2f}]"
        )
    header = ["budget", "library", "seed", "final test return [95%]", ">= 200", "confirmed solve"]
    header += ["training s", "delivered"]
    return markdown_table(header, rows), lines, figures


def goals(figures: dict, budgets: list[int]) -> list[str]:
    out = []
    if 100_000 in budgets:
        ours, theirs = figures[100_000, "rlpipe"], figures[100_000, "SB3 (RL Zoo)"]
        margin = ours["iqm"] - theirs["iqm"]
        ratio = ours["train_s"] / theirs["train_s"]
        verdict = "met" if margin >= 50 and ratio <= 0.5 else "NOT met"
        out.append(
            f"- At 100k frames: rlpipe's IQM final return {margin:+.1f} against SB3's (goal >= "
            f"+50) at {ratio:.2f}x its median training wall clock (goal <= 0.5): {verdict}"
        )
    if 300_000 in budgets:
        solved = figures[300_000, "rlpipe"]["confirmed"]
        verdict = "met" if solved == 5 else "NOT met"
        out.append(
            f"- A confirmed solve (>= 200 on 1000 held-out episodes) within 300k frames: "
            f"{solved} of 5 seeds (goal 5 of 5): {verdict}"
        )
    return out


def plot(results: dict, path: Path) -> None:
    from rlpipe.analysis import plots
    from rlpipe.analysis.groups import iqm_band

    budgets = sorted({b for b, _ in results})
    figure, axes = plots.new_figure(12.0, 3.6 * len(budgets), ncols=2, nrows=len(budgets),
                                    squeeze=False)  # fmt: skip
    for row, budget in zip(axes, budgets):
        for k, library in enumerate(["rlpipe", "SB3 (RL Zoo)"]):
            runs = results[budget, library]
            for ax, clock in zip(row, ("step", "time/train_s")):
                validations = [[r for r in s["rows"] if "eval/mean_return" in r] for s in runs]
                curves = [
                    (np.array([r[clock] for r in rows]),
                     np.array([r["eval/mean_return"] for r in rows]))
                    for rows in validations
                ]  # fmt: skip
                band = iqm_band(curves)
                plots.draw_band(ax, band, library, plots.COLORS[k])
                ax.set_xlabel("frames" if clock == "step" else "training seconds")
                ax.set_ylabel("validation return")
                ax.axhline(GOAL, color="grey", linestyle=":")
                ax.set_title(f"{budget:,}-frame budget")
                ax.grid(alpha=0.3)
                ax.legend(fontsize="small")
    plots.save(figure, path)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--budgets", type=int, nargs="+", default=[100_000, 300_000])
    parser.add_argument("--no-write", action="store_true", help="leave results.md as it is")
    add_fresh_option(parser, "dqn_vs_sb3")
    parser.add_argument(
        "--report-only",
        action="store_true",
        help="run nothing: report the stored runs (e.g. after one process per budget)",
    )
    parser.add_argument(
        "--order",
        choices=["up", "down"],
        default="up",
        help="seeds in this order (a second process sharing the work: down)",
    )
    parser.add_argument(
        "--libraries",
        nargs="+",
        choices=list(LIBRARIES),
        default=list(LIBRARIES),
        help="run only these libraries' runs (the report needs both: another process's)",
    )
    args = parser.parse_args()
    store = RunStore("dqn_vs_sb3", fresh=args.fresh, inputs=(*RUN_INPUTS, "bench/sb3_protocol.py"))
    seeds = range(args.seeds) if args.order == "up" else range(args.seeds - 1, -1, -1)
    stored, runs_of = {}, {}  # store key -> record; store key -> (seed, budget, library's index)
    for seed in seeds:  # interleaved: compared runs meet the same load
        for budget in args.budgets:
            for library, run in LIBRARIES.items():
                key = f"{budget}-{library}-seed{seed}"
                mine = not args.report_only and library in args.libraries
                stored[key] = store.run(key, run, seed, budget) if mine else store.get(key)
                runs_of[key] = (seed, budget, list(LIBRARIES).index(library))
    stored = store.require(stored)
    results: dict = {}
    for key in sorted(stored, key=runs_of.get):  # each (budget, library) in seed order
        seed, budget, library = runs_of[key]
        results.setdefault((budget, list(LIBRARIES)[library]), []).append(stored[key])
    table, lines, figures = tables(results)
    plot(results, HERE / "dqn_vs_sb3.png")
    every = [s for runs in results.values() for s in runs]
    loads = [s[k] for s in every for k in ("load/before", "load/after") if k in s]
    pinned = all(len(s.get("cpus", ())) == 1 for s in every)
    body = "\n\n".join(
        [
            f"{args.seeds} seeds per library and budget, interleaved seed by seed, "
            + (
                "each run pinned to one core (one process per core, each running its runs one "
                "after the other)"
                if pinned
                else "one run at a time"
            )
            + f", load average {min(loads):.2f} to {max(loads):.2f} around the runs (2 cores). "
            "Final test return: the delivered policy (confirmed, else best by validation, else "
            "newest) on the same 1000 test episodes for both libraries, with its bootstrap 95% "
            "interval; across seeds the IQM with rliable's stratified bootstrap interval. "
            "Training seconds leave out evaluation for both. The runs: "
            f"bench/raw/dqn_vs_sb3, code {store.code} (bench.common.code_identity; a rerun "
            "of other code redoes them).",
            table,
            "\n".join(lines),
            "Goals:\n\n" + "\n".join(goals(figures, args.budgets)),
            "![curves](dqn_vs_sb3.png)",
        ]
    )
    print(body)
    if not args.no_write:
        command = ".venv/bin/python -m bench.dqn_vs_sb3 --seeds {} --budgets {}".format(
            args.seeds, " ".join(map(str, args.budgets))
        )
        groups = [
            records.group(
                "lunarlander_box2d_dqn" if library == "rlpipe" else "sb3_dqn_rl_zoo",
                runs,
                {"return": 200.0} if library == "rlpipe" else {},
                rlpipe_overrides(budget) if library == "rlpipe" else [f"total_timesteps={budget}"],
            )
            for (budget, library), runs in results.items()
        ]
        records.write("dqn_vs_sb3", command, groups)
        write_section("dqn_vs_sb3", body, command=command)


if __name__ == "__main__":
    main()
