"""Mesh sets: the 12 stand-ins (counts, watertight, manifold, deterministic, plausible ground truth),
the gmsh-examples set, the folder set on HexMe and on bad input, and the CLI."""
from __future__ import annotations

import numpy as np
import pytest

from swfg import groundtruth
from swfg.datasets import PAPER_TRIANGLES, STANDINS, build, list_models, safe_name
from swfg.datasets.__main__ import main
from swfg.datasets.standins import build_standin
from swfg.mesh import MeshError, Topology, load_mesh

from shapes import in_processes


@pytest.fixture(scope="module")
def standins(tmp_path_factory):
    """All 12 stand-ins built once: name -> (report, V, F, gt)."""
    out = tmp_path_factory.mktemp("standins")
    specs = list_models({"type": "standins"})
    # the largest first, so that the two processes finish together
    names = sorted(specs, key=lambda name: -specs[name]["n_triangles"])
    reports = dict(zip(names, in_processes(build, [specs[name] for name in names],
                                           [out / f"{name}.ply" for name in names],
                                           [out / f"{name}.gt.json" for name in names],
                                           [out / f"{name}.png" if name == "vase" else None for name in names])))
    res = {}
    for name in specs:
        rep = reports[name]
        V, F, vrep = load_mesh(out / f"{name}.ply")
        res[name] = (rep, V, F, groundtruth.read(out / f"{name}.gt.json", V, F), vrep, out)
    return res


def test_all_twelve_listed():
    specs = list_models({"type": "standins"})
    assert sorted(specs) == sorted(PAPER_TRIANGLES) == sorted(STANDINS)
    assert all(s["n_triangles"] == PAPER_TRIANGLES[n] for n, s in specs.items())
    assert list(list_models({"type": "standins", "names": ["vase"]})) == ["vase"]
    with pytest.raises(ValueError, match="unknown stand-in"):
        list_models({"type": "standins", "names": ["teapot"]})


@pytest.mark.parametrize("name", sorted(PAPER_TRIANGLES))
def test_standin_mesh(standins, name):
    rep, V, F, gt, vrep, _ = standins[name]
    assert abs(len(F) / PAPER_TRIANGLES[name] - 1) <= 0.10
    assert rep["triangles"] == len(F)
    # the written PLY is the mesh the report and the ground truth describe
    assert vrep["watertight"] and vrep["n_components"] == 1 and vrep["winding_consistent"]
    assert vrep["merged_vertices"] == 0 and vrep["degenerate_faces"] == 0
    assert rep["watertight"] and rep["components"] == 1
    np.testing.assert_allclose(np.linalg.norm(np.ptp(V, axis=0)), 1.0)
    topo = Topology(V, F)
    assert (topo.edge_face_count == 2).all()
    # outward orientation: positive signed volume
    assert np.einsum("ij,ij->i", V[F[:, 0]], np.cross(V[F[:, 1]], V[F[:, 2]])).sum() > 0
    assert rep["n_gt_curves"] == len(gt["curves"]) > 0
    for c in gt["curves"]:
        assert (topo.edge_ids(np.stack([c["vertices"][:-1], c["vertices"][1:]], 1)) >= 0).all()


def _n_sharp(standins, name):
    return sum(c["sharp"] for c in standins[name][3]["curves"])


def test_sharp_counts_plausible(standins):
    # fighter: flat panels meeting at sharp edges; vase: one smooth sweep
    assert _n_sharp(standins, "fighter") > 3 * _n_sharp(standins, "vase")
    # gear: every one of the 20 teeth has at least 4 sharp flank/tip edges along its width
    assert _n_sharp(standins, "gear") >= 4 * 20
    # raised: the base plate alone is a box with 12 sharp edges (some split by the parts on top)
    assert _n_sharp(standins, "raised") >= 12
    # sofa: every edge is a large fillet, so nothing is sharp; tap: all junctions rounded, only
    # the foot's bottom rim is a crease
    assert _n_sharp(standins, "sofa") == 0
    assert _n_sharp(standins, "tap") <= 2
    # smooth objects have a low sharp share, CAD-like machined parts a high one
    share = {n: _n_sharp(standins, n) / len(standins[n][3]["curves"]) for n in standins}
    assert share["mixer"] < 0.4 and share["fighter"] > 0.7 and share["gear"] > 0.7
    # revolved and swept surfaces carry seams
    for n in ("vase", "roller", "telescope", "tap"):
        assert any(c["seam"] for c in standins[n][3]["curves"]), n


