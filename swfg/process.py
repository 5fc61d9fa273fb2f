"""Long work in a child process that stops when it should: on SIGINT/SIGTERM, on a timeout, and
when its parent dies.

A Python signal handler only runs between bytecodes, so a process inside a numba kernel, a
sparse factorisation or a MeshLab call would ignore Ctrl-C for minutes. The work therefore runs in
a child in its own process group; this (idle) parent catches the signal, kills the whole group
at once and returns. The child asks the kernel for SIGKILL when its parent dies
(``PR_SET_PDEATHSIG``), so no child outlives a killed parent, and a parent can also watch a pid
of its own (the workflow's Snakemake) and stop when that one disappears.
"""
from __future__ import annotations

import ctypes
import os
import signal
import subprocess
import time

PR_SET_PDEATHSIG = 1
INTERRUPTED = 130  # the shell's exit status for a process ended by SIGINT


class Interrupted(Exception):
    """The parent got SIGINT/SIGTERM (or its watched process died); the child group is dead."""


class TimedOut(Exception):
    """The child ran past its timeout; its group is dead."""


def _die_with_parent(parent: int):
    def preexec():
        try:
            ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGKILL)
        except (OSError, AttributeError):  # not Linux: best effort
            pass
        if os.getppid() != parent:  # the parent died before prctl took effect
            os._exit(1)
    return preexec


def alive(pid: int) -> bool:
    """The process exists and is not a zombie (an exited process its parent has not reaped)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    try:
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return True


def run(cmd, *, timeout: float | None = None, watch_pid: int | None = None, **popen) -> int:
    """Run ``cmd`` in a child process group and wait for it.

    Parameters
    ----------
    cmd : argv list
    timeout : seconds, or None
    watch_pid : stop (as for a signal) when this process no longer exists
    popen : passed to ``subprocess.Popen`` (stdout, stderr, env, ...)

    Returns
    -------
    the child's exit status (negative: killed by that signal)

    Raises
    ------
    Interrupted, TimedOut
        after killing the child's process group.
    """
    got = []
    handlers = {}

    def on_signal(signum, frame):
        got.append(signum)

    for sig in (signal.SIGINT, signal.SIGTERM):
        try:
            handlers[sig] = signal.signal(sig, on_signal)
        except ValueError:  # not the main thread: the caller handles signals
            pass
    proc = subprocess.Popen(cmd, start_new_session=True, preexec_fn=_die_with_parent(os.getpid()), **popen)
    deadline = None if timeout is None else time.monotonic() + timeout
    try:
        while True:
            try:
                return proc.wait(timeout=0.1)
            except subprocess.TimeoutExpired:
                pass
            if got or (watch_pid is not None and not alive(watch_pid)):
                _kill_group(proc)
                raise Interrupted(signal.Signals(got[0]).name if got else f"process {watch_pid} is gone")
            if deadline is not None and time.monotonic() > deadline:
                _kill_group(proc)
                raise TimedOut(f"no result after {timeout:g} s")
    finally:
        if proc.poll() is None:  # an exception of our own: never leave the child behind
            _kill_group(proc)
        for sig, h in handlers.items():
            signal.signal(sig, h)


def _kill_group(proc: subprocess.Popen) -> None:
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
    proc.wait()
