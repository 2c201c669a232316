"""The student paper's direct landing, from its own agent to rlpipe's tuned
one, one change at a time, each rung over 5 seeds under the evaluation protocol: the delivered
policy's success on 1000 test episodes (Wilson 95% interval per seed; IQM with rliable's
stratified bootstrap interval across seeds), and the share of successful training episodes
("about 49% during training" in the paper; it reports 75% in testing).

Rungs (each adds one change to the one before):

0. ``paper_direct_landing``: the paper's agent as published ({6,4,6} network, Adadelta, gamma
   0.9, delta rewards, each finished episode trained on once from its stack), rlpipe's default
   readings of what the paper leaves open (docs/paper_readings.md);
1. + ``--readings``: the readings a search found, if given (``rlpipe tune
   experiment=paper_direct_landing``: its space, configs/tune/paper_direct_landing.yaml, holds
   what the paper leaves open and never its algorithm; best.yaml names the readings);
2. + rlpipe's reward terms: +-100 outcomes, -0.05 per step, shaping towards a soft touchdown;
3. + gamma 0.99;
4. + the gradient's norm clipped at 10 (the tuned preset's, rlpipe's DQN default), still the
   paper's network, Adadelta and episode stacks;
5. + a modern learner: 128x128, Adam, L2, replay, 3-step returns, soft targets: that is
   ``paper_direct_landing_tuned``.

    .venv/bin/python -m bench.paper_ladder [--seeds 5] [--jobs 2] [--readings K=V ...]
"""

from __future__ import annotations

import argparse
import json
import re
import subprocess
from pathlib import Path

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


CLIPPED = ("algo.gamma=0.99", "algo.max_grad_norm=10.0")
"""Gamma 0.99 and the tuned preset's gradient clipping (rlpipe's DQN default), on the paper's
network and Adadelta: at gamma 0.99 the unclipped Adadelta step diverges."""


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
        ("+ gradient norm clipped at 10", "paper_direct_landing", (*base, *REWARD, *CLIPPED)),
        ("+ a modern learner (the tuned preset)", "paper_direct_landing_tuned", base),
    ]


DIVERGED = re.compile(r"at frame (\d+): (\S+) is (\S+); allowed: finite values")
"""rlpipe's line when a run stops on a non-finite loss or gradient (algo.on_nonfinite=stop)."""


def run(experiment: str, seed: int, extra: tuple[str, ...]) -> dict:
    """The run's summary; a run that stops on a non-finite loss or gradient (it delivers no
    policy) is a record of that: ``diverged`` (the metric, its value) at ``diverged/frame``."""
    try:
        return run_experiment(experiment, seed, ("eval.video_episodes=0", *extra))
    except subprocess.CalledProcessError as err:
        found = DIVERGED.search((err.stderr or b"").decode(errors="replace"))
        if found is None:
            raise
        return {"diverged": f"{found[2]} {found[3]}", "diverged/frame": int(found[1])}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--jobs", type=int, default=2, help="runs at a time (each uses a core)")
    parser.add_argument("--readings", nargs="*", default=[], help="+env.options.K=V overrides")
    parser.add_argument(
        "--no-write", action="store_true", help="leave results.md and paper_ladder.json as they are"
    )
    add_fresh_option(parser, "paper_ladder")
    args = parser.parse_args()
    ladder = rungs(tuple(args.readings))
    jobs = [(k, seed) for k in range(len(ladder)) for seed in range(args.seeds)]
    store = RunStore("paper_ladder", fresh=args.fresh)

    def key(k: int, seed: int) -> str:  # a rung by what it runs, so --readings keep apart
        return run_key(ladder[k][1], seed, ladder[k][2])

    stored = store.run_many(
        {key(k, s): (run, ladder[k][1], s, ladder[k][2]) for k, s in jobs}, workers=args.jobs
    )
    results = {(k, s): stored[key(k, s)] for k, s in jobs}
    body, kept = report(ladder, results, args.seeds, args.readings)
    print(body)
    if not args.no_write:
        command = f".venv/bin/python -m bench.paper_ladder --seeds {args.seeds} --jobs {args.jobs}"
        if args.readings:
            command += " --readings " + " ".join(args.readings)
        write_section("paper_ladder", body, command=command)
        JSON.write_text(json.dumps({"readings": args.readings, "rungs": kept}, indent=1))


