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
