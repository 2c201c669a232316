"""The student paper's direct landing (../shared/seeds/001), from its own agent to rlpipe's tuned
one, one change at a time, each rung over 5 seeds under the evaluation protocol: the delivered
policy's success on 1000 test episodes (Wilson 95% interval per seed; IQM with rliable's
stratified bootstrap interval across seeds), and the share of successful training episodes
("about 49% during training" in the paper; it reports 75% in testing).

Rungs (each adds one change to the one before):

0. ``paper_direct_landing``: the paper's agent as published ({6,4,6} network, Adadelta, gamma
   0.9, delta rewards, each finished episode trained on once from its stack), rlpipe's default
   readings of what the paper leaves open (docs/paper_readings.md);
1. + ``--readings``: the readings a search found (bench.paper_readings_search), if given;
2. + rlpipe's reward terms: +-100 outcomes, -0.05 per step, shaping towards a soft touchdown;
3. + gamma 0.99;
4. + a modern learner: 128x128, Adam, L2, replay, 3-step returns, soft targets: that is
   ``paper_direct_landing_tuned``.

    .venv/bin/python -m bench.paper_ladder [--seeds 5] [--jobs 2] [--readings K=V ...]
"""

from __future__ import annotations

import argparse
import os

import numpy as np

from bench.common import (
    RunStore,
    add_fresh_option,
    markdown_table,
    run_experiment,
    run_key,
    write_section,
)

PAPER_TEST, PAPER_TRAINING = 0.75, 0.49
REWARD = (
    "+env.options.outcome_reward=100.0",
    "+env.options.time_penalty=0.05",
    "+env.options.landing_shaping=20.0",
)


def rungs(readings: tuple[str, ...]) -> list[tuple[str, str, tuple[str, ...]]]:
    """(name, experiment, overrides) of each rung."""
    faithful = [("the paper's agent", "paper_direct_landing", ())]
    if readings:
        faithful.append(("+ the searched readings", "paper_direct_landing", readings))
    base = faithful[-1][2]
    return [
        *faithful,
        ("+ rlpipe's reward terms", "paper_direct_landing", (*base, *REWARD)),
        ("+ gamma 0.99", "paper_direct_landing", (*base, *REWARD, "algo.gamma=0.99")),
        ("+ a modern learner (the tuned preset)", "paper_direct_landing_tuned", base),
    ]


def run(experiment: str, seed: int, extra: tuple[str, ...]) -> dict:
    return run_experiment(experiment, seed, ("eval.video_episodes=0", *extra))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--jobs", type=int, default=2, help="runs at a time (each uses a core)")
    parser.add_argument("--readings", nargs="*", default=[], help="+env.options.K=V overrides")
    parser.add_argument("--no-write", action="store_true", help="leave results.md as it is")
    add_fresh_option(parser, "paper_ladder")
    args = parser.parse_args()
    from rlpipe.analysis.seeds import iqm_interval

    ladder = rungs(tuple(args.readings))
    load_before = os.getloadavg()[0]
    jobs = [(k, seed) for k in range(len(ladder)) for seed in range(args.seeds)]
    store = RunStore("paper_ladder", fresh=args.fresh)

    def key(k: int, seed: int) -> str:  # a rung by what it runs, so --readings keep apart
        return run_key(ladder[k][1], seed, ladder[k][2])

    stored = store.run_many(
        {key(k, s): (run, ladder[k][1], s, ladder[k][2]) for k, s in jobs}, workers=args.jobs
    )
    results = {(k, s): stored[key(k, s)] for k, s in jobs}
    rows = []
    for k, (name, _, _) in enumerate(ladder):
        runs = [results[k, seed] for seed in range(args.seeds)]
        tests = [r["eval/success_rate"] for r in runs]
        trains = [r.get("train/success_share", float("nan")) for r in runs]
        iqm, low, high = iqm_interval(tests)
        per_seed = " / ".join(
            f"{r['eval/success_rate']:.1%} [{r['eval/success_rate_low']:.1%}, "
            f"{r['eval/success_rate_high']:.1%}]"
            for r in runs
        )
        rows.append(
            [k, name, per_seed, f"{iqm:.1%} [{low:.1%}, {high:.1%}]", f"{np.nanmean(trains):.1%}",
             f"{np.mean([r['eval/mean_return'] for r in runs]):.1f}"]
        )  # fmt: skip
    readings = " ".join(args.readings) or "none (rlpipe's default readings)"
    body = "\n\n".join(
        [
            f"Seeds 0 to {args.seeds - 1}, {args.jobs} run(s) at a time, load average "
            f"{load_before:.2f} before and {os.getloadavg()[0]:.2f} after. Searched readings: "
            f"{readings}. Test success: the delivered policy on 1000 test episodes, the paper's "
            f"soft touchdown at the first contact (a bounce is a crash). During training: the "
            f"share of all training episodes that succeeded (bench.common."
            f"training_success_share). The paper: {PAPER_TRAINING:.0%} during training, "
            f"{PAPER_TEST:.0%} in testing.",
            markdown_table(
                [
                    "rung",
                    "change",
                    "test success per seed [Wilson 95%]",
                    "IQM [95%]",
                    "during training",
                    "mean test return",
                ],
                rows,
            ),  # fmt: skip
        ]
    )
    print(body)
    if not args.no_write:
        command = f".venv/bin/python -m bench.paper_ladder --seeds {args.seeds} --jobs {args.jobs}"
        if args.readings:
            command += " --readings " + " ".join(args.readings)
        write_section("paper_ladder", body, command=command)


if __name__ == "__main__":
    main()
