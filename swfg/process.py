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


class Starved(Exception):
    """A :class:`Worker`'s child, waited for, got almost no CPU (``wait(starved=)``): other
    processes have the cores of a child at :func:`lowest_priority`, or it sleeps or is blocked.
    It is still running."""


def die_with(parent: int) -> None:
    """SIGKILL this process when ``parent`` dies (Linux; best effort elsewhere), and exit now if
    it is gone already (it died before the request took effect)."""
    try:
        ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGKILL)
    except (OSError, AttributeError):  # not Linux: best effort
        pass
    if os.getppid() != parent:
        os._exit(1)


def lowest_priority() -> None:
    """Let this process run only on a core that nothing else wants: SCHED_IDLE (Linux), else
    nice 19. Irreversible for an unprivileged process (a return to SCHED_OTHER needs an
    RLIMIT_NICE of 20), so only for work that comes last in a process's life."""
    try:
        os.sched_setscheduler(0, os.SCHED_IDLE, os.sched_param(0))
    except (AttributeError, OSError):
        try:
            os.nice(19)
        except OSError:
            pass


def cores_taken(ours: int) -> bool:
    """Other work wants every core right now: the machine's runnable tasks (Linux
    ``/proc/loadavg``, a snapshot) less ``ours``, the caller's own computing processes, are at
    least the cores this process may run on (its affinity; a cgroup's CPU quota is not seen).
    False when unknown."""
    try:
        with open("/proc/loadavg") as fh:
            running = int(fh.read().split()[3].split("/")[0])
    except (OSError, ValueError, IndexError):
        return False
    try:
        cores = len(os.sched_getaffinity(0))  # the cores this process may use
    except (AttributeError, OSError):
        cores = os.cpu_count() or 1
    return running - ours >= cores


def cpu_seconds(pid: int) -> float | None:
    """CPU time (user + system) process ``pid`` has used so far (Linux ``/proc``), None when unknown."""
    try:
        with open(f"/proc/{pid}/stat") as fh:
            f = fh.read().rsplit(")", 1)[1].split()
        return (int(f[11]) + int(f[12])) / os.sysconf("SC_CLK_TCK")
    except (OSError, ValueError, IndexError):
        return None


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


#: the window over which a waited-for child's CPU share is judged (/proc counts in 10 ms ticks)
STARVED_WINDOW = 0.2
#: the longest :meth:`Worker.close` waits for its killed child to exit
EXIT_WAIT = 0.1


