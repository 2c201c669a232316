"""The `rlpipe` command: train, eval, report, list (Hydra configs underneath).

    rlpipe train [experiment=NAME] [key=value ...]     a run from configs/experiment/NAME.yaml
    rlpipe train -m key=a,b [key=value ...]            a sweep: one run per combination
    rlpipe train -m key=a,b sweep.backend=ray          the sweep's runs as Ray tasks
    rlpipe train resume=RUN_DIR [key=value ...]        continue a run from its last checkpoint
    rlpipe train preset=FILE [key=value ...]           a preset file (a search's best.yaml)
    rlpipe tune experiment=NAME tune.trials=N [...]    a hyperparameter search (Optuna)
    rlpipe tune resume=TUNE_DIR [tune.KEY=VALUE ...]   continue a stopped search
    rlpipe eval RUN_DIR [episodes=N] [checkpoint=C]    the delivered policy on test episodes
    rlpipe export RUN_DIR format=torchscript|onnx      the greedy policy as a file (+ export.json)
    rlpipe record RUN_DIR [episodes=N] [out=FILE]      one mp4 of test episodes, returns drawn in
    rlpipe play RUN_DIR [episodes=N]                   MuJoCo's viewer (where a display exists)
    rlpipe report RUN_DIR [RUN_DIR ...] [out=FOLDER]   plots and report.md of runs and sweeps
    rlpipe list                                        experiments, environments, algorithms
    rlpipe --version                                   the version of rlpipe

A bad config or bad input ends with one line on stderr naming what is wrong and what is
allowed, exit code 2, and no run folder.
"""

from __future__ import annotations

import logging
import sys
import warnings

from rlpipe.config import RlpipeError

USAGE = __doc__.split("\n\n")[1]


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    # TorchRL's INFO lines (storage initialised, ...) would bury rlpipe's own closing lines.
    logging.getLogger("torchrl").setLevel(logging.WARNING)
    try:
        return _dispatch(argv)
    except RlpipeError as err:
        print(f"rlpipe: error: {err}", file=sys.stderr)
        return getattr(err, "exit_code", 2)
    except KeyboardInterrupt:
        print("rlpipe: interrupted", file=sys.stderr)
        return 130


def _dispatch(argv: list[str]) -> int:
    if not argv or argv[0] in ("-h", "--help", "help"):
        print(f"usage:\n{USAGE}")
        return 0 if argv else 2
    command, rest = argv[0], argv[1:]
    if command in ("--version", "-V", "version"):
        from rlpipe import __version__

        print(f"rlpipe {__version__}")
        return 0
    if command == "train":
        return _train(rest)
    if command == "tune":
        return _tune(rest)
    if command in RUN_COMMANDS:
        return {"eval": _eval, "export": _export, "record": _record, "play": _play}[command](rest)
    if command == "list":
        return _list()
    if command == "report":
        return _report(rest)
    raise RlpipeError(
        f"unknown command {command!r}; allowed: train, tune, eval, export, record, play, "
        "report, list, --version"
    )


def _overrides(args: list[str]) -> list[str]:
    for arg in args:
        if "=" not in arg:
            raise RlpipeError(
                f"argument {arg!r} is not key=value; allowed: key=value overrides "
                "(e.g. experiment=mars_rover_value_iteration seed=1)"
            )
    return list(args)


def _train(args: list[str]) -> int:
    from rlpipe.algos.registry import train_run
    from rlpipe.config import compose_run, read_preset
    from rlpipe.run import session

    if args and args[0] in ("-m", "--multirun"):
        from rlpipe.scale.sweep import run_sweep

        return run_sweep(_overrides(args[1:]), train=train_run)
    overrides = _overrides(args)
    resume, overrides = _take("resume", overrides)
    preset, overrides = _take("preset", overrides)
    if resume and preset:
        raise RlpipeError("resume= and preset= do not go together; allowed: one of them")
    if resume:
        composed = session.compose_resume(resume, overrides)
    else:
        composed = compose_run([*(read_preset(preset) if preset else []), *overrides])
    return train_run(composed)


def _take(key: str, overrides: list[str]) -> tuple[str | None, list[str]]:
    """The last ``key=VALUE`` of ``overrides`` (None if absent), and the others."""
    values = [o.split("=", 1)[1] for o in overrides if o.split("=", 1)[0] == key]
    return (values[-1] if values else None), [o for o in overrides if o.split("=", 1)[0] != key]


def _tune(args: list[str]) -> int:
    from rlpipe.algos.registry import train_run
    from rlpipe.scale.tune import resume_search, start_search

    resume, overrides = _take("resume", _overrides(args))
    if resume:
        return resume_search(resume, overrides, train=train_run)
    return start_search(overrides, train=train_run)


RUN_COMMANDS = {
    # command: {option: what it takes}; "checkpoint" is delivered|latest|best|confirmed|FRAMES
    "eval": {"episodes": "int>=1", "video": "int>=0", "checkpoint": "checkpoint"},
    "export": {"format": "torchscript|onnx", "checkpoint": "checkpoint", "out": "file"},
    "record": {"episodes": "int>=1", "checkpoint": "checkpoint", "out": "file"},
    "play": {"episodes": "int>=1", "checkpoint": "checkpoint"},
}


