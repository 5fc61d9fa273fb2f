"""swfg.figures through the workflow's figure jobs: the mesh's own panels leave out its back faces
exactly when the mesh stage's record says the mesh is closed and wound outward; the
reconstruction's panel never does (its surface may fold). Table 2's bars draw each wireframe's
size beside its scores."""
import numpy as np
import pandas as pd
import pytest
import trimesh

import swfg.figures as figures
from swfg.harness import jobs
from swfg import wireframe as wfm
from swfg.io import write_json, write_mesh
from swfg.mesh import load_mesh
from swfg.methods import run, write_outputs


@pytest.fixture
def outputs(tmp_path):
    """A box's mesh, SWFG's files for it and an ok metrics record, as the workflow writes them."""
    box = trimesh.creation.box().subdivide()
    V, F = np.asarray(box.vertices), np.asarray(box.faces)
    files = {"mesh": tmp_path / "box.ply", "recon": tmp_path / "recon.ply", "wire": tmp_path / "box.wire.json",
             "patches": tmp_path / "box.patches.npz", "metrics": tmp_path / "box.metrics.json"}
    write_mesh(files["mesh"], V, F)
    write_mesh(files["recon"], V, F)
    write_outputs(run("swfg.pipeline:extract", V, F, {"n_patches": 6}), V, files["wire"], tmp_path / "box.obj",
                  files["patches"])
    write_json(files["metrics"], {"status": "ok", "hausdorff": 0.0, "rms": 0.0})
    return files


@pytest.mark.parametrize("report", [{"outward": True}, {"outward": False}, {}])  # {}: a record from before
def test_mesh_panels_cull_only_where_the_mesh_record_says_outward(outputs, tmp_path, monkeypatch, report):
    drawn, panel_titles = [], []

    def render_mesh(ax, V, F, **kw):
        drawn.append((kw.get("title", "").split(":")[0], kw.get("closed", False)))
        panel_titles.append(kw.get("title", ""))
        return real(ax, V, F, **kw)

    real = figures.render_mesh
    monkeypatch.setattr(figures, "render_mesh", render_mesh)
    record = tmp_path / "mesh.record.json"
    write_json(record, {"status": "ok", "stage": "mesh", "report": report})
    i = {k: str(v) for k, v in outputs.items()} | {"record_mesh": str(record)}
    jobs.figure_panel({"input": i, "output": {"png": str(tmp_path / "panel.png")}, "params": {},
                       "wildcards": {"model": "box", "method": "swfg"}})
    jobs.figure_methods({"input": i | {"wire": [i["wire"]], "metrics": [i["metrics"]]},
                         "output": {"png": str(tmp_path / "methods.png")},
                         "params": {"methods": ["swfg"]}, "wildcards": {"model": "box"}})
    cull = bool(report.get("outward"))
    assert drawn == [("box", cull), ("swfg patches (6)", cull), ("wireframe, 12 sharp", cull),
                     ("reconstruction", False), ("swfg", cull)]
    # the size under the wireframe panel, against the box's own counts: 12 edges, 8 corners
    wf, (V, _, _) = wfm.read(outputs["wire"]), load_mesh(outputs["mesh"], repair=False)
    pinned = 100 * len(np.unique(np.concatenate([c.vertices for c in wf.curves]))) / len(V)
    size = panel_titles[2].split("\n")[1]
    assert size.startswith("12 curves, L = ") and size.endswith(f", {pinned:.1f} % pinned, 8 junctions")
    assert (tmp_path / "panel.png").read_bytes()[:4] == (tmp_path / "methods.png").read_bytes()[:4] == b"\x89PNG"


def test_table2_bars_draw_each_wireframes_size_beside_its_scores(tmp_path, monkeypatch):
    """Bar heights read back from the figure: the scores where the evaluation is ok, the size
    (pinned share, %) where the wireframe exists (ok or na), N.A. where a cell has no number: a
    failed job, a model a method was not run on, a summary from before the size was recorded."""
    rows = pd.DataFrame([  # a: both ok; b: dense's reconstruction N.A., sparse failed; c: dense only
        {"model": "a", "method": "dense", "status": "ok", "hausdorff": 0.01, "rms": 0.002,
         "wireframe.pinned_fraction": 0.30},
        {"model": "a", "method": "sparse", "status": "ok", "hausdorff": 0.05, "rms": 0.01,
         "wireframe.pinned_fraction": 0.04},
        {"model": "b", "method": "dense", "status": "na", "hausdorff": None, "rms": None,
         "wireframe.pinned_fraction": 0.25},
        {"model": "b", "method": "sparse", "status": "failed", "hausdorff": None, "rms": None,
         "wireframe.pinned_fraction": None},
        {"model": "c", "method": "dense", "status": "ok", "hausdorff": 0.02, "rms": 0.003,
         "wireframe.pinned_fraction": 0.1}])
    figs = []
    monkeypatch.setattr(figures, "save_figure", lambda fig, out: figs.append(fig))
    for name, table in (("summary.csv", rows), ("old.csv", rows.drop(columns="wireframe.pinned_fraction"))):
        table.to_csv(tmp_path / name, index=False)
        jobs.figure_bars({"input": {"summary": str(tmp_path / name)}, "output": {"png": str(tmp_path / "bars.png")},
                          "params": {"methods": ["dense", "sparse"]}})
    new, old = ([[round(b.get_height(), 9) for b in ax.patches] for ax in fig.axes] for fig in figs)
    n_na = [[sum(t.get_text() == "N.A." for t in ax.texts) for ax in fig.axes] for fig in figs]
    # bars in the order dense a, b, c; sparse a, b, c
    assert new == [[0.01, 0, 0.02, 0.05, 0, 0], [0.002, 0, 0.003, 0.01, 0, 0], [30.0, 25.0, 10.0, 4.0, 0, 0]]
    assert n_na[0] == [3, 3, 2]
    assert old[:2] == new[:2] and old[2] == [0] * 6 and n_na[1] == [3, 3, 6]
    assert "pinned" in figs[0].axes[2].get_ylabel()
