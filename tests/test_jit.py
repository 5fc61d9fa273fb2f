"""swfg.jit: the kernels compiled ahead of time, numba's dispatch otherwise."""
from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from swfg import jit

ROOT = Path(__file__).resolve().parents[1]
DTYPES = ("<f8", "<f4", "<i8", "<i4", "|b1", "|u1")


@st.composite
def arrays(draw):
    """Arrays of every layout numba tells apart: C, F, strided, read-only."""
    dt = draw(st.sampled_from(DTYPES))
    shape = tuple(draw(st.lists(st.integers(1, 4), min_size=1, max_size=3)))
    a = np.zeros(shape, dtype=dt)
    view = draw(st.sampled_from(("c", "t", "step", "rev")))
    if view == "t":
        a = a.T
    elif view == "step":
        a = a[::2]
    elif view == "rev":
        a = a[::-1]
    if draw(st.booleans()):
        a.flags.writeable = False
    return a


@settings(max_examples=300, deadline=None)
@given(st.one_of(arrays(), st.integers(-2**63, 2**63 - 1), st.floats(allow_nan=False), st.booleans(),
                 st.sampled_from((np.int64(3), np.int32(3), np.float64(0.5), np.float32(0.5), np.bool_(True)))))
def test_type_key_is_what_numba_types(a):
    """An export is picked by :func:`swfg.jit.type_key`; numba's own ``typeof`` is the reference."""
    import numba

    assert jit.type_key(a) == jit._numba_key(numba.typeof(a))


@pytest.mark.parametrize("a", [np.ma.masked_array([1.0, 1e300, 2.0], mask=[0, 1, 0]), np.zeros(3).view(np.matrix),
                               np.zeros(3, dtype=">f8"), np.zeros(()), 2**63, -2**63 - 1])
def test_what_no_export_takes(a):
    """ndarray subclasses, a non-native byte order, 0-d arrays and ints beyond int64 never get
    the key of a declared type (declared arrays are native, ≥ 1-d, plain ndarrays)."""
    import numba

    declared = {jit._numba_key(t) for t in (numba.float64[::1], numba.float64[:, ::1], numba.float64[:], numba.int64)}
    assert jit.type_key(a) not in declared


def test_masked_sum_is_numbas_answer():
    """A masked array goes to numba, which refuses it, instead of an export that would sum its
    masked values."""
    from swfg.npsum import npsum

    with pytest.raises(Exception):
        npsum(np.ma.masked_array([1.0, 1e300, 2.0], mask=[0, 1, 0]))


def test_calls_bind_as_python_does():
    """Defaults, keywords and the errors of a wrong call, as for the Python function."""
    from swfg.closest import near_faces_sq

    P, V, F = np.zeros((1, 3)), np.eye(3), np.array([[0, 1, 2]])
    face, nb = np.zeros(1, dtype=np.int64), np.full((1, 3), -1, dtype=np.int64)
    ref = near_faces_sq.py_func(P, V, F, face, nb, 0)
    for call in (lambda: near_faces_sq(P, V, F, face, nb), lambda: near_faces_sq(P, V, F, face, neighbors=nb),
                 lambda: near_faces_sq(P, V, F, face, nb, steps=0)):
        assert np.array_equal(call(), ref)
    for bad in (lambda: near_faces_sq(P, V, F, face), lambda: near_faces_sq(P, V, F, face, nb, P=P),
                lambda: near_faces_sq(P, V, F, face, nb, 0, 1), lambda: near_faces_sq(P, V, F, face, nb, step=1)):
        with pytest.raises(TypeError):
            bad()


def test_a_kernel_pickles_by_name():
    import pickle

    from swfg.npsum import npsum

    assert pickle.loads(pickle.dumps(npsum)) is npsum


def test_every_module_with_kernels_is_stamped():
    """A module whose kernels are not in the stamp could be edited under a stale compiled module."""
    found = {p.stem for p in (ROOT / "swfg").glob("*.py")
             if re.search(r"^from \.jit import njit", p.read_text(), re.M)}
    assert found == set(jit.KERNEL_MODULES)


@pytest.fixture
def compiled():
    """The compiled module; a skip only where make's build failed (and said why)."""
    mod = jit._module()
    if mod is None:
        failed = Path(sys.prefix, ".kernels-failed")
        if failed.is_file():
            pytest.skip("the kernels were not compiled ahead of time: "
                        + (failed.read_text().strip().splitlines() or ["(no message)"])[-1])
        pytest.fail("swfg._kernels is missing or stale: make builds it (python -m swfg.jit)")
    return mod


def test_every_declared_type_is_compiled(compiled):
    """Each kernel's ``aot`` types have their export, under the name a call looks up."""
    for m in jit.KERNEL_MODULES:
        __import__(f"swfg.{m}")
    declared = 0
    for k in jit._KERNELS.values():
        for decl, (_, key) in zip(k.aot, jit.declared(k)):
            assert hasattr(compiled, jit.export_name(k.name, key)), (k.name, decl)
            declared += 1
    assert declared >= 10


def test_calls_pick_the_export_or_numba(compiled, monkeypatch):
    """A declared type runs the export, another one numba's dispatcher; both give numpy's sum;
    a module of another stamp is not used."""
    from swfg.npsum import npsum

    a = np.random.default_rng(0).random(1000) * 10.0 ** np.random.default_rng(1).integers(-6, 6, 1000)
    assert npsum(a) == a.sum()
    assert npsum._by_key[(jit.type_key(a),)] is getattr(compiled, jit.export_name(npsum.name, (jit.type_key(a),)))
    s = a[::2]  # strided: not declared
    assert npsum(s) == s.sum() and npsum._by_key[(jit.type_key(s),)] is npsum.dispatcher()
    monkeypatch.setattr(jit, "_stamp", lambda: "another")
    jit._module.cache_clear()
    try:
        assert jit._module() is None
    finally:
        monkeypatch.undo()
        jit._module.cache_clear()
    assert jit._module() is compiled


