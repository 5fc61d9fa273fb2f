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
from functools import partial

PR_SET_PDEATHSIG = 1
INTERRUPTED = 130  # the shell's exit status for a process ended by SIGINT


class Interrupted(Exception):
    """The parent got SIGINT/SIGTERM (or its watched process died); the child group is dead."""


class TimedOut(Exception):
    """The child ran past its timeout; its group is dead."""


def die_with(parent: int) -> None:
    """SIGKILL this process when ``parent`` dies (Linux; best effort elsewhere), and exit now if
    it is gone already (it died before the request took effect)."""
    try:
        ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGKILL)
    except (OSError, AttributeError):  # not Linux: best effort
        pass
    if os.getppid() != parent:
        os._exit(1)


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
    proc = subprocess.Popen(cmd, start_new_session=True, preexec_fn=partial(die_with, os.getpid()), **popen)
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


class Forked:
    """``fn(*args)`` computed in a forked child process while the caller goes on with other work
    (on a second core: SWFG's curvature beside its partition, :func:`swfg.pipeline.extract`),
    or only so that the memory the work leaves behind goes with the child (fast_simplification's,
    :func:`swfg.coarse.coarse_mesh`). In a daemonic process (a ``multiprocessing.Pool`` worker),
    which may not fork children, the work is done in :meth:`result` instead.

    The child inherits the arguments' memory, so nothing is pickled on the way in; the result
    comes back pickled through a pipe. The child dies with its parent (:func:`die_with`) and
    with its process group (Ctrl-C in :func:`run` kills both at once). Use as a context manager:
    leaving it before :meth:`result` kills the child.

    ``timing`` after :meth:`result`: the child's own ``wall_s`` and ``cpu_s`` for ``fn``.
    """

    def __init__(self, fn, *args):
        import multiprocessing

        self.name = f"swfg-{getattr(fn, '__name__', 'work')}"
        self._done, self._value, self.timing, self._proc = False, None, None, None
        if multiprocessing.current_process().daemon:
            # a daemonic process (a multiprocessing.Pool worker) may not have children: the
            # work is then done here, when the result is asked for
            self._fn, self._args = fn, args
            return
        ctx = multiprocessing.get_context("fork")
        self._conn, child = ctx.Pipe(duplex=False)
        self._proc = ctx.Process(target=_forked_main, args=(child, os.getpid(), fn, args), daemon=True,
                                 name=self.name)
        self._proc.start()
        child.close()

    def result(self):
        """``fn(*args)``, waiting for the child; its exception is raised here."""
        if self._done:
            return self._value
        if self._proc is None:  # no child (a daemonic process): the work is done here
            w0, c0 = time.perf_counter(), time.process_time()
            self._value = self._fn(*self._args)
            self.timing = {"wall_s": time.perf_counter() - w0, "cpu_s": time.process_time() - c0}
        else:
            try:
                status, value, self.timing = self._conn.recv()
            except EOFError:
                self._proc.join()
                raise RuntimeError(f"{self.name} died (exit code {self._proc.exitcode})") from None
            finally:
                self._conn.close()
            self._proc.join()
            if status != "ok":
                raise value
            self._value = value
        self._done = True
        return self._value

    def close(self) -> None:
        """Kill the child unless it has delivered (idempotent)."""
        if self._proc is None:
            return
        if self._proc.is_alive():
            self._proc.kill()
        self._proc.join()
        self._conn.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def _forked_main(conn, parent, fn, args):
    import pickle
    import traceback

    die_with(parent)
    w0, c0 = time.perf_counter(), time.process_time()
    try:
        msg = ("ok", fn(*args))
    except BaseException as exc:  # sent back as it is when it pickles, else as its traceback
        try:
            pickle.dumps(exc)
            msg = ("error", exc)
        except Exception:
            msg = ("error", RuntimeError(traceback.format_exc()))
    timing = {"wall_s": time.perf_counter() - w0, "cpu_s": time.process_time() - c0}
    try:
        conn.send((*msg, timing))
    except OSError:  # the parent went away
        pass
    finally:
        conn.close()