def report(ladder, results: dict, seeds: int, readings: list[str]) -> tuple[str, list[dict]]:
    """The section's text and the per-seed figures of each rung, from the stored runs
    ``results[rung, seed]``."""
    from rlpipe.analysis.seeds import iqm_interval

    rows, kept = [], []
    for k, (name, experiment, overrides) in enumerate(ladder):
        runs = [results[k, seed] for seed in range(seeds)]
        trained = [r for r in runs if "diverged" not in r]
        # a diverged run delivers no policy: it lands none of the test episodes
        tests = [r.get("eval/success_rate", 0.0) for r in runs]
        trains = [r.get("train/success_share", float("nan")) for r in trained]
        iqm, low, high = iqm_interval(tests)
        train_iqm = iqm_interval(trains) if trains else (float("nan"),) * 3
        per_seed = " / ".join(_seed_cell(r) for r in runs)
        minutes = np.median([r["time/total_s"] for r in trained]) / 60 if trained else np.nan
        returns = [r["eval/mean_return"] for r in trained]
        rows.append(
            [k, name, per_seed, f"{iqm:.1%} [{low:.1%}, {high:.1%}]",
             f"{train_iqm[0]:.1%} [{train_iqm[1]:.1%}, {train_iqm[2]:.1%}]"
             + (f" ({len(trained)} trained)" if len(trained) < len(runs) else ""),
             f"{np.mean(returns):.1f}" if returns else "-", f"{minutes:.1f}"]
        )  # fmt: skip
        kept.append(
            {
                "rung": k,
                "change": name,
                "experiment": experiment,
                "overrides": list(overrides),
                "test_success": tests,
                "test_success_interval": [
                    [r.get("eval/success_rate_low", 0.0), r.get("eval/success_rate_high", 0.0)]
                    for r in runs
                ],
                "diverged_at": [r.get("diverged/frame") for r in runs],
                "test_success_iqm": [iqm, low, high],
                "training_success": trains,
                "training_success_iqm": list(train_iqm),
                "test_mean_return": [r.get("eval/mean_return") for r in runs],
                "frames": [r.get("train/frames", r.get("diverged/frame")) for r in runs],
                "wall_s": [r.get("time/total_s") for r in runs],
            }
        )
    records = list(results.values())
    loads = [
        x for r in records for x in (r.get("load/before"), r.get("load/after")) if x is not None
    ]
    cores = sorted({tuple(r["cpus"]) for r in records if "cpus" in r})
    searched = " ".join(readings) or "none (rlpipe's default readings)"
    body = "\n\n".join(
        [
            f"Seeds 0 to {seeds - 1} (independent streams), each run on the core(s) "
            f"{' or '.join(str(list(c)) for c in cores) or 'any'}; load average (1 min) from "
            f"{min(loads, default=float('nan')):.2f} to {max(loads, default=float('nan')):.2f} "
            f"around the runs. Searched readings: {searched}. Test success: the delivered policy "
            f"on 1000 test episodes, the paper's soft touchdown at the first contact (a bounce is "
            f"a crash), Wilson 95% per seed; a run that stopped on a non-finite gradient "
            f"(rlpipe's default, algo.on_nonfinite=stop) delivered no policy and counts as "
            f"landing none. During training: the share of all training episodes "
            f"that succeeded (bench.common.training_success_share). IQM across seeds with "
            f"rliable's stratified bootstrap 95% interval. Minutes: median wall clock of a whole "
            f"run (training, validations, the test). The paper: {PAPER_TRAINING:.0%} during "
            f"training, {PAPER_TEST:.0%} (+-10) in testing.",
            markdown_table(
                [
                    "rung",
                    "change",
                    "test success per seed [Wilson 95%]",
                    "test IQM [95%]",
                    "during training IQM [95%]",
                    "mean test return",
                    "min",
                ],
                rows,
            ),
            _verdict(kept),
        ]
    )
    return body, kept


def _seed_cell(record: dict) -> str:
    if "diverged" in record:
        return f"diverged ({record['diverged']} at frame {record['diverged/frame']:,}; no policy)"
    return (
        f"{record['eval/success_rate']:.1%} [{record['eval/success_rate_low']:.1%}, "
        f"{record['eval/success_rate_high']:.1%}]"
    )


JSON = Path(__file__).with_name("paper_ladder.json")
"""The ladder's per-seed figures, for notebook 05."""


def _verdict(kept: list[dict]) -> str:
    """Whether each rung lands in the paper's range (test IQM within 75% +-10 points), as a
    line per rung."""
    lines = []
    for rung in kept:
        iqm, low, high = rung["test_success_iqm"]
        where = (
            "within"
            if abs(iqm - PAPER_TEST) <= 0.10
            else ("above" if iqm > PAPER_TEST else "below")
        )
        train = rung["training_success_iqm"][0]
        lines.append(
            f"- rung {rung['rung']} ({rung['change']}): test IQM {iqm:.1%} [{low:.1%}, "
            f"{high:.1%}], {where} the paper's {PAPER_TEST:.0%} +-10 "
            f"points; during training {train:.1%} against the paper's about {PAPER_TRAINING:.0%}"
        )
    return "\n".join(lines)


if __name__ == "__main__":
    main()
