"""swfg view: the self-contained plotly page, its CLI, its workflow stage and rule, and (marker
``browser``, skipped without chromium; ``make test-browser``) a real headless-browser render."""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import plotly.graph_objects as go
import pytest
import trimesh

from swfg import wireframe as wfm
from swfg.cli import main
from swfg.io import write_json, write_mesh
from swfg.mesh import Topology, normalize
from swfg.view import LIFT, figure, view_html

ROOT = Path(__file__).resolve().parents[1]


def _box():
    """A subdivided unit box (192 triangles): 12 sharp edges + a non-sharp ring at mid-height."""
    m = trimesh.creation.box().subdivide().subdivide()
    V, F = np.asarray(m.vertices, float), np.asarray(m.faces, np.int64)
    V, _ = normalize(V)
    return V, F


def _wire(V, F, ring=True):
    topo = Topology(V, F)
    edges = topo.edges[np.abs(topo.dihedral) > np.radians(30)]
    curves = wfm.curves_from_edges(edges)
    if ring:
        E = topo.edges
        curves += wfm.curves_from_edges(E[(np.abs(V[E[:, 0], 2]) < 1e-9) & (np.abs(V[E[:, 1], 2]) < 1e-9)])
    wfm.classify_sharp(curves, topo)
    return wfm.Wireframe(curves=curves, method="test", mesh=wfm.mesh_info(V, F))


def test_figure_traces():
    V, F = _box()
    wf = _wire(V, F)
    assert sum(c.sharp for c in wf.curves) == 12 and sum(not c.sharp for c in wf.curves) == 1
    fig = go.Figure(figure(V, F, wf))  # validates the dict
    mesh, sharp, smooth = fig.data
    assert mesh.type == "mesh3d" and len(mesh.x) == len(V) and len(mesh.i) == len(F)
    assert np.asarray(mesh.x).dtype == np.float32 and np.asarray(mesh.i).dtype == np.uint16
    assert sharp.line.color == "rgb(217,20,20)" and smooth.line.color == "rgb(26,64,217)"
    P = np.stack([sharp.x, sharp.y, sharp.z], axis=1).astype(float)
    gaps = np.isnan(P[:, 0])
    assert gaps.sum() == 11  # 12 sharp curves, one NaN row between two
    assert len(P) - gaps.sum() == sum(len(c.vertices) for c in wf.curves if c.sharp)
    # lifted off the surface by about LIFT (diagonal 1): the box edges move outwards
    d = np.abs(P[~gaps]).max(axis=1) - np.abs(V).max()
    assert np.all(d > 0.3 * LIFT) and np.all(d < 1.5 * LIFT)
    ring = np.stack([smooth.x, smooth.y, smooth.z], axis=1).astype(float)
    assert not np.isnan(ring).any() and np.allclose(ring[:, 2], 0, atol=1e-6)


def test_page_is_self_contained(tmp_path):
    V, F = _box()
    out = view_html(V, F, _wire(V, F), tmp_path / "box.html", title="box test page")
    html = out.read_text()
    assert html.lstrip().lower().startswith("<!doctype html>") and "box test page" in html
    assert "<script src=" not in html and "cdn.plot.ly/plotly" not in html
    assert "Plotly.newPlot" in html and len(html) > 4_000_000  # plotly.js itself is embedded
    # the six mesh arrays and the two lines' three each as base64 typed arrays, not decimal text
    from plotly.offline import get_plotlyjs

    assert html.count('"bdata"') - get_plotlyjs().count('"bdata"') == 12


def test_patch_colours_and_bad_labels():
    V, F = _box()
    wf = _wire(V, F)
    labels = (V[F].mean(axis=1)[:, 0] > 0).astype(int)  # two patches
    mesh = go.Figure(figure(V, F, wf, labels=labels)).data[0]
    assert mesh.intensitymode == "cell" and np.array_equal(np.asarray(mesh.intensity), labels)
    assert mesh.color is None and len({c for _, c in mesh.colorscale}) == 2
    # label i sits in the middle of colour band i
    pos = (np.arange(2) - mesh.cmin) / (mesh.cmax - mesh.cmin)
    assert np.allclose(pos, [0.25, 0.75])
    with pytest.raises(ValueError, match="patch labels have shape"):
        figure(V, F, wf, labels=labels[:-1])


