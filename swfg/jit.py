"""The numba kernels, compiled ahead of time at install and just in time otherwise.

Loading numba to run a kernel costs a process ~130 MB of resident memory and 0.5-1 s: its 179 MB
LLVM library is mapped (78-108 MB of it resident, depending on the page cache), its type system
and CPU target take ~35 MB private. That is half the peak RSS of an extraction job at 60k faces
(issue 14.3). So every kernel declares the argument types it is called with (``aot=``), and
``make`` compiles them into one extension module, ``swfg._kernels`` (``python -m swfg.jit``,
numba's pycc, for this machine's CPU). A call whose arguments have exactly a declared type runs
that compiled code without importing numba; any other call, or any call when the module is
missing or stale, compiles with numba as before. Both are the same LLVM code from the same
source, so they give the same bits (tested).

An export is named after its kernel, its argument types, the kernel modules' source and the CPU,
so a module built before an edit of a kernel module, or on another CPU (a venv shared across a
cluster), is never called: its names do not match. numba's own compilations are cached on disk
by the sources they can compile in (:func:`_enable_caching`).
"""
from __future__ import annotations

import functools
import hashlib
import importlib
import inspect
import os
import sys
import threading
import types
from pathlib import Path

import numpy as np

#: the modules that define kernels; their sources name the exports (``_stamp``)
KERNEL_MODULES = ("npsum", "closest", "graph_walk", "vsa", "patches", "merge", "curvature")
MODULE = "_kernels"

_KERNELS: dict[str, "Kernel"] = {}
_ALIGNED, _WRITEABLE = 0x100, 0x400  # NPY_ARRAY_ALIGNED, NPY_ARRAY_WRITEABLE
#: a scalar argument's numba type, as ``numba.typeof`` gives it
_SCALARS = {bool: "bool", np.bool_: "bool", int: "int64", np.int64: "int64", np.int32: "int32",
            float: "float64", np.float64: "float64", np.float32: "float32"}


def njit(aot=(), **options):
    """``numba.njit(cache=True, **options)`` that also runs the kernel compiled ahead of time.

    Parameters
    ----------
    aot : sequence of str
        Argument types to compile ahead of time, each in numba's notation without a return type,
        e.g. ``"int64[::1], float64[:, ::1], int64"``. Only calls from Python need them; a kernel
        called only by kernels (``inline="always"`` ones above all) declares none.
    """
    options.setdefault("cache", True)

    def wrap(fn):
        k = Kernel(fn, options, tuple(aot))
        _KERNELS[k.name] = k
        _record_source(fn.__module__)
        return k

    return wrap


class Kernel:
    """A numba kernel: the compiled-ahead export for its arguments' types, else numba's dispatcher.
    ``py_func`` is the Python function, as on a numba dispatcher."""

    def __init__(self, fn, options, aot):
        functools.update_wrapper(self, fn)
        self.py_func, self.options, self.aot = fn, options, aot
        self.name = f"{fn.__module__}.{fn.__qualname__}"
        self._signature = inspect.signature(fn)
        self._n_params = len(self._signature.parameters)
        self._dispatcher = None
        self._by_key: dict[tuple, object] = {}  # argument types -> what runs them

    def __call__(self, *args, **kwargs):
        if kwargs or len(args) < self._n_params:  # as Python binds the call, with its errors
            bound = self._signature.bind(*args, **kwargs)
            bound.apply_defaults()
            args = bound.args
        key = tuple(map(type_key, args))
        f = self._by_key.get(key)
        if f is None:
            f = self._by_key[key] = _exported(self.name, key) or self.dispatcher()
        return f(*args)

    def __reduce__(self):  # pickled by name, as a function is
        return (_named, (self.py_func.__module__, self.py_func.__qualname__))

    def dispatcher(self):
        """numba's dispatcher of this kernel (imports numba). The kernels it calls are bound to
        their dispatchers in a copy of its module's globals, as numba types only dispatchers."""
        if self._dispatcher is None:
            import numba

            g = dict(self.py_func.__globals__)
            fn = types.FunctionType(self.py_func.__code__, g, self.py_func.__name__,
                                    self.py_func.__defaults__, self.py_func.__closure__)
            fn.__qualname__, fn.__module__ = self.py_func.__qualname__, self.py_func.__module__
            options = dict(self.options, cache=False)
            self._dispatcher = numba.njit(**options)(fn)
            if self.options.get("cache"):
                _enable_caching(self._dispatcher, self.py_func.__module__)
            for name, v in g.items():  # after: kernels of one module refer to each other
                if isinstance(v, Kernel):
                    g[name] = v.dispatcher()
        return self._dispatcher