class Worker:
    """``fn(*args, *job)`` for each ``job`` submitted, computed in order in one forked child
    process while the caller goes on with other work (on a second core: the objective of one
    search candidate while the next is built, :func:`swfg.search.search`). With ``fork=False``,
    and in a daemonic process (a ``multiprocessing.Pool`` worker), which may not fork children,
    each job is computed in place instead, when its result is asked for (``forked`` is then
    False).

    The child inherits ``args`` by fork, so nothing of them is pickled; each ``job`` goes to it
    pickled and each result comes back pickled. The child reads jobs on a thread of its own, so a
    caller that submits several jobs before asking for any result never blocks on a full pipe.
    The child dies with its parent (:func:`die_with`) and with its process group (Ctrl-C in
    :func:`run` kills both at once). Use as a context manager: leaving it kills the child.

    ``timing`` after each result: the child's own ``wall_s`` and ``cpu_s`` for that job.

    The child is forked at the first job, so it inherits what this process loaded until then:
    numba's compiled kernels above all. The search's scorer, forked before the first candidate
    was built, loaded them again itself, and in a fresh process that first load (numba's CPU
    target, ~0.2 s) came on top of this process's own: the search waited for both.
    """

    def __init__(self, fn, *args, fork: bool = True):
        import multiprocessing

        self.name = f"swfg-{getattr(fn, '__name__', 'work')}"
        self._fn, self._args, self.timing, self._proc, self._idle = fn, args, None, None, []
        self.forked = fork and not multiprocessing.current_process().daemon

    def meanwhile(self, tasks) -> None:
        """Callables for this process to run while it waits for a result of the child, one at a
        time, each once, in order (a wait overruns by at most the task under way): work needed
        later anyway, done in time that was idle; one that raises is dropped. In place (not
        forked), nothing waits: they are left to whoever needs their results."""
        self._idle = list(tasks)[::-1]

    def _start(self):
        import multiprocessing

        ctx = multiprocessing.get_context("fork")
        self._jobs, jobs = ctx.Pipe(duplex=False)[::-1]  # (parent's send end, child's receive end)
        self._results, results = ctx.Pipe(duplex=False)
        self._sent, self._got, self._early = 0, 0, {}
        self._proc = ctx.Process(target=_worker_main, args=(jobs, results, os.getpid(), self._fn, self._args),
                                 daemon=True, name=self.name)
        self._proc.start()
        jobs.close()
        results.close()

    def submit(self, *job):
        """Start ``fn(*args, *job)``; returns ``wait()``, which returns its value (waiting for the
        child) or raises its exception. ``wait(starved=s)`` raises :class:`Starved` instead
        when the child, waited for, gets less than ``s`` of a core over :data:`STARVED_WINDOW`
        (the job is then still pending; never where the CPU time is unknown)."""
        if not self.forked:
            return partial(self._in_place, job)
        if self._proc is None:
            self._start()
        k, self._sent = self._sent, self._sent + 1
        # never write to a child that has exited: after gmsh.initialize (which resets SIGPIPE to
        # its default) that would end this process silently; its result then says it died
        if self._proc.is_alive():
            try:
                self._jobs.send(job)
            except OSError:  # it exited just now
                pass
        return partial(self._result, k)

    def _in_place(self, job, starved=None):  # nothing to starve: computed here, now
        w0, c0 = time.perf_counter(), time.process_time()
        try:
            return self._fn(*self._args, *job)
        finally:
            self.timing = {"wall_s": time.perf_counter() - w0, "cpu_s": time.process_time() - c0}

    def _result(self, k, starved: float | None = None):
        while k not in self._early:  # the results come in the order the jobs were sent
            while self._idle and not self._results.poll():
                try:
                    self._idle.pop()()
                except Exception:  # optional work: whoever needs its result meets the error there
                    pass
            if starved is not None:
                self._fed(starved)
            try:
                self._early[self._got] = self._results.recv()
            except EOFError:
                self._proc.join()
                raise RuntimeError(f"{self.name} died (exit code {self._proc.exitcode})") from None
            self._got += 1
        status, value, self.timing = self._early.pop(k)
        if status != "ok":
            raise value
        return value

    def _fed(self, share: float) -> None:
        """Wait until a result is there, or raise :class:`Starved` when the child gets less than
        ``share`` of a core over a window of :data:`STARVED_WINDOW`."""
        t, c = time.perf_counter(), cpu_seconds(self._proc.pid)
        while c is not None and not self._results.poll(STARVED_WINDOW):
            t2, c2 = time.perf_counter(), cpu_seconds(self._proc.pid)
            if c2 is not None and c2 - c < share * (t2 - t):
                raise Starved(f"{self.name} got {c2 - c:.2f} s of CPU in {t2 - t:.2f} s")
            t, c = t2, c2

    def close(self) -> None:
        """Kill the child (idempotent). Its exit is waited for at most :data:`EXIT_WAIT`: a child
        at :func:`lowest_priority` needs a core to exit, and on a busy machine may wait seconds for
        one (it then exits when it gets one, and is reaped later)."""
        if self._proc is None or self._jobs.closed:
            return
        if self._proc.is_alive():
            self._proc.kill()
        self._proc.join(EXIT_WAIT)
        self._jobs.close()
        self._results.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class Forked:
    """``fn(*args)`` computed in a forked child process while the caller goes on with other work
    (on a second core: SWFG's curvature beside its partition, :func:`swfg.pipeline.extract`),
    or only so that the memory the work leaves behind goes with the child (fast_simplification's,
    :func:`swfg.coarse.coarse_mesh`): a :class:`Worker` with one job, started at once. In a
    daemonic process the work is done in :meth:`result` instead.

    Use as a context manager: leaving it before :meth:`result` kills the child. ``timing`` after
    :meth:`result`: the child's own ``wall_s`` and ``cpu_s`` for ``fn``.
    """

    def __init__(self, fn, *args):
        self._worker = Worker(fn, *args)
        self._wait, self._done, self._value = self._worker.submit(), False, None

    @property
    def timing(self):
        return self._worker.timing

    @property
    def _proc(self):
        return self._worker._proc

    def result(self):
        """``fn(*args)``, waiting for the child; its exception is raised here."""
        if not self._done:
            try:
                self._value = self._wait()
            finally:
                self._worker.close()  # it has delivered (or died): nothing more will come
            self._done = True
        return self._value

    def close(self) -> None:
        """Kill the child unless it has delivered (idempotent)."""
        self._worker.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def _worker_main(jobs, results, parent, fn, args):
    import pickle
    import queue
    import threading
    import traceback

    die_with(parent)
    todo = queue.SimpleQueue()

    def read():  # every job as soon as it is sent, so the parent's send never waits for us
        try:
            while True:
                todo.put(jobs.recv())
        except (EOFError, OSError):
            todo.put(None)

    threading.Thread(target=read, daemon=True).start()
    while (job := todo.get()) is not None:
        w0, c0 = time.perf_counter(), time.process_time()
        try:
            msg = ("ok", fn(*args, *job))
        except BaseException as exc:  # sent back as it is when it pickles both ways, else as its
            try:  # traceback (one that pickles but does not unpickle would break the parent's recv)
                pickle.loads(pickle.dumps(exc))
                msg = ("error", exc)
            except Exception:
                msg = ("error", RuntimeError(traceback.format_exc()))
        timing = {"wall_s": time.perf_counter() - w0, "cpu_s": time.process_time() - c0}
        try:
            results.send((*msg, timing))
        except OSError:  # the parent went away
            return
