"""`rlpipe` (and a notebook's kernel) in a process of its own, without paying rlpipe's imports
again.

A fresh Python that imports rlpipe (torch, tensordict, TorchRL, MuJoCo) spends about 5 s of CPU
before its first line of work; the suite starts dozens of such processes. Here one server per
test process imports rlpipe once (multiprocessing's forkserver, with this module preloaded) and
forks a child per command: a real process with its own pid, signals, exit code, working folder,
environment and output files, in the state `rlpipe` has after its imports, which then runs the
console script's `main` as the console script does and ends as it ends (``atexit`` handlers
included). A Jupyter kernel starts the same way (``kernel``: tests/test_notebooks.py): its
namespace is a fresh kernel's; only the modules the notebook imports are already loaded.

What a fork cannot give is a process whose imports ran under another environment: a variable
read while rlpipe imports (MuJoCo's and PyOpenGL's renderer choice) was read once, by the
server. `fresh_needed` names them; such a command runs as a new Python (conftest.rlpipe does
that), and so do the tests of the console script itself (tests/test_runs.py,
tests/test_packaging.py).
"""

from __future__ import annotations

import atexit
import multiprocessing
import os
import resource
import subprocess
import sys
from pathlib import Path

from rlpipe.cli import main  # the imports every child inherits

IMPORT_TIME_ENV = ("MUJOCO_GL", "PYOPENGL_PLATFORM")
"""Environment variables read while rlpipe imports (the renderer's backend)."""
EXE = str(Path(sys.executable).with_name("rlpipe"))

_context = multiprocessing.get_context("forkserver")
_context.set_forkserver_preload([__name__])


def fresh_needed(env: dict | None) -> bool:
    """Whether a command with these environment overrides needs a new Python."""
    return any(key in (env or {}) and env[key] != os.environ.get(key) for key in IMPORT_TIME_ENV)


def _enter(cwd: str, env: dict) -> None:
    """A child's start: its working folder and its whole environment."""
    os.chdir(cwd)
    os.environ.clear()
    os.environ.update(env)


def _leave() -> None:
    """A child's end as a program's: ``atexit`` handlers (a console script's exit runs them;
    multiprocessing's does not) and its output flushed."""
    atexit._run_exitfuncs()
    sys.stdout.flush()
    sys.stderr.flush()


def _run(args: list[str], cwd: str, env: dict, out: str, err: str, max_file_bytes: int | None):
    """The child: `rlpipe ARGS` in ``cwd`` under ``env``, its output in the files out and err."""
    _enter(cwd, env)
    for path, fd in ((out, 1), (err, 2)):
        target = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
        os.dup2(target, fd)
        os.close(target)
    if max_file_bytes is not None:  # what a full disk does to a write
        resource.setrlimit(resource.RLIMIT_FSIZE, (max_file_bytes, max_file_bytes))
    sys.argv = [EXE, *args]
    try:
        code = main(list(args))
    finally:
        _leave()
    sys.exit(code)


def _kernel(argv: list[str], cwd: str, env: dict):
    """The child: the kernel ``argv`` (``python -m ipykernel_launcher ARGS``) would start, in a
    session of its own as jupyter_client starts one (its signals go to its process group)."""
    os.setsid()
    _enter(cwd, env)
    sys.argv = [argv[0], *argv[3:]]
    from ipykernel import kernelapp

    try:
        kernelapp.launch_new_instance(argv=argv[3:])
    finally:
        _leave()


class Launched:
    """A started command, with what tests (and jupyter_client) use of subprocess.Popen."""

    def __init__(self, command: list[str], process):
        self.args, self._process = command, process
        self.pid = process.pid

    @property
    def returncode(self) -> int | None:
        return self._process.exitcode

    def poll(self) -> int | None:
        self._process.is_alive()  # reaps it if it has ended
        return self._process.exitcode

    def wait(self, timeout: float | None = None) -> int:
        self._process.join(timeout)
        if self._process.exitcode is None:
            raise subprocess.TimeoutExpired(self.args, timeout)
        return self._process.exitcode

    def send_signal(self, sig: int) -> None:
        if self._process.exitcode is None:
            os.kill(self.pid, sig)

    def terminate(self) -> None:
        self._process.terminate()

    def kill(self) -> None:
        self._process.kill()

    stdin = stdout = stderr = None  # its output goes to files (or the server's own)


def start(
    args: list[str],
    cwd: Path,
    env: dict,
    out: Path,
    err: Path,
    max_file_bytes: int | None = None,
) -> Launched:
    """`rlpipe ARGS` started in a child of the server; output to the files ``out`` and ``err``
    (no pipe can fill up); ``env`` is its whole environment."""
    process = _context.Process(
        target=_run,
        args=([*args], str(cwd), dict(env), str(out), str(err), max_file_bytes),
        name="rlpipe",
    )
    process.start()
    return Launched([EXE, *args], process)


def kernel(argv: list[str], cwd: str, env: dict) -> Launched:
    """A Jupyter kernel started in a child of the server: ``argv`` is the kernel spec's command
    (``python -m ipykernel_launcher -f CONNECTION_FILE``), ``env`` its whole environment."""
    if argv[1:3] != ["-m", "ipykernel_launcher"]:
        raise ValueError(f"not an ipykernel command: {argv}")
    process = _context.Process(target=_kernel, args=([*argv], str(cwd), dict(env)), name="kernel")
    process.start()
    return Launched(list(argv), process)


def run(
    args: list[str],
    cwd: Path,
    env: dict,
    out: Path,
    err: Path,
    timeout: float,
    max_file_bytes: int | None = None,
) -> subprocess.CompletedProcess:
    """`start`, then wait for its end, as subprocess.run does: killed on ``timeout`` (and
    TimeoutExpired raised); its output is left in the files."""
    process = start(args, cwd, env, out, err, max_file_bytes)
    try:
        code = process.wait(timeout)
    except subprocess.TimeoutExpired:
        process.kill()
        process.wait()
        raise
    return subprocess.CompletedProcess(process.args, code, out.read_text(), err.read_text())