#: guards numba's cache directory setting while one dispatcher's cache is made
_CACHE_LOCK = threading.Lock()
#: per module that defines kernels, a digest of its source as it was imported (recorded as it
#: defines its first kernel): what numba compiles, even when the file is edited later
_SOURCES: dict[str, str] = {}


def _file(module: str) -> str | None:
    """The file the imported ``module`` was loaded from, None for one without (a notebook's)."""
    return getattr(sys.modules.get(module), "__file__", None)


def _record_source(module: str) -> None:
    if module not in _SOURCES:
        f = _file(module)
        try:
            _SOURCES[module] = hashlib.sha1(Path(f).read_bytes()).hexdigest() if f else ""
        except OSError:  # no readable source (a zip, a frozen module): its name only
            _SOURCES[module] = ""


_record_source(__name__)  # the dispatchers' options are this file's


def _enable_caching(dispatcher, module: str) -> None:
    """numba's on-disk cache for ``dispatcher``, a kernel of ``module``, in a directory named by
    the sources of its module and of every kernel module it can call (:func:`_sources_digest`):
    numba checks a cached kernel against its own file only, so a kernel that calls a kernel of
    another module, edited since, ran that kernel's old code (tested). The directory is
    ``numba-<digest>`` in the user's ``NUMBA_CACHE_DIR``, else in the ``__pycache__`` beside the
    module, else (not writable: a shared venv) in numba's per-user cache; the directories of
    older sources stay. A module without a file (a notebook's) gets numba's own places."""
    from numba.core import config
    from numba.misc.appdirs import AppDirs

    with _CACHE_LOCK:  # numba reads the setting once, when the cache is made
        user = config.CACHE_DIR
        name = f"numba-{_sources_digest(module)}"
        f = _file(module)
        if user:
            path = Path(user) / name
        elif f and _writable(Path(f).parent / "__pycache__" / name):
            path = Path(f).parent / "__pycache__" / name
        else:
            path = Path(AppDirs(appname="numba", appauthor=False).user_cache_dir) / name
        config.CACHE_DIR = str(path)
        try:
            dispatcher.enable_caching()
        finally:
            config.CACHE_DIR = user


def _writable(path: Path) -> bool:
    try:
        path.mkdir(parents=True, exist_ok=True)
        return os.access(path, os.W_OK | os.X_OK)
    except OSError:
        return False


@functools.lru_cache(maxsize=None)
def _sources_digest(module: str) -> str:
    """A digest of this file and of the sources, as imported, of ``module`` and of every module
    whose kernels its namespace holds, and so on: the kernels a kernel of ``module`` can call and
    the constants of their modules (not plain numba functions of other packages)."""
    seen, todo = set(), [module]
    while todo:
        m = todo.pop()
        if m not in seen:
            seen.add(m)
            names = getattr(sys.modules.get(m), "__dict__", {})
            todo += [v.py_func.__module__ for v in names.values() if isinstance(v, Kernel)]
    h = hashlib.sha1(_SOURCES.get(__name__, "").encode())
    for m in sorted(seen):
        h.update(f"{m}:{_SOURCES.get(m, '')};".encode())
    return h.hexdigest()[:16]


def _named(module: str, qualname: str) -> "Kernel":
    return getattr(importlib.import_module(module), qualname)


def type_key(a) -> tuple | str:
    """The part of ``numba.typeof(a)`` a compiled export depends on: an array's dtype, ndim,
    layout (1 C, 2 F, 0 any: numpy's flag bits, C first as numba has it) and its aligned and
    writeable bits; a scalar's type. Anything else (ndarray subclasses such as masked arrays, an
    int beyond int64) gets a key no export has, so numba decides what it is."""
    t = type(a)
    if t is np.ndarray:
        f = a.flags.num
        return (a.dtype, a.ndim, (f & 1) or (f & 2), f & (_ALIGNED | _WRITEABLE))
    if t is int and not -2**63 <= a < 2**63:
        return "int beyond int64"
    return _SCALARS.get(t, t.__qualname__)


def ready() -> bool:
    """Whether a kernel call here costs no import of numba: the compiled module is current, or
    numba is loaded already. Code with a Python path beside a kernel (for processes that never
    load numba) takes the kernel then."""
    return _module() is not None or "numba" in sys.modules