def test_page_size_50k(tmp_path):
    m = trimesh.creation.uv_sphere(count=[114, 114])
    V, F = np.asarray(m.vertices, float), np.asarray(m.faces, np.int64)
    assert 49_000 < len(F) < 53_000
    E = Topology(V, F).edges
    z = np.round(V[:, 2], 9)
    rings = np.unique(z)[::8]  # every 8th latitude circle as a curve
    wf = wfm.Wireframe(curves=wfm.curves_from_edges(E[(z[E[:, 0]] == z[E[:, 1]]) & np.isin(z[E[:, 0]], rings)]),
                       method="test")
    assert 10 < len(wf.curves) < 30
    t0 = time.perf_counter()
    out = view_html(V, F, wf, tmp_path / "big.html", labels=np.arange(len(F)) // 1000)
    elapsed = time.perf_counter() - t0
    size = out.stat().st_size
    print(f"50k-triangle page: {size / 1e6:.2f} MB in {elapsed:.2f} s")
    assert size < 6.5e6  # ~4.8 MB plotly.js + ~1.1 MB of float32/uint16 data


def _extract_layout(tmp_path):
    """Files as `swfg extract -o OUT.wire.json` leaves them: OUT.wire.json beside OUT.mesh.ply."""
    V, F = _box()
    wf = _wire(V, F)
    wfm.write_json_file(wf, tmp_path / "box.wire.json")
    write_mesh(tmp_path / "box.mesh.ply", V, F)
    return tmp_path / "box.wire.json", V, F


def test_cli_finds_the_mesh_beside_the_wireframe(tmp_path, capfd):
    wire, V, F = _extract_layout(tmp_path)
    assert main(["view", str(wire)]) == 0
    assert (tmp_path / "box.html").stat().st_size > 4_000_000
    labels = tmp_path / "box.patches.npz"
    np.savez(labels, labels=np.zeros(len(F), np.int64))
    assert main(["view", str(wire), "-o", str(tmp_path / "p.html"), "--patches", str(labels)]) == 0
    assert '"intensitymode":"cell"' in (tmp_path / "p.html").read_text()


def test_cli_workflow_layout(tmp_path):
    V, F = _box()
    wire = tmp_path / "results/wireframes/test/box.wire.json"
    wfm.write_json_file(_wire(V, F), wire)
    write_mesh(tmp_path / "results/meshes/box.ply", V, F)
    assert main(["view", str(wire)]) == 0
    assert (wire.parent / "box.html").exists()


def test_cli_clear_errors(tmp_path, capfd):
    wire, V, F = _extract_layout(tmp_path)
    other = tmp_path / "other.ply"
    write_mesh(other, V * 1.01, F)
    assert main(["view", str(wire), "--mesh", str(other)]) == 2
    err = capfd.readouterr().err
    assert "made on another mesh" in err and "other.ply" in err
    (tmp_path / "box.mesh.ply").unlink()
    assert main(["view", str(wire)]) == 2
    assert "box.mesh.ply does not exist; pass it with --mesh" in capfd.readouterr().err
    assert not (tmp_path / "box.html").exists()


def test_stage_under_the_runner(tmp_path):
    """The workflow's view job: swfg.harness runs it in a child; a failed extraction gives an
    N.A. page instead."""
    from swfg.harness.isolation import run
    from swfg.harness.jobs import JOBS

    wire, V, F = _extract_layout(tmp_path)
    ok = tmp_path / "ok.record.json"
    write_json(ok, {"status": "ok"})
    job = {"job": "view", "wildcards": {"method": "test", "model": "box"},
           "input": {"mesh": str(tmp_path / "box.mesh.ply"), "record_mesh": str(ok), "record_extract": str(ok),
                     "wire": str(wire), "patches": []},
           "output": {"html": str(tmp_path / "v/box.html")}, "params": {},
           "log": str(tmp_path / "view.log"), "timeout_s": 120, "threads": 1}
    assert run(job, JOBS["view"]) == 0
    assert "Plotly.newPlot" in (tmp_path / "v/box.html").read_text(), (tmp_path / "view.log").read_text()
    write_json(ok, {"status": "failed", "stage": "extract", "reason": "boom"})
    assert run(job, JOBS["view"]) == 0
    page = (tmp_path / "v/box.html").read_text()
    assert "N.A." in page and "boom" in page


def test_view_rule(tmp_path):
    """workflow/rules/view.smk, included after the main Snakefile, builds one page end to end
    (mesh -> dihedral extraction -> view) for a folder mesh set of one small mesh."""
    V, F = _box()
    meshes = tmp_path / "meshes"
    write_mesh(meshes / "box.ply", V, F)
    (tmp_path / "config").symlink_to(ROOT / "config")  # workflow.basedir is the wrapper's folder
    snakefile = ROOT / "Snakefile"
    cmd = [sys.executable, "-m", "snakemake", "-s", str(snakefile), "--directory", str(tmp_path / "run"),
           "--cores", "2", "results/views/dihedral/box.html",
           "--config", f"meshsets=[{{type: folder, path: {meshes}}}]"]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=600, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr[-3000:]
    page = (tmp_path / "run/results/views/dihedral/box.html").read_text()
    assert "Plotly.newPlot" in page and "box (dihedral): 12 curves, 12 sharp" in page


# --------------------------------------------------------------------------------------------
# a real headless browser

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")


def screenshot(page: Path, png: Path, tmp: Path, size=(800, 600)) -> np.ndarray:
    """Render ``page`` in headless chromium (software WebGL) and return the RGB screenshot."""
    from PIL import Image

    cmd = [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
           "--disable-background-networking", "--disable-component-update", "--disable-sync",
           f"--user-data-dir={tmp / 'chromium-profile'}", f"--screenshot={png}",
           f"--window-size={size[0]},{size[1]}", "--virtual-time-budget=5000", page.resolve().as_uri()]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=120,
                          env=dict(os.environ, HOME=str(tmp)))
    assert png.exists(), f"no screenshot (exit {proc.returncode}): {proc.stderr[-2000:]}"
    return np.asarray(Image.open(png).convert("RGB")).astype(int)