def test_convex_box_edges_positive(standins):
    """Dihedral sign convention holds on the built meshes: the gear's tooth tips are convex."""
    _, V, F, gt, _, _ = standins["gear"]
    topo = Topology(V, F)
    sharp = [c for c in gt["curves"] if c["sharp"]]
    signs = [np.median(topo.dihedral[topo.edge_ids(np.stack([c["vertices"][:-1], c["vertices"][1:]], 1))])
             for c in sharp]
    assert sum(s > 0 for s in signs) > 0.5 * len(signs)


def test_preview_written(standins):
    png = standins["vase"][5] / "vase.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_standin_deterministic():
    a = build_standin("raised")
    b = build_standin("raised")
    np.testing.assert_array_equal(a.V, b.V)
    np.testing.assert_array_equal(a.F, b.F)


def test_unknown_standin():
    with pytest.raises(ValueError, match="unknown stand-in"):
        build_standin("teapot")


# --------------------------------------------------------------------------------------------
# folder and gmsh-examples sets


def _step_box(path):
    from swfg.cad import gmsh_session

    with gmsh_session() as gmsh:
        gmsh.model.occ.addBox(0, 0, 0, 1, 1, 2)
        gmsh.model.occ.synchronize()
        gmsh.write(str(path))
    return path


@pytest.mark.shared
def test_hexme_folder_with_ground_truth(hexme_dir, tmp_path):
    specs = list_models({"type": "folder", "path": str(hexme_dir), "n_triangles": 5000})
    steps = sorted(hexme_dir.glob("*.st*p"))
    assert len(specs) == len(steps) > 0
    reports = in_processes(build, specs.values(), [tmp_path / f"{name}.ply" for name in specs],
                           [tmp_path / f"{name}.gt.json" for name in specs])
    for name, rep in zip(specs, reports):
        assert rep["watertight"] and rep["outward"], name  # the previews may cull their back faces
        V, F, _ = load_mesh(tmp_path / f"{name}.ply")
        gt = groundtruth.read(tmp_path / f"{name}.gt.json", V, F)
        assert len(gt["curves"]) == rep["n_gt_curves"] > 0, name


def test_folder_layouts_and_mesh_files(tmp_path):
    import trimesh

    (tmp_path / "cad").mkdir()
    _step_box(tmp_path / "cad" / "my part (v2).step")
    trimesh.creation.icosphere(2).export(tmp_path / "ball.stl")
    (tmp_path / "notes.txt").write_text("not a mesh")
    specs = list_models({"type": "folder", "path": str(tmp_path), "n_triangles": 2000})
    assert sorted(specs) == ["ball", "my_part_v2"]
    rep = build(specs["my_part_v2"], tmp_path / "o" / "p.ply", tmp_path / "o" / "p.gt.json")
    assert rep["n_gt_curves"] == 12 and rep["n_sharp"] == 12
    rep = build(specs["ball"], tmp_path / "o" / "b.ply", tmp_path / "o" / "b.gt.json")
    assert rep["n_gt_curves"] is None and not (tmp_path / "o" / "b.gt.json").exists()
    assert rep["triangles"] == 320 and rep["watertight"]


def test_folder_original_subfolder(tmp_path):
    (tmp_path / "original").mkdir()
    _step_box(tmp_path / "original" / "part.stp")
    assert list(list_models({"type": "folder", "path": tmp_path})) == ["part"]


def test_folder_bad_inputs(tmp_path):
    with pytest.raises(ValueError, match="does not exist"):
        list_models({"type": "folder", "path": str(tmp_path / "missing")})
    with pytest.raises(ValueError, match="no mesh or CAD files"):
        list_models({"type": "folder", "path": str(tmp_path)})
    with pytest.raises(ValueError, match="needs a 'path'"):
        list_models({"type": "folder"})
    with pytest.raises(ValueError, match="type"):
        list_models({"type": "zip"})
    (tmp_path / "a.stl").write_bytes(b"\x00garbage\xff" * 7)
    (tmp_path / "b.step").write_text("ISO-10303-21;\nnot really\n")
    specs = list_models({"type": "folder", "path": str(tmp_path)})
    for name in ("a", "b"):
        with pytest.raises(MeshError, match=f"{name}\\.st"):
            build(specs[name], tmp_path / "o.ply")
    (tmp_path / "a.obj").write_text("v 0 0 0\n")
    with pytest.raises(ValueError, match="two files give the model name 'a'"):
        list_models({"type": "folder", "path": str(tmp_path)})


def test_safe_name():
    assert safe_name("my part (v2)") == "my_part_v2"
    assert safe_name("a.b-c_d") == "a_b-c_d"
    assert safe_name("***") == "model"


