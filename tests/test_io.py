"""swfg.io: atomic writes leave either the old file or the new one, never a partial one."""
from __future__ import annotations

import numpy as np
import pytest

from swfg.io import atomic_write, dumps_json, read_json, write_json


def test_atomic_write_replaces_and_leaves_no_temp(tmp_path):
    p = tmp_path / "sub" / "x.json"
    write_json(p, {"a": np.float64(1.5), "b": np.arange(3)})
    assert read_json(p) == {"a": 1.5, "b": [0, 1, 2]}
    atomic_write(p, "new")
    assert p.read_text() == "new" and [q.name for q in p.parent.iterdir()] == ["x.json"]


def test_failed_write_keeps_old_file(tmp_path):
    p = tmp_path / "x.json"
    p.write_text("old")
    with pytest.raises(TypeError):
        write_json(p, {"a": object()})
    assert p.read_text() == "old" and len(list(tmp_path.iterdir())) == 1


def test_nan_refused():
    with pytest.raises(ValueError):
        dumps_json({"h": float("nan")})


def test_concurrent_writers_leave_one_consistent_set(tmp_path):
    """Two processes write extraction sets (JSON, OBJ, npz) to the same paths at once: whatever
    the interleaving, the three files on disk come from one writer (tied by the JSON's hash)."""
    import subprocess
    import sys

    script = tmp_path / "writer.py"
    script.write_text(
        "import sys, numpy as np\n"
        "from swfg import methods, wireframe as wfm\n"
        "k = int(sys.argv[1]); V = np.random.default_rng(k).random((50, 3))\n"
        "for i in range(30):\n"
        "    wf = wfm.Wireframe(curves=[wfm.Curve(np.arange(k + 2))], method=f'w{k}', stats={'i': i})\n"
        "    ext = methods.Extraction(wireframe=wf, labels=np.full(40, k))\n"
        "    methods.write_outputs(ext, V, sys.argv[2] + '.wire.json', sys.argv[2] + '.wire.obj', sys.argv[2] + '.patches.npz')\n")
    base = str(tmp_path / "out" / "m")
    procs = [subprocess.Popen([sys.executable, str(script), str(k), base]) for k in (1, 2)]
    assert all(p.wait(timeout=120) == 0 for p in procs)
    from swfg import methods
    from swfg.io import read_patches

    sha = methods.check_outputs(base + ".wire.json", base + ".wire.obj", base + ".patches.npz")
    k = int(__import__("json").loads(open(base + ".wire.json").read())["method"][1:])
    assert set(read_patches(base + ".patches.npz", sha)["labels"]) == {k}
    assert not list((tmp_path / "out").glob(".*.tmp"))


def test_write_together_refuses_a_directory(tmp_path):
    import pytest

    from swfg.io import write_together

    (tmp_path / "d").mkdir()
    with pytest.raises(IsADirectoryError, match="is a directory"):
        write_together({tmp_path / "a.txt": "x", tmp_path / "d": "y"})
    assert not (tmp_path / "a.txt").exists()  # nothing of the set was written