def _extract(tmp_path, env):
    """A searched extraction in a fresh interpreter: its wireframe, labels and loaded modules."""
    import trimesh

    from swfg.io import write_mesh
    from swfg.mesh import normalize

    tm = trimesh.creation.icosphere(subdivisions=4)
    V = np.asarray(tm.vertices) * [1.0, 0.7, 0.4]
    ply = tmp_path / "m.ply"
    if not ply.exists():
        write_mesh(ply, normalize(V)[0], np.asarray(tm.faces))
    code = (
        "import json, sys\n"
        "from swfg import methods\n"
        "from swfg.mesh import load_mesh\n"
        f"V, F, _ = load_mesh({str(ply)!r}, repair=False)\n"
        "ext = methods.run('swfg.pipeline:extract', V, F, {}, method='swfg')\n"
        "print(json.dumps({'labels': ext.labels.tolist(), 'edges': ext.wireframe.edges().tolist(),\n"
        "    'curve': ext.search_curve, 'numba': 'numba' in sys.modules}))\n")
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True,
                         env=env)
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_an_extraction_compiled_ahead_is_numbas_to_the_bit(compiled, tmp_path):
    """The search and the extraction with the exports, without loading numba, and with numba's
    own compilation: the same search curve, patches and wireframe."""
    import os

    ahead = _extract(tmp_path, dict(os.environ))
    just_in_time = _extract(tmp_path, {**os.environ, "SWFG_JIT_ONLY": "1"})
    assert not ahead["numba"] and just_in_time["numba"]
    assert len(ahead["curve"]) >= 2 and len(ahead["edges"]) > 0
    for key in ("labels", "edges", "curve"):
        assert ahead[key] == just_in_time[key], key


CALLER = """
from swfg.jit import njit
from callee import g


@njit()
def f(x):
    return g(x) + 1
"""
CALLEE = """
from swfg.jit import njit


@njit()
def g(x):
    return x * {factor}
"""


def _f_of_3(tmp_path, env=(), then=""):
    """``caller.f(3)`` in a fresh interpreter with numba's on-disk cache, ``env`` added to its
    environment, the Python code ``then`` run before the call."""
    import os

    env = {**{k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}, **dict(env)}
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), str(tmp_path)])
    code = "import caller\n" + then + "print(caller.f(3))\n"
    out = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, env=env, capture_output=True, text=True,
                         check=True)
    return int(out.stdout)


#: where the cache goes: beside the modules; in the user's NUMBA_CACHE_DIR; in numba's per-user
#: cache (XDG_CACHE_HOME here) when the modules' directory cannot be written. Each: the
#: environment, the code run before the call, the directory of tmp_path the cache must be in
PLACES = {"beside": ({}, "", "__pycache__"),
          "NUMBA_CACHE_DIR": ({"NUMBA_CACHE_DIR": "{tmp}/numba cache"}, "", "numba cache"),
          "read-only": ({"XDG_CACHE_HOME": "{tmp}/xdg"}, "import swfg.jit\nswfg.jit._writable = lambda path: False\n",
                        "xdg")}


@pytest.mark.parametrize("place", PLACES)
def test_a_cached_kernel_runs_its_callees_new_code(tmp_path, place):
    """numba checks a cached kernel against its own file only: one that calls a kernel of another
    module, edited since, ran the callee's old code from numba's cache (4 here, not 7). The
    kernels are compiled by numba, in fresh interpreters."""
    env, then, where = PLACES[place]
    env = {k: v.format(tmp=tmp_path) for k, v in env.items()}
    (tmp_path / "caller.py").write_text(CALLER)
    (tmp_path / "callee.py").write_text(CALLEE.format(factor=1))
    assert _f_of_3(tmp_path, env, then) == 4
    cached = {p.parent.relative_to(tmp_path).parts[0] for p in tmp_path.rglob("*.nbi")}
    assert cached == {where}
    (tmp_path / "callee.py").write_text(CALLEE.format(factor=2) + "\n")
    assert _f_of_3(tmp_path, env, then) == 7


def test_a_kernel_compiled_after_its_callees_edit_is_cached_as_the_code_it_ran(tmp_path):
    """A process that imported the callee before its file was edited compiles the callee it
    imported (4); its cache entry must not be taken for the edited callee's (7)."""
    (tmp_path / "caller.py").write_text(CALLER)
    (tmp_path / "callee.py").write_text(CALLEE.format(factor=1))
    edit = f"open({str(tmp_path / 'callee.py')!r}, 'w').write({CALLEE.format(factor=2)!r})\n"
    assert _f_of_3(tmp_path, then=edit) == 4
    assert _f_of_3(tmp_path) == 7


def test_a_kernel_without_a_source_file_is_cached_as_numba_would():
    """A kernel of a module with no file (code run by ``python -c``, a notebook's cell) gets
    numba's own cache locators: here numba's refusal, not an error of swfg.jit's."""
    import types

    mod = types.ModuleType("kernel_without_file")
    exec("from swfg.jit import njit\n@njit()\ndef h(x):\n    return x + 1\n", mod.__dict__)
    sys.modules[mod.__name__] = mod
    try:
        with pytest.raises(RuntimeError, match="no locator available"):
            mod.h(2)
    finally:
        del sys.modules[mod.__name__]
        jit._KERNELS.pop(mod.h.name, None)