@functools.lru_cache(maxsize=None)
def _stamp() -> str:
    """The kernel modules' sources, this file's and the CPU's model and flags (/proc/cpuinfo)."""
    h = hashlib.sha1()
    here = Path(__file__).parent
    for name in ("jit", *KERNEL_MODULES):
        h.update((here / f"{name}.py").read_bytes())
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if not line.strip():
                    break  # the first CPU's block
                if line.startswith(("vendor_id", "cpu family", "model", "flags")):
                    h.update(line.encode())
    except OSError:
        pass
    return h.hexdigest()


def export_name(kernel: str, key: tuple) -> str:
    """The compiled module's name for the kernel named ``kernel`` (``module.function``) called
    with arguments of types ``key``."""
    digest = hashlib.sha1(repr((kernel, key, _stamp())).encode()).hexdigest()[:16]
    return f"{kernel.rsplit('.', 1)[-1]}_{digest}"


@functools.lru_cache(maxsize=None)
def _module():
    if os.environ.get("SWFG_JIT_ONLY"):
        return None
    try:
        mod = importlib.import_module(f"{__package__}.{MODULE}")
    except ImportError:  # not built (no C compiler at install), or built against another numpy
        return None
    return mod if hasattr(mod, "stamp_" + _stamp()[:12]) else None


def _exported(kernel: str, key: tuple):
    mod = _module()
    return None if mod is None else getattr(mod, export_name(kernel, key), None)


def _numba_key(t) -> tuple | str:
    """:func:`type_key` of a numba type."""
    from numba import types as nt
    from numba.np.numpy_support import as_dtype

    if isinstance(t, nt.Array):
        return (as_dtype(t.dtype), t.ndim, {"C": 1, "F": 2, "A": 0}[t.layout],
                (_ALIGNED if t.aligned else 0) | (_WRITEABLE if t.mutable else 0))
    return str(t)


def declared(kernel: "Kernel") -> list[tuple[tuple, tuple]]:
    """``(numba argument types, type key)`` of each of ``kernel``'s declared ``aot`` types."""
    from numba.core import sigutils

    out = []
    for decl in kernel.aot:
        args, _ = sigutils.normalize_signature(f"({decl},)")
        out.append((tuple(args), tuple(map(_numba_key, args))))
    return out


def build(out_dir: Path | None = None) -> Path:
    """Compile every kernel's declared argument types into ``swfg/_kernels*.so``.

    Run in a process that has not imported numba (``python -m swfg.jit``): every kernel is
    compiled afresh, in a cache of its own, because numba's on-disk cache checks an entry only
    against its kernel's own file, not those of the kernels it calls in other modules.

    Returns
    -------
    Path of the extension module written.
    """
    import tempfile
    import warnings

    from .io import atomic_write

    if "numba" in sys.modules:
        raise RuntimeError("swfg.jit.build() needs a process that has not imported numba: python -m swfg.jit")
    out_dir = Path(out_dir or Path(__file__).parent)
    with tempfile.TemporaryDirectory() as cache, tempfile.TemporaryDirectory() as tmp:
        os.environ["NUMBA_CACHE_DIR"] = cache
        from numba.pycc import CC

        for m in KERNEL_MODULES:
            importlib.import_module(f"{__package__}.{m}")
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # pycc's pending deprecation
            cc = CC(MODULE)
        cc.output_dir, cc.target_cpu, cc.verbose = tmp, "host", False
        # the stamp: a module whose stamp differs is not used at all
        cc.export("stamp_" + _stamp()[:12], "int64()")(_zero)
        for k in _KERNELS.values():
            for args, key in declared(k):
                d = k.dispatcher()
                d.compile(args)
                ret = d.overloads[args].signature.return_type
                # a wrapper that calls the dispatcher keeps the kernel's own options (pycc
                # compiles what it exports with numba's default ones: error_model="python")
                names = ", ".join(f"a{i}" for i in range(len(args)))
                ns = {"kernel": d}
                exec(f"def call({names}):\n    return kernel({names})\n", ns)
                cc.export(export_name(k.name, key), ret(*args))(ns["call"])
        cc.compile()
        built = next(Path(tmp).glob(f"{MODULE}.*.so"))
        return atomic_write(out_dir / built.name, built.read_bytes())  # an import sees old or new


def _zero():
    return 0


def main(argv=None) -> int:
    """``python -m swfg.jit [--if-needed]``: compile the kernels ahead of time (``--if-needed``:
    only when the module is missing or stale: another source, another CPU)."""
    from swfg import jit  # the module the kernels register with, not a copy run as __main__

    if "--if-needed" in (sys.argv[1:] if argv is None else argv) and jit._module() is not None:
        return 0
    print(f"compiled the kernels ahead of time: {jit.build()}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