def _counts(img: np.ndarray) -> dict:
    """Pixel counts right of the legend (x >= 250) and below the title (y >= 50)."""
    r, g, b = np.moveaxis(img[50:, 250:], -1, 0)
    return {"drawn": int(((r < 235) | (g < 235) | (b < 235)).sum()),
            "red": int(((r > 150) & (g < 90) & (b < 90)).sum()),
            "blue": int(((b > 150) & (r < 90) & (g < 130)).sum()),
            "total": int(r.size)}


@pytest.mark.browser
@pytest.mark.skipif(CHROMIUM is None, reason="chromium not installed (make test-browser installs it)")
def test_page_renders_in_headless_chromium(tmp_path):
    V, F = _box()
    page = view_html(V, F, _wire(V, F), tmp_path / "box.html")
    full = _counts(screenshot(page, tmp_path / "box.png", tmp_path))
    print("box with wireframe:", full)
    # the grey box fills a good part of the view, its 12 edges red, the mid-height ring blue
    assert full["drawn"] > 0.10 * full["total"], full
    assert full["red"] > 1000 and full["blue"] > 200, full
    # control: the same mesh without curves has the box but no red or blue lines
    bare = _counts(screenshot(view_html(V, F, wfm.Wireframe(method="test"), tmp_path / "bare.html"),
                              tmp_path / "bare.png", tmp_path))
    print("box without curves:", bare)
    assert bare["drawn"] > 0.10 * bare["total"] and bare["red"] < 50 and bare["blue"] < 50, bare
