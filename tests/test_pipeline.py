"""The SWFG pipeline (swfg.pipeline): parameters, acceptance shapes, invariants, search, CLI,
and the 12 stand-ins."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial import cKDTree

from swfg import datasets, methods
from swfg import wireframe as wfm
from swfg.cad import gmsh_session, mesh_current_model
from swfg.cli import parse_params
from swfg.io import dumps_json, read_patches
from swfg.merge import invariant_violations
from swfg.mesh import Topology, normalize, validate
from swfg.params import from_dict, to_dict
from swfg.pipeline import SWFGParams, _curvature_with_crossings

SWFG = "swfg.pipeline:extract"


def extract_full(V, F, params=None, topo=None):
    """SWFG as the harness and the CLI run it: (wireframe, labels, extraction)."""
    ext = methods.run(SWFG, V, F, params, topo=topo, method="swfg")
    return ext.wireframe, ext.labels, ext


def extract(V, F, params=None):
    return extract_full(V, F, params)[0]

ROOT = Path(__file__).resolve().parents[1]


def _gmsh_mesh(build, n_triangles, name):
    with gmsh_session() as gmsh:
        build(gmsh.model.occ, gmsh)
        gmsh.model.occ.synchronize()
        V, F = mesh_current_model(gmsh, n_triangles, name=name).mesh
    V, F, _ = validate(V, F, name)
    return normalize(V)[0], F


def _box(occ, gmsh):
    occ.addBox(0, 0, 0, 1, 1, 1)


def _filleted_cylinder(occ, gmsh):
    c = occ.addCylinder(0, 0, 0, 0, 0, 1.5, 1.0)
    occ.synchronize()
    top = [e for _, e in gmsh.model.getEntities(1) if abs(occ.getCenterOfMass(1, e)[2] - 1.5) < 1e-6]
    occ.fillet([c], top, [0.25])


def _sphere(occ, gmsh):
    occ.addSphere(0, 0, 0, 1.0)


def _torus(occ, gmsh):
    occ.addTorus(0, 0, 0, 1.0, 0.35)


def _l_block_with_hole(occ, gmsh):
    a = occ.addBox(0, 0, 0, 2, 1, 0.6)
    b = occ.addBox(0, 0, 0, 0.7, 1, 1.6)
    (fused, _) = occ.fuse([(3, a)], [(3, b)])
    hole = occ.addCylinder(1.4, 0.5, -0.1, 0, 0, 1.0, 0.2)
    occ.cut(fused, [(3, hole)])


MESHES = {"cube": (_box, 3000), "filleted_cylinder": (_filleted_cylinder, 12000), "sphere": (_sphere, 4000),
          "torus": (_torus, 5000), "l_block": (_l_block_with_hole, 6000)}


@pytest.fixture(scope="module")
def meshes():
    cache = {}

    def get(name):
        if name not in cache:
            build, n = MESHES[name]
            cache[name] = _gmsh_mesh(build, n, name)
        return cache[name]

    return get


def assert_invariants(wf, V, F):
    topo = Topology(V, F)
    assert invariant_violations(wf.curves, topo) == []
    # every open endpoint is reported
    E = wf.edges()
    deg = np.bincount(E.ravel(), minlength=len(V)) if len(E) else np.zeros(len(V), int)
    assert sorted(wf.stats["open_endpoints"]) == np.flatnonzero(deg == 1).tolist()
    assert wf.stats["n_open_endpoints"] == len(wf.stats["open_endpoints"])


# --------------------------------------------------------------------------------------------
# parameters


def test_paper_values_are_the_defaults():
    # the parameters the paper gives a value for: alpha 0.03 (§3.3.1 b), sharp segments at 30°
    # and the 0.3 sharp ratio (§3.3.1, Fig. 5), the search stepping by 3 (Fig. 6); every other
    # default is ours and says so where it is declared
    p = SWFGParams()
    assert (p.patches.alpha, p.sharp_angle_deg, p.ratio_threshold, p.search.step) == (0.03, 30.0, 0.3, 3)
    assert p.n_patches is None and p.search.objective == "hausdorff"


def test_params_from_nested_and_dotted_dicts():
    p = from_dict(SWFGParams, {"n_patches": 20, "extension.lam": 0.7, "features": {"kinds": ["ridge"]}})
    assert p.n_patches == 20 and p.extension.lam == 0.7 and p.features.kinds == ("ridge",)
    assert p.patches.alpha == 0.03
    d = to_dict(p)
    assert from_dict(SWFGParams, d) == p
    assert d["extension"]["lam"] == 0.7
    json.dumps(d)


@pytest.mark.parametrize("bad, match", [
    ({"alhpa": 0.1}, r"unknown parameter.*alhpa.*valid.*patches\.alpha"),
    ({"patches": {"alhpa": 0.1}}, r"patches: unknown parameter.*alhpa"),
    ({"n_patches": "many"}, "n_patches"),
    ({"n_patches": 0}, "n_patches"),
    ({"extension.lam": 2.0}, "lam"),
    ({"patches.alpha": True}, "alpha"),
    ({"search.objective": "rms"}, "objective"),
    ({"vsa.seeding": "best"}, "seeding"),
    ({"search": 3}, "mapping"),
])
def test_params_reject_bad_input(bad, match):
    with pytest.raises(ValueError, match=match):
        from_dict(SWFGParams, bad)


def test_cli_param_parsing():
    assert parse_params(["extension.lam=0.7", "features.kinds=[\"ridge\"]", "vsa.seeding=random"]) == \
        {"extension.lam": 0.7, "features.kinds": ["ridge"], "vsa.seeding": "random"}
    with pytest.raises(ValueError, match="K=V"):
        parse_params(["lam"])


# --------------------------------------------------------------------------------------------
# acceptance shapes


def test_cube_gives_twelve_sharp_boundary_curves(meshes):
    V, F = meshes("cube")
    wf, labels, part = extract_full(V, F, {"n_patches": 6})
    s = wf.stats
    assert s["n_patches"] == 6 and len(np.unique(labels)) == 6
    assert s["n_curves"] == 12 and s["n_sharp"] == 12 and s["sharp_ratio"] == 1.0
    assert s["n_junctions"] == 8 and s["n_open_endpoints"] == 0
    assert s["by_kind"] == {"boundary": 12, "feature": 0, "extension": 0}
    assert all(c.kind == "boundary" and c.sharp and not c.closed for c in wf.curves)
    assert_invariants(wf, V, F)
    assert set(wf.timing["stages"]) >= {"vsa_s", "curvature_s", "crest_s", "filter_s", "extension_s",
                                         "smooth_s", "merge_s", "search_s", "total_s"}
    assert wf.params["n_patches"] == 6 and wf.method == "swfg"
    assert wf.timing["measured"]["wall_s"] > 0


def _doubling(wf, V, tol):
    """Per non-boundary curve, the stretches that run within ``tol`` of a boundary-curve vertex
    (gaps up to ``tol`` bridged, so a curve hovering at about ``tol`` counts): their lengths."""
    bnd = [c for c in wf.curves if c.kind == "boundary"]
    tree = cKDTree(V[np.unique(np.concatenate([c.vertices for c in bnd]))])
    out = []
    for c in wf.curves:
        if c.kind == "boundary":
            continue
        near = tree.query(V[c.vertices], distance_upper_bound=tol)[0] < tol
        seg = np.linalg.norm(np.diff(V[c.vertices], axis=0), axis=1)
        idx = np.flatnonzero(near)
        for i, j in zip(idx[:-1], idx[1:]):  # bridge short gaps
            if j > i + 1 and seg[i:j].sum() <= tol:
                near[i:j] = True
        run = 0.0
        for k, ln in enumerate(seg):
            if near[k] and near[k + 1]:
                run += ln
            else:
                out.append(run)
                run = 0.0
        out.append(run)
    return np.asarray(out)


def test_filleted_cylinder_crest_lines_do_not_double_the_fillet_boundaries(meshes):
    V, F = meshes("filleted_cylinder")
    topo = Topology(V, F)
    wf, labels, _ = extract_full(V, F, {"n_patches": 8}, topo=topo)
    assert_invariants(wf, V, F)
    nz = np.abs(topo.vertex_normals[:, 2])
    fillet = (nz > 0.15) & (nz < 0.85) & (V[:, 2] > 0)  # the rounded top band, not the bottom rim
    bnd = [c for c in wf.curves if c.kind == "boundary"]
    # patch boundaries run along the fillet (VSA separates the rounded band from cap and side)
    along = [c for c in bnd if fillet[c.vertices].mean() > 0.8]
    assert sum(np.linalg.norm(np.diff(V[c.vertices], axis=0), axis=1).sum() for c in along) > 1.0
    # without near-duplicate removal, crest lines on the fillet double those boundaries...
    tol = wf.stats["dup_tol_used"]
    raw, _, _ = extract_full(V, F, {"n_patches": 8, "merge": {"dup_tol": 0.0, "dup_tol_edges": 0.0}}, topo=topo)
    doubled_raw = _doubling(raw, V, tol).sum()
    assert doubled_raw > 0.5
    # ...with it they are gone: what is left near a boundary is where a curve meets it, each
    # such stretch short
    assert wf.stats["n_chains_dropped"] + wf.stats["n_duplicate_runs"] >= 1
    runs = _doubling(wf, V, tol)
    assert runs.max(initial=0.0) < 3 * tol + 2 * topo.edge_lengths.max()
    assert runs.sum() < 0.25 * doubled_raw
    # the bottom rim (a 90° edge) is there, in sharp boundary curves only
    rim = [c for c in wf.curves if np.allclose(V[c.vertices, 2], V[:, 2].min())]
    assert rim and all(c.kind == "boundary" and c.sharp for c in rim)
    assert all(not c.sharp for c in along)  # the fillet is smooth


@pytest.mark.parametrize("name", list(MESHES))
def test_invariants_on_several_meshes(meshes, name):
    V, F = meshes(name)
    wf = extract(V, F, {"n_patches": 12})
    assert wf.stats["n_curves"] > 0
    assert_invariants(wf, V, F)
    for c in wf.curves:
        assert len(c.vertices) >= 2
        assert c.closed == (c.vertices[0] == c.vertices[-1])


def test_deterministic(meshes):
    V, F = meshes("l_block")
    a, b = extract(V, F, {"n_patches": 10}), extract(V, F, {"n_patches": 10})
    da, db = (wfm.to_dict(w) for w in (a, b))
    da.pop("timing"), db.pop("timing")
    assert dumps_json(da) == dumps_json(db)


@pytest.mark.parametrize("params", [{"n_patches": 10},
                                    {"search": {"n0": 4, "step": 6, "n_max": 16, "proxy_faces": 2000}}])
def test_curvature_alongside_gives_the_same_result(meshes, params):
    """workers=2 (the curvature in a forked process beside the patches, or beside the search on
    its proxy mesh) gives the wireframe and labels of workers=1, and its CPU counts the child."""
    V, F = meshes("l_block")
    one = methods.run(SWFG, V, F, params, method="swfg")
    two = methods.run(SWFG, V, F, params, method="swfg", workers=2)
    da, db = (wfm.to_dict(e.wireframe) for e in (one, two))
    da.pop("timing")
    t2 = db.pop("timing")
    assert t2["measured"]["peak_rss_children_mb"] > 0 and t2["stages"]["curvature_s"] > 0
    assert dumps_json(da) == dumps_json(db) and np.array_equal(one.labels, two.labels)


def _two_workers(V, F, params):
    import os

    e = methods.run(SWFG, V, F, params, method="swfg", workers=2)
    d = wfm.to_dict(e.wireframe)
    d.pop("timing")
    return dumps_json(d), e.labels, getattr(os, "sched_getscheduler", lambda pid: None)(0)


def test_two_workers_inside_a_daemonic_process(meshes):
    """In a multiprocessing.Pool worker, which may not fork, workers=2 computes everything in
    place: the one-worker result, and the Pool worker keeps its priority (the curvature's
    lowest priority is for a second process only: irreversible)."""
    import multiprocessing
    import os

    V, F = meshes("l_block")
    params = {"search": {"n0": 4, "step": 6, "n_max": 16, "proxy_faces": 2000}}
    one = methods.run(SWFG, V, F, params, method="swfg")
    with multiprocessing.get_context("fork").Pool(1) as pool:
        wire, labels, policy = pool.apply(_two_workers, (V, F, params))
    assert policy is None or policy == os.sched_getscheduler(0)
    d = wfm.to_dict(one.wireframe)
    d.pop("timing")
    assert wire == dumps_json(d) and np.array_equal(labels, one.labels)


def _sleeping_curvature(topo, kinds, lowest=False):
    """The curvature job whose second-process run (``lowest``) sleeps first (module level: a job
    goes to that process pickled by name)."""
    import time

    if lowest:
        time.sleep(60)
    return _curvature_with_crossings(topo, kinds)


def test_a_starved_curvature_is_computed_here(meshes, monkeypatch):
    """With the search, the second process computes the mesh's curvature at the lowest priority;
    when it gets no CPU while it is waited for (here: it sleeps), this process computes the
    curvature itself, and the result is the one-worker result."""
    import time

    from swfg import pipeline, process

    monkeypatch.setattr(pipeline, "_curvature_with_crossings", _sleeping_curvature)
    monkeypatch.setattr(process, "cores_taken", lambda ours: False)  # a busy CI machine: lowest anyway
    V, F = meshes("l_block")
    params = {"search": {"n0": 4, "step": 6, "n_max": 16, "proxy_faces": 2000}}
    one = methods.run(SWFG, V, F, params, method="swfg")
    said, t0 = [], time.perf_counter()
    two = methods.run(SWFG, V, F, params, method="swfg", workers=2, say=said.append)
    assert time.perf_counter() - t0 < 30
    assert any(m.startswith("curvature: ") and "of CPU in" in m for m in said)
    da, db = (wfm.to_dict(e.wireframe) for e in (one, two))
    da.pop("timing"), db.pop("timing")
    assert dumps_json(da) == dumps_json(db) and np.array_equal(one.labels, two.labels)


def test_patch_betas_are_crest_beta_per_patch(meshes):
    from swfg.crest import beta
    from swfg.curvature import curvature

    V, F = meshes("torus")
    topo = Topology(V, F)
    curv = curvature(topo)
    labels = (topo.face_centroids[:, 0] > 0).astype(np.int64) + 2 * (topo.face_centroids[:, 1] > 0)
    from swfg.crest import patch_betas

    got = patch_betas(topo, curv, labels)
    for q in range(4):
        assert got[q] == pytest.approx(beta(curv, np.unique(F[labels == q])), rel=1e-12)


def test_search_curve_is_the_reconstruction_hausdorff_of_each_candidate(meshes):
    from swfg.evaluate import evaluate
    from swfg.pipeline import search_patches

    V, F = meshes("l_block")
    params = {"search": {"n0": 4, "step": 3, "n_max": 22, "patience": 1, "tol": 0.5, "proxy_faces": 2000,
                         "quantile": 1.0, "confirm": 1}}
    wf, labels, ext = extract_full(V, F, params)
    curve = wf.stats["search_curve"]
    assert len(curve) >= 2 and all(n in range(4, 23, 3) for n, _ in curve)
    # the chosen full-resolution candidate's objective is what evaluate() measures for the final
    # wireframe with the search's sampling (an independent path: files-level reconstruction +
    # MeshLab, whose distances are exact to a few 1e-8; the objective's are libigl's)
    p = from_dict(SWFGParams, params)
    confirmed = dict(wf.stats["search_confirmed"])
    res = evaluate(V, F, wf, samples_per_face=p.search.samples_per_face, seed=p.seed)
    assert res["status"] == "ok" and confirmed[ext.n_proxies] == pytest.approx(res["hausdorff"], abs=1e-7)
    # and the proxy curve is the same measure of the proxy candidate on the proxy mesh
    chosen, pcurve, (Vs, Fs, _, _) = search_patches(V, F, Topology(V, F), p)
    assert len(Fs) <= 2000 and [list(x) for x in pcurve] == curve
    res = evaluate(Vs, Fs, wfm.Wireframe(curves=chosen.curves), samples_per_face=p.search.samples_per_face,
                   seed=p.seed)
    assert res["status"] == "ok" and dict(pcurve)[chosen.n] == pytest.approx(res["hausdorff"], abs=1e-7)
    # the default (confirm 0) extracts the proxy's choice once and scores nothing at full resolution
    wf0, _, ext0 = extract_full(V, F, {"search": {k: v for k, v in params["search"].items() if k != "confirm"}})
    assert wf0.stats["search_confirmed"] == [] and ext0.n_proxies == chosen.n
    assert wf.stats["n_patches"] == len(np.unique(labels))
    assert wf.timing["stages"]["search_s"] > 0
    assert_invariants(wf, V, F)
    dumps_json(wfm.to_dict(wf))  # refuses NaN/inf: N.A. points must be None


def _edge_set(wf):
    return set(map(tuple, np.sort(wf.edges(), axis=1).tolist()))


@pytest.mark.parametrize("scale,shift", [(1e-9, 0.0), (1e-9, 3e-9), (1e-3, 0.7), (1e9, 3e9), (7.3, -2.1)])
def test_search_is_invariant_under_similarity_transforms(meshes, scale, shift):
    # issue 11.5: after normalisation the transformed mesh differs from the original by last
    # bits only (≤ 1e-13 here); the searched wireframe must stay the same (≥ 99 % shared edges)
    V, F = meshes("l_block")
    W = normalize(V * scale + shift)[0]
    assert np.abs(W - V).max() < 1e-12
    ref, _, e0 = extract_full(V, F)
    got, _, e1 = extract_full(W, F)
    a, b = _edge_set(ref), _edge_set(got)
    assert e1.n_proxies == e0.n_proxies
    assert len(a & b) >= 0.99 * max(len(a), len(b))


def test_search_is_stable_under_last_bit_noise(meshes):
    # the decimated proxy mesh must not follow last bits (its decimator sees grid coordinates)
    V, F = meshes("l_block")
    ref, _, e0 = extract_full(V, F)
    W = V * (1 + 2e-16 * np.random.default_rng(0).standard_normal(V.shape))
    got, _, e1 = extract_full(W, F)
    a, b = _edge_set(ref), _edge_set(got)
    assert e1.n_proxies == e0.n_proxies and len(a & b) >= 0.99 * max(len(a), len(b))


def test_partition_at_fixed_n_is_invariant_under_similarity_transforms(meshes):
    V, F = meshes("torus")
    ref = extract_full(V, F, {"n_patches": 30})[1]
    for scale, shift in [(1e-9, 0.0), (1e9, 3e9)]:
        got = extract_full(normalize(V * scale + shift)[0], F, {"n_patches": 30})[1]
        assert (got == ref).mean() >= 0.99


# --------------------------------------------------------------------------------------------
# command line


def test_cli_extract_writes_json_obj_png_and_labels(meshes, tmp_path, capsys):
    from swfg.cli import main
    from swfg.io import write_mesh

    V, F = meshes("cube")
    src = write_mesh(tmp_path / "cube.ply", V, F)
    out = tmp_path / "out" / "cube.wire.json"
    npz = tmp_path / "out" / "cube.patches.npz"
    rc = main(["extract", str(src), "-o", str(out), "--patches", "6", "--param", "extension.lam=0.7",
               "--labels", str(npz)])
    assert rc == 0
    d = json.loads(out.read_text())
    assert d["format"] == "swfg-wireframe/1" and d["params"]["extension"]["lam"] == 0.7
    assert d["params"]["n_patches"] == 6
    assert d["stats"]["n_curves"] == 12
    obj = (tmp_path / "out" / "cube.wire.obj").read_text()
    assert obj.count("\nl ") == 12
    png = tmp_path / "out" / "cube.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    z = read_patches(npz, wire_sha256=methods.check_outputs(out, tmp_path / "out" / "cube.wire.obj"))
    assert z["labels"].shape == (len(F),) and z["n_patches"] == 6


def test_patch_count_is_the_count_of_the_saved_labels(meshes, tmp_path):
    # issue 16.5: Table 1 said 212 patches on a screw part whose saved labels hold 210 (the count
    # was labels.max() + 1 over labels that Alg. 1 had left with gaps); Table 1 reads the
    # extract record's n_patches, which is the wireframe's stat below
    V, F = meshes("cube")
    topo = Topology(V, F)
    labels = np.where(np.arange(len(F)) < len(F) // 2, 3, 7)  # two patches, ids with gaps
    ext = methods.Extraction(wireframe=wfm.Wireframe(curves=[]), labels=labels, n_proxies=9)
    methods.finish(ext, topo, "toy", SWFGParams(), 30.0, {"wall_s": 0.0})
    base = tmp_path / "toy"
    methods.write_outputs(ext, V, f"{base}.wire.json", f"{base}.wire.obj", f"{base}.patches.npz")
    saved = read_patches(f"{base}.patches.npz")
    assert ext.n_patches == ext.wireframe.stats["n_patches"] == len(np.unique(saved["labels"])) == 2
    assert saved["n_patches"] == 2


def test_cli_extract_reports_bad_parameter(meshes, tmp_path, capfd):
    from swfg.cli import main
    from swfg.io import write_mesh

    V, F = meshes("cube")
    src = write_mesh(tmp_path / "cube.ply", V, F)
    rc = main(["extract", str(src), "-o", str(tmp_path / "x.wire.json"), "--param", "nope=1"])
    assert rc == 2
    assert "unknown parameter(s) ['nope']" in capfd.readouterr().err


# --------------------------------------------------------------------------------------------
# the 12 stand-ins


@pytest.mark.slow
@pytest.mark.parametrize("name", ["buckle", "fighter", "gear", "holder", "latch", "mixer", "raised", "roller",
                                  "sofa", "tap", "telescope", "vase"])
def test_standin_wireframe_and_png(tmp_path, name):
    import matplotlib.image as mpimg

    from swfg.mesh import load_mesh
    from swfg.paper import TABLE1_PATCHES
    from swfg.render import SHARP_RED, mesh_png, patch_colors, wireframe_curves

    spec = datasets.list_models({"type": "standins", "names": [name]})[name]
    datasets.build(spec, tmp_path / f"{name}.ply")
    V, F, _ = load_mesh(tmp_path / f"{name}.ply", repair=False)
    wf, labels, _ = extract_full(V, F, {"n_patches": TABLE1_PATCHES[name]})
    # every curve a valid mesh-edge path meeting others only at endpoints, sharp flags by the rule
    assert wf.stats["n_curves"] > 0 and wf.stats["n_patches"] == len(np.unique(labels))
    assert_invariants(wf, V, F)
    topo = Topology(V, F)
    assert [c.sharp for c in wf.curves] == [wfm.is_sharp(c, topo) for c in wf.curves]
    png = mesh_png(tmp_path / f"{name}.png", V, F, face_colors=patch_colors(labels), curves=wireframe_curves(wf, V))
    img = mpimg.imread(png)[..., :3]
    # the wireframe is drawn: pixels in the sharp-red colour when there are sharp curves
    red = (np.abs(img - np.asarray(SHARP_RED)).max(axis=2) < 0.08).sum()
    assert (red > 50) == (wf.stats["n_sharp"] > 0)


def test_hundred_separate_tetrahedra_keep_their_sharp_edges():
    """100 disjoint tetrahedra (600 sharp edges): the search starts n0 proxies beyond one per
    component, and Alg. 1 does not move triangles across sharp edges, so the wireframe pins every
    corner and rebuilds the mesh exactly (it used to give 100 patches and 0 curves)."""
    rng = np.random.default_rng(0)
    tet = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], float)
    tf = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    V = np.vstack([tet * 0.5 + rng.uniform(-10, 10, 3) for _ in range(100)])
    F = np.vstack([tf + 4 * i for i in range(100)])
    V, F, _ = validate(V, F, "tetrahedra")
    V = normalize(V)[0]
    wf, labels, ext = extract_full(V, F)
    assert wf.stats["n_curves"] > 300 and all(c.sharp for c in wf.curves)
    assert set(np.unique(wf.vertex_ids())) == set(range(len(V)))  # every corner on the wireframe
    from swfg.evaluate import evaluate

    assert evaluate(V, F, wf)["hausdorff"] < 1e-9