@pytest.mark.parametrize("stem, name", [
    ("дом", "дом"), ("меш 1", "меш_1"), ("日本語 部品", "日本語_部品"), ("हिन्दी", "हिन्दी"),
    ("cafe\u0301", "caf\u00e9"), ("Ωμέγα.v2", "Ωμέγα_v2"), ("a/b\\c:d", "a_b_c_d"), ("x__y", "x__y"),
])
def test_safe_name_keeps_any_script(tmp_path, stem, name):
    assert safe_name(stem) == name
    # identifier characters (any script) and '-' only: a plain wildcard value and file name
    assert ("_" + name.replace("-", "_")).isidentifier()
    (tmp_path / f"{name}.record.json").write_text("{}")


def test_folder_unicode_names_distinct(tmp_path):
    obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n"
    for stem in ("дом", "кот", "меш 1"):
        (tmp_path / f"{stem}.obj").write_text(obj)
    _step_box(tmp_path / "деталь.step")
    specs = list_models({"type": "folder", "path": str(tmp_path), "n_triangles": 500})
    assert sorted(specs) == sorted(["дом", "кот", "меш_1", "деталь"])
    assert all(spec["name"] == n for n, spec in specs.items())
    rep = build(specs["деталь"], tmp_path / "деталь.ply", tmp_path / "деталь.gt.json")  # gmsh, non-ASCII path
    assert rep["watertight"] and rep["n_gt_curves"] > 0
    assert build(specs["меш_1"], tmp_path / "o.ply")["triangles"] == 4


def test_folder_names_that_collide_name_both_files(tmp_path):
    (tmp_path / "меш 1.obj").write_text("v 0 0 0\n")
    (tmp_path / "меш_1.ply").write_text("ply\n")
    with pytest.raises(ValueError, match=r"two files give the model name 'меш_1': .*меш 1\.obj and .*меш_1\.ply"):
        list_models({"type": "folder", "path": str(tmp_path)})


def test_build_reports_polygons_and_short_faces(tmp_path):
    (tmp_path / "quads.obj").write_text("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nv 2 1 0\n"
                                        "f 1 2 3 4\nf 2 5 6 3\nf 1 2\n")
    rep = build(list_models({"type": "folder", "path": str(tmp_path)})["quads"], tmp_path / "q.ply")
    assert rep["triangles"] == 4
    assert rep["repairs"]["polygons_triangulated"] == 2 and rep["repairs"]["short_faces_dropped"] == 1
    assert rep["repairs"]["non_manifold_vertices"] == 0


def test_gmsh_examples():
    with pytest.warns(UserWarning, match="gmsh-examples: skipping"):
        specs = list_models({"type": "gmsh-examples", "n_triangles": 3000})
    if not specs:
        pytest.skip("gmsh wheel ships no STEP examples")
    assert all(safe_name(n) == n for n in specs)
    assert "t20_data" not in specs  # same bytes as component8: listed once


def _gmsh_example(name):
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the skipped-copy warnings, tested above
        specs = list_models({"type": "gmsh-examples", "n_triangles": 3000})
    if name not in specs:
        pytest.skip(f"{name} not shipped with this gmsh")
    return specs[name]


def test_gmsh_assembly_keeps_touching_parts_apart(tmp_path):
    """as1-tu-203 is an assembly of touching solids: each stays a closed component (merging
    their coincident vertices would make non-manifold edges)."""
    rep = build(_gmsh_example("as1-tu-203"), tmp_path / "a.ply", tmp_path / "a.gt.json")
    assert rep["watertight"] and rep["components"] > 1 and rep["repairs"]["coincident_vertices_kept"] > 0


def test_gmsh_example_builds_with_gt(tmp_path):
    rep = build(_gmsh_example("component8"), tmp_path / "c.ply", tmp_path / "c.gt.json")
    assert rep["watertight"] and rep["n_gt_curves"] > 0


# --------------------------------------------------------------------------------------------
# CLI


def test_cli_list_and_build(tmp_path, capsys):
    assert main(["list"]) == 0
    out = capsys.readouterr().out
    assert all(n in out for n in PAPER_TRIANGLES)
    assert main(["build", "standins", str(tmp_path), "--names", "raised", "--no-preview"]) == 0
    assert (tmp_path / "raised.ply").exists() and (tmp_path / "raised.gt.json").exists()
    assert not (tmp_path / "raised.png").exists()
    assert main(["build", "standins", str(tmp_path), "--names", "teapot"]) == 2
    assert main(["list", "folder", "--path", str(tmp_path / "nope")]) == 2
