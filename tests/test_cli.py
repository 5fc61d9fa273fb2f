"""The ``swfg`` command as a user runs it: any method of the registry, clear errors before any
work, the memory guard, and Ctrl-C."""
from __future__ import annotations

import json
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import trimesh

from swfg import methods
from swfg.io import write_mesh

SWFG = [sys.executable, "-m", "swfg.cli"]


def _box(tmp_path, subdivisions=2):
    m = trimesh.creation.box()
    for _ in range(subdivisions):
        m = m.subdivide()
    return write_mesh(tmp_path / "box.ply", np.asarray(m.vertices), np.asarray(m.faces))


def swfg(*args, timeout=300):
    return subprocess.run([*SWFG, *map(str, args)], capture_output=True, text=True, timeout=timeout)


@pytest.mark.parametrize("method, n_curves", [("dihedral", 12), ("crest", None), ("swfg", 12)])
def test_extract_any_method_writes_json_obj_png_mesh(tmp_path, method, n_curves):
    src = _box(tmp_path)
    out = tmp_path / "out" / "box.wire.json"
    extra = ["--patches", "6"] if method == "swfg" else []
    proc = swfg("extract", src, "--method", method, "-o", out, *extra)
    assert proc.returncode == 0, proc.stderr
    d = json.loads(out.read_text())
    assert d["method"] == method and d["stats"]["n_curves"] == len(d["curves"])
    if n_curves is not None:
        assert d["stats"]["n_curves"] == n_curves
    for suffix in (".wire.obj", ".png", ".mesh.ply"):
        assert methods.sibling(out, suffix).stat().st_size > 0, suffix
    methods.check_outputs(out, methods.sibling(out, ".wire.obj"))  # one set, tied by the hash
    # and swfg evaluate takes what it wrote
    proc = swfg("evaluate", methods.sibling(out, ".mesh.ply"), out, "-o", tmp_path / "m.json")
    assert proc.returncode == 0, proc.stderr


@pytest.mark.shared
def test_extract_a_cad_part_with_a_baseline(tmp_path, hexme_dir):
    out = tmp_path / "out" / "part.wire.json"
    proc = swfg("extract", hexme_dir / "i01o_m1.step", "--method", "dihedral", "--triangles", "3000", "-o", out)
    assert proc.returncode == 0, proc.stderr
    assert json.loads(out.read_text())["stats"]["n_curves"] > 10
    assert methods.sibling(out, ".png").read_bytes()[:4] == b"\x89PNG"


def test_errors_before_any_work(tmp_path):
    src = _box(tmp_path)
    (tmp_path / "adir").mkdir()
    cases = [
        (["-o", tmp_path / "adir"], "is a directory"),
        (["-o", tmp_path / "x.wire.json", "--method", "nope"], "unknown method 'nope'"),
        (["-o", tmp_path / "x.wire.json", "--param", "search.tool=1"], "unknown parameter(s) ['tool']"),
        (["-o", tmp_path / "x.wire.json", "--memory-limit", "1"], "needs about"),
    ]
    for args, msg in cases:
        proc = swfg("extract", src, *args)
        assert proc.returncode == 2 and msg in proc.stderr, (args, proc.stderr)
        assert "Traceback" not in proc.stderr
    assert not (tmp_path / "x.wire.json").exists()


def test_a_long_legal_output_name(tmp_path):
    src = _box(tmp_path, 1)
    out = tmp_path / ("p" * 240 + ".wire.json")  # 250 bytes: legal, but temp names must stay short
    proc = swfg("extract", src, "--method", "dihedral", "-o", out)
    assert proc.returncode == 0, proc.stderr
    assert json.loads(out.read_text())["stats"]["n_curves"] == 12


def test_ctrl_c_stops_promptly_without_partial_output(tmp_path):
    m = trimesh.creation.icosphere(subdivisions=6)  # 82k triangles: the search takes a while
    src = write_mesh(tmp_path / "sphere.ply", np.asarray(m.vertices), np.asarray(m.faces))
    out = tmp_path / "out"
    proc = subprocess.Popen([*SWFG, "extract", str(src), "-o", str(out / "s.wire.json")],
                            stderr=subprocess.PIPE, text=True)
    # interrupt in the middle of the search: after its first step's progress line (a fixed sleep
    # raced the search, which now takes a few seconds here)
    for line in proc.stderr:
        if "] search: n = " in line:
            break
    assert proc.poll() is None, "finished before the interrupt: use a larger mesh"
    t0 = time.perf_counter()
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=10)
    assert time.perf_counter() - t0 < 5
    assert proc.returncode == 130
    assert err.strip().splitlines()[-1] == "swfg extract: interrupted" and "Traceback" not in err
    assert not out.exists() or list(out.iterdir()) == []


def test_no_progress_bar_when_stderr_is_not_a_terminal_and_quiet_is_silent(tmp_path):
    src = _box(tmp_path)
    proc = swfg("extract", src, "-o", tmp_path / "a.wire.json", "--param", "search.n_max=16")
    assert proc.returncode == 0 and "search: n = 10" in proc.stderr
    assert "it/s" not in proc.stderr and "\r" not in proc.stderr  # a log gets lines, not a bar
    proc = swfg("extract", src, "-o", tmp_path / "b.wire.json", "--param", "search.n_max=16", "--quiet")
    assert proc.returncode == 0 and proc.stderr == ""


def test_the_first_process_imports_no_scipy():
    # it only parses and starts the child that does the work: extract's needs neither numpy nor
    # scipy, evaluate's defaults numpy (swfg.metrics, swfg.reconstruct); scipy cost 0.5-1 s a call
    for command, args, allowed in (("extract", ["m.ply", "-o", "w.json"], set()),
                                   ("evaluate", ["m.ply", "w.json", "-o", "e.json"], {"numpy"})):
        code = (f"import json, sys; from swfg import cli; cli.build_parser({command!r}).parse_args({[command, *args]!r}); "
                "print(json.dumps([m for m in ('numpy', 'scipy') if m in sys.modules]))")
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
        assert set(json.loads(out)) <= allowed, (command, out)


def test_each_commands_help_lists_its_own_arguments():
    # the parser builds only the command being run
    for command, option in (("extract", "--patches"), ("evaluate", "--samples-per-face"), ("view", "--mesh")):
        proc = swfg(command, "--help")
        assert proc.returncode == 0 and f"usage: swfg {command}" in proc.stdout and option in proc.stdout


def test_datasets_help_is_the_datasets_commands_own():
    proc = swfg("datasets", "--help")
    assert proc.returncode == 0, proc.stderr
    assert "{list,build}" in proc.stdout