def _run_options(command: str, args: list[str]) -> tuple[str, dict[str, int | str]]:
    """RUN_DIR and the checked options of a command that reads a run folder."""
    allowed = RUN_COMMANDS[command]
    usage = " ".join(f"[{k}={v.split('>')[0].upper()}]" for k, v in allowed.items())
    if not args or "=" in args[0]:
        raise RlpipeError(
            f"rlpipe {command} needs a run folder first; allowed: rlpipe {command} RUN_DIR {usage}"
        )
    from rlpipe.run.checkpoint import CHOICES
    from rlpipe.run.shipped import resolve

    options: dict[str, int | str] = {}
    for item in _overrides(args[1:]):
        key, value = item.split("=", 1)
        kind = allowed.get(key)
        if kind is None:
            raise RlpipeError(
                f"{key}={value!r} is not an option of rlpipe {command}; allowed: "
                + ", ".join(allowed)
            )
        if kind == "checkpoint" and value not in CHOICES and not value.isdigit():
            what = f"{', '.join(CHOICES)} or a frame count"
        elif kind.startswith("int") and not (value.isdigit() and int(value) >= int(kind[-1])):
            what = f"an integer >= {kind[-1]}"
        elif "|" in kind and value not in kind.split("|"):
            what = ", ".join(kind.split("|"))
        else:
            options[key] = int(value) if kind.startswith("int") else value
            continue
        raise RlpipeError(f"{key}={value!r} is not allowed; allowed: {what}")
    return resolve(args[0]), options


def _eval(args: list[str]) -> int:
    from rlpipe.analysis.evaluation import evaluate_run

    run_dir, options = _run_options("eval", args)
    result = evaluate_run(run_dir, **options)
    for key, value in result.items():
        print(f"{key:24s} {value}")
    return 0


def _export(args: list[str]) -> int:
    from rlpipe.analysis.export import export_run

    run_dir, options = _run_options("export", args)
    if "format" not in options:
        raise RlpipeError(
            "rlpipe export needs format=torchscript or format=onnx; allowed: rlpipe export "
            "RUN_DIR format=torchscript|onnx [checkpoint=C] [out=FILE]"
        )
    path = export_run(
        run_dir, options["format"], options.get("checkpoint", "delivered"), options.get("out")
    )
    print(f"export: {path} and {path.with_name('export.json')}")
    return 0


def _record(args: list[str]) -> int:
    from rlpipe.analysis.record import record_run

    run_dir, options = _run_options("record", args)
    path, frames = record_run(run_dir, **options)
    print(f"record: {path} ({frames} frames)")
    return 0


def _play(args: list[str]) -> int:
    from rlpipe.analysis.record import play_run

    run_dir, options = _run_options("play", args)
    return play_run(run_dir, **options)


def _report(args: list[str]) -> int:
    from rlpipe.analysis.report import DEFAULT_LANDINGS, write_report

    folders = [a for a in args if "=" not in a]
    options = {"out": None, "episodes": DEFAULT_LANDINGS}
    for item in args:
        if "=" not in item:
            continue
        key, value = item.split("=", 1)
        if key not in options:
            raise RlpipeError(f"{key}={value!r} is not a report option; allowed: out, episodes")
        if key == "episodes" and not (value.isdigit() and int(value) >= 1):
            raise RlpipeError(f"episodes={value!r} is not allowed; allowed: an integer >= 1")
        options[key] = int(value) if key == "episodes" else value
    if not folders:
        raise RlpipeError(
            "rlpipe report needs a run folder; allowed: rlpipe report RUN_DIR [RUN_DIR ...] "
            "[out=FOLDER] [episodes=N]"
        )
    from rlpipe.run.shipped import resolve

    print(f"report: {write_report([resolve(f) for f in folders], **options)}")
    return 0


def _list() -> int:
    from importlib import resources

    import gymnasium as gym

    from rlpipe.algos.registry import ALGOS
    from rlpipe.config import options
    from rlpipe.run.worlds import ENVS

    folder = resources.files("rlpipe.configs").joinpath("experiment")
    print("experiments (rlpipe train experiment=NAME):")
    for name in options("experiment"):
        lines = folder.joinpath(f"{name}.yaml").read_text().splitlines()
        about = next((ln[1:].strip() for ln in lines[1:] if ln.startswith("#")), "")
        print(f"  {name:36s} {about}")
    print("environments (env=NAME):")
    for name in options("env"):
        print(f"  {name}")
    print("env factories (env.name):  " + ", ".join(ENVS))
    print("Gymnasium ids: " + ", ".join(sorted(i for i in gym.registry if i.startswith("rlpipe/"))))
    print("algorithms (algo=NAME):    " + ", ".join(ALGOS))
    from rlpipe.run.shipped import names

    shipped = names()
    if shipped:
        print("trained policies (rlpipe eval|record|play|export NAME): " + ", ".join(shipped))
    return 0


if __name__ == "__main__":
    warnings.simplefilter("default")
    sys.exit(main())
