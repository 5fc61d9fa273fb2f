"""swfg.jit: the kernels compiled ahead of time, numba's dispatch otherwise."""
from __future__ import annotations

import json
import re
import shutil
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


@settings(max_examples=200, deadline=None)
@given(st.one_of(arrays(), st.integers(-2**62, 2**62), st.floats(allow_nan=False), st.booleans(),
                 st.sampled_from((np.int64(3), np.int32(3), np.float64(0.5), np.float32(0.5), np.bool_(True)))))
def test_type_key_is_what_numba_types(a):
    """An export is picked by :func:`swfg.jit.type_key`; numba's own ``typeof`` is the reference."""
    import numba

    assert jit.type_key(a) == jit._numba_key(numba.typeof(a))


def test_every_module_with_kernels_is_stamped():
    """A module whose kernels are not in the stamp could be edited under a stale compiled module."""
    found = {p.stem for p in (ROOT / "swfg").glob("*.py")
             if re.search(r"^from \.jit import njit", p.read_text(), re.M)}
    assert found == set(jit.KERNEL_MODULES)


@pytest.fixture
def compiled():
    mod = jit._module()
    if mod is None:
        if shutil.which("cc"):
            pytest.fail("swfg._kernels is missing or stale although a C compiler is here: run make")
        pytest.skip("no C compiler: the kernels are compiled just in time")
    return mod


def test_every_declared_type_is_compiled(compiled):
    """Each kernel's ``aot`` types have their export, under the name a call looks up."""
    from numba.core import sigutils

    for m in jit.KERNEL_MODULES:
        __import__(f"swfg.{m}")
    declared = 0
    for k in jit._KERNELS.values():
        for decl in k.aot:
            args, _ = sigutils.normalize_signature(f"({decl},)")
            assert hasattr(compiled, jit.export_name(k.name, tuple(map(jit._numba_key, args)))), (k.name, decl)
            declared += 1
    assert declared >= 10


def test_calls_pick_the_export_or_numba(compiled, monkeypatch):
    """A declared type runs the export, another one numba's dispatcher; both give numpy's sum;
    a module of another stamp is not used."""
    from swfg.npsum import npsum

    a = np.random.default_rng(0).random(1000) * 10.0 ** np.random.default_rng(1).integers(-6, 6, 1000)
    assert npsum(a) == a.sum()
    assert npsum._by_key[(jit.type_key(a),)] is getattr(compiled, jit.export_name("npsum_npsum", (jit.type_key(a),)))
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
