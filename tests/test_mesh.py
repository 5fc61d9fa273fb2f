"""swfg.mesh: loading, validation (bad input → clear MeshError), normalisation, topology."""
from __future__ import annotations

from functools import partial

import numpy as np
import pytest
import trimesh
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from swfg.io import ply_bytes, read_own_ply
from swfg.mesh import MeshError, Topology, _read_trimesh, load_mesh, normalize, validate

from shapes import in_processes


def box(subdiv=0):
    m = trimesh.creation.box(extents=(2.0, 1.0, 0.5))
    for _ in range(subdiv):
        m = m.subdivide()
    return np.asarray(m.vertices), np.asarray(m.faces)


# ------------------------------------------------------------------ validation: fatal defects

def test_empty_mesh_is_an_error():
    with pytest.raises(MeshError, match="m.obj: empty mesh"):
        validate(np.empty((0, 3)), np.empty((0, 3), int), "m.obj")
    with pytest.raises(MeshError, match="m.obj: 3 vertices but no faces"):
        validate(np.eye(3), np.empty((0, 3), int), "m.obj")
    with pytest.raises(MeshError, match="m.obj: 1 faces but no vertices"):
        validate(np.empty((0, 3)), [[0, 1, 2]], "m.obj")


def test_nan_coordinates_named():
    V, F = box()
    V = V.copy()
    V[3, 1] = np.nan
    with pytest.raises(MeshError, match=r"part\.ply: 1 vertices have non-finite .* index 3"):
        validate(V, F, "part.ply")


def test_out_of_range_indices_named():
    V, F = box()
    F = F.copy()
    F[5, 2] = 10**9
    with pytest.raises(MeshError, match=r"out of range .* first face 5"):
        validate(V, F, "x.off")
    F[5, 2] = -1
    with pytest.raises(MeshError, match="out of range"):
        validate(V, F, "x.off")


def test_non_manifold_edge_is_fatal():
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1]], float)
    F = np.array([[0, 1, 2], [1, 0, 3], [0, 1, 4]])
    with pytest.raises(MeshError, match=r"fin\.stl: 1 non-manifold edges .* vertices 0 and 1 \(3 faces\)"):
        validate(V, F, "fin.stl")


def test_wrong_shapes():
    with pytest.raises(MeshError, match=r"shape \(n, 3\)"):
        validate(np.zeros((4, 2)), np.array([[0, 1, 2]]), "a")
    with pytest.raises(MeshError, match=r"a: faces must be triangles .* got shape \(1, 2\)"):
        validate(np.eye(3), np.array([[0, 1]]), "a")
    with pytest.raises(MeshError, match="not integers"):
        validate(np.eye(3), np.array([[0, 1, 1.5]]), "a")


# ------------------------------------------------------------------ validation: repairs

def test_repairs_are_counted_not_fatal():
    V, F = box()
    # a triangle soup: every face with its own three vertices
    Vs, Fs = V[F].reshape(-1, 3), np.arange(3 * len(F)).reshape(-1, 3)
    Fs = np.vstack([Fs, Fs[:2], [[0, 0, 1]], [[0, 1, 2]]])  # 2 copies, 1 degenerate, 1 re-listed
    Vs = np.vstack([Vs, [[9, 9, 9]]])  # unreferenced
    V2, F2, rep = validate(Vs, Fs, "soup")
    assert len(F2) == len(F) and len(V2) == len(V)
    assert rep["merged_vertices"] == 3 * len(F) - len(V)
    assert rep["duplicate_faces"] == 3  # the two copies plus the re-listed first face
    assert rep["degenerate_faces"] == 1
    assert rep["unreferenced_vertices"] == 1
    assert rep["watertight"] and rep["n_components"] == 1 and rep["winding_consistent"]


def test_zero_area_face_dropped():
    V, F = box()
    V = np.vstack([V, [[0.1, 0.1, 5], [0.2, 0.2, 5], [0.3, 0.3, 5]]])  # collinear
    F = np.vstack([F, [[8, 9, 10]]])
    _, F2, rep = validate(V, F, "a")
    assert rep["degenerate_faces"] == 1 and len(F2) == 12


def test_open_and_multi_component_reported():
    V, F = box()
    V2 = np.vstack([V, V + 5])
    F2 = np.vstack([F[1:], F + len(V)])
    _, _, rep = validate(V2, F2, "two")
    assert rep["n_components"] == 2 and rep["n_boundary_loops"] == 1 and not rep["watertight"]


def test_outward_says_whether_every_face_faces_out():
    # what a picture may cull. The box's faces point away from its centre (checked here, not
    # taken from the code): outward; reversed, inward, unless the repair winds it back
    V, F = box(1)
    n = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    assert (np.einsum("ij,ij->i", n, V[F].mean(axis=1) - V.mean(axis=0)) > 0).all()
    assert validate(V, F, "box")[2]["outward"]
    assert validate(V, F, "box", repair=False)[2]["outward"]
    assert not validate(V, F[:, ::-1], "inward", repair=False)[2]["outward"]
    assert validate(V, F[:, ::-1], "inward")[2]["outward"]
    assert not validate(V, F[1:], "open")[2]["outward"]  # its inside shows through the hole
    two = np.vstack([V, V + 5]), np.vstack([F, F[:, ::-1] + len(V)])
    assert not validate(*two, "one part inward", repair=False)[2]["outward"]
    assert validate(*two, "one part inward")[2]["outward"]
    mixed = F.copy()
    mixed[0] = mixed[0, ::-1]  # closed but wound inconsistently
    assert not validate(V, mixed, "mixed", repair=False)[2]["outward"]


def test_bowtie_vertex_reported_and_split():
    from shapes import bowtie

    V, F = bowtie()
    rep = validate(V, F, "bow", repair=False)[2]
    assert rep["non_manifold_vertices"] == 1 and rep["split_vertices"] == 0 and rep["n_vertices"] == len(V)
    V2, F2, rep = validate(V, F, "bow")  # kept by default, counted
    assert rep["non_manifold_vertices"] == 1 and rep["split_vertices"] == 0 and np.array_equal(V2, V)
    V2, F2, rep = validate(V, F, "bow", split_nonmanifold=True)
    assert rep["non_manifold_vertices"] == 1 and rep["split_vertices"] == 1 and len(V2) == len(V) + 1
    assert np.array_equal(V2[-1], V[0]) and len(Topology(V2, F2).non_manifold_vertices) == 0
    # each fan keeps its own copy of the shared vertex, and nothing else moved
    assert set(F2[:3, 0]) == {0} and set(F2[3:, 0]) == {len(V)} and np.array_equal(V2[:len(V)], V)
    assert rep["n_components"] == 2 and rep["n_boundary_loops"] == 2


def test_tetrahedra_touching_at_a_vertex_become_two_closed_parts():
    # an STL-like soup: merging duplicates joins the two solids at one vertex, which is then split
    t = trimesh.creation.box().vertices[[0, 3, 5, 6]]
    tet = trimesh.convex.convex_hull(t)
    a, b = tet.vertices, 2 * tet.vertices[tet.vertices.argmax(0)[0]] - tet.vertices  # point mirror
    soup = np.vstack([a[tet.faces].reshape(-1, 3), b[tet.faces].reshape(-1, 3)])
    V, F, rep = validate(soup, np.arange(len(soup)).reshape(-1, 3), "two.stl", split_nonmanifold=True)
    assert rep["merged_vertices"] == len(soup) - 7 and rep["split_vertices"] == 1
    assert rep["watertight"] and rep["n_components"] == 2 and rep["winding_consistent"]
    assert len(V) == 8 and len(Topology(V, F).non_manifold_vertices) == 0


# ------------------------------------------------------------------ property tests on bad arrays

@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(V=arrays(np.float64, st.tuples(st.integers(0, 12), st.just(3)),
                elements=st.floats(allow_nan=True, allow_infinity=True, width=64)),
       F=arrays(np.int64, st.tuples(st.integers(0, 12), st.just(3)),
                elements=st.integers(-3, 2**40)))
def test_arbitrary_arrays_validate_or_raise_mesherror(V, F):
    try:
        V2, F2, rep = validate(V, F, "fuzz.obj")
    except MeshError as exc:
        assert str(exc).startswith("fuzz.obj: ")
        return
    assert np.isfinite(V2).all() and len(F2) > 0
    assert F2.min() >= 0 and F2.max() < len(V2)
    assert rep["n_faces"] == len(F2)


# ------------------------------------------------------------------ files

@pytest.mark.parametrize("content, defect", [
    (b"", "empty file"),
    (b"v 0 0 0\nv 1 0 0\nv 0 1\nf 1 2 3\n", None),          # truncated vertex line
    (b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n", None),         # index beyond the vertices
    (b"v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n", "non-finite"),
    (b"v 0 0 0\nv 1 0 0\n", "2 vertices but no faces"),
])
def test_bad_obj_files(tmp_path, content, defect):
    p = tmp_path / "bad.obj"
    p.write_bytes(content)
    with pytest.raises(MeshError) as info:
        load_mesh(p)
    assert str(info.value).startswith(str(p))
    if defect:
        assert defect in str(info.value)


@settings(max_examples=25, deadline=None)
@given(blob=st.binary(min_size=1, max_size=400), suffix=st.sampled_from([".obj", ".ply", ".stl", ".off"]))
def test_binary_garbage_gives_mesherror(tmp_path_factory, blob, suffix):
    p = tmp_path_factory.mktemp("g") / f"garbage{suffix}"
    p.write_bytes(blob)
    try:
        V, F, _ = load_mesh(p)
    except MeshError as exc:
        assert str(exc).startswith(str(p))
    else:  # garbage that happens to parse must still be a valid mesh
        assert len(F) and F.max() < len(V)


def _valid_files() -> dict[str, bytes]:
    """A small closed mesh in every readable encoding: name (with suffix) -> file bytes."""
    m = trimesh.Trimesh(*box(1), process=False)
    return {"bin.stl": m.export(file_type="stl"), "ascii.stl": m.export(file_type="stl_ascii").encode(),
            "m.obj": m.export(file_type="obj").encode(), "m.off": m.export(file_type="off").encode(),
            "bin.ply": m.export(file_type="ply", encoding="binary"),
            "ascii.ply": m.export(file_type="ply", encoding="ascii"), "own.ply": ply_bytes(m.vertices, m.faces)}


VALID_FILES = _valid_files()


def test_a_mesh_error_crosses_processes_as_it_is(tmp_path):
    """A MeshError keeps its file and defect through pickle, so that a process pool over many
    parts raises it as it was raised (it raised BrokenProcessPool, the error not unpickling)."""
    import pickle

    bad = tmp_path / "bad.ply"
    bad.write_text("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nend_header\n0\n1\n2\n")
    with pytest.raises(MeshError) as raised:
        load_mesh(bad)
    back = pickle.loads(pickle.dumps(raised.value))
    assert type(back) is MeshError and str(back) == str(raised.value) == f"{bad}: {back.defect}"
    assert (back.name, back.defect) == (raised.value.name, raised.value.defect) == (str(bad), raised.value.defect)
    with pytest.raises(MeshError, match=r"bad\.ply: unreadable PLY file"):
        in_processes(load_mesh, [bad], workers=1)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(name=st.sampled_from(sorted(VALID_FILES)), data=st.data())
def test_truncated_or_corrupted_files_give_mesh_or_mesherror(tmp_path_factory, name, data):
    """A valid file cut at a random byte and/or with a few random bytes overwritten, or replaced by
    random bytes: either a valid mesh or a MeshError that starts with the file name and names a
    real defect (a non-empty file is never called an empty mesh). Never another exception."""
    blob = VALID_FILES[name]
    if data.draw(st.booleans(), label="random bytes"):
        blob = data.draw(st.binary(min_size=1, max_size=len(blob)), label="bytes")
    else:
        blob = bytearray(blob[:data.draw(st.integers(1, len(blob)), label="cut")])
        for i, b in data.draw(st.lists(st.tuples(st.integers(0, len(blob) - 1), st.integers(0, 255)),
                                       max_size=3), label="overwrite"):
            blob[i] = b
    p = tmp_path_factory.mktemp("cut") / name
    p.write_bytes(bytes(blob))
    try:
        V, F, rep = load_mesh(p)
    except MeshError as exc:
        msg = str(exc)
        assert msg.startswith(f"{p}: ") and "empty mesh" not in msg and "empty file" not in msg, msg
        return
    assert V.dtype == np.float64 and V.shape[1] == 3 and np.isfinite(V).all()
    assert F.dtype == np.int64 and F.shape[1] == 3 and len(F) and 0 <= F.min() and F.max() < len(V)
    assert rep["n_faces"] == len(F) and rep["n_vertices"] == len(V)


def test_one_far_vertex_is_not_called_an_empty_mesh(tmp_path):
    """The case hypothesis found: one byte of a binary STL's first vertex overwritten puts that
    vertex ~1e14 away, and every face is then degenerate at the bounding box's scale."""
    blob = bytearray(VALID_FILES["bin.stl"])
    blob[131] = 87  # the high byte of the first triangle's third vertex's z (float32)
    p = tmp_path / "bin.stl"
    p.write_bytes(bytes(blob))
    with pytest.raises(MeshError) as info:
        load_mesh(p)
    msg = str(info.value)
    assert msg.startswith(f"{p}: all ") and "degenerate" in msg and "far" in msg and "empty" not in msg


def test_missing_and_unsupported_files(tmp_path):
    with pytest.raises(MeshError, match="no such file"):
        load_mesh(tmp_path / "nope.ply")
    (tmp_path / "a.xyz").write_text("1 2 3\n")
    with pytest.raises(MeshError, match="unsupported file type"):
        load_mesh(tmp_path / "a.xyz")
    (tmp_path / "bad.step").write_text("ISO-10303-21;\nthis is not step\n")
    with pytest.raises(MeshError, match="bad.step"):
        load_mesh(tmp_path / "bad.step")


def _raises(path, *parts):
    """load_mesh(path) raises a MeshError that starts with the file name and contains ``parts``."""
    with pytest.raises(MeshError) as info:
        load_mesh(path)
    msg = str(info.value)
    assert msg.startswith(f"{path}: ") and all(p in msg for p in parts), msg
    return msg


def test_vertices_without_faces_named(tmp_path):
    p = tmp_path / "points.obj"
    p.write_text("".join(f"v {i} {i * i} 0\n" for i in range(10)))
    assert "no vertices" not in _raises(p, "10 vertices but no faces")
    p.write_text("v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2\n")
    _raises(p, "3 vertices but no triangles (1 faces of fewer than 3 vertices)")


@pytest.mark.parametrize("keep", [300, 90, 40])
def test_truncated_binary_stl_named(tmp_path, keep):
    blob = trimesh.creation.box().export(file_type="stl")  # binary, 12 triangles: 684 bytes
    p = tmp_path / "cut.stl"
    p.write_bytes(blob[:keep])
    msg = _raises(p, "truncated binary STL", f"{keep} bytes")
    assert "empty" not in msg


def test_truncated_ascii_stl_named(tmp_path):
    text = trimesh.creation.box().export(file_type="stl_ascii")
    p = tmp_path / "cut.stl"
    p.write_text(text[: len(text) // 2])
    _raises(p, "truncated ASCII STL")


@pytest.mark.parametrize("suffix", [".stl", ".obj"])
def test_garbage_files_unreadable(tmp_path, suffix):
    p = tmp_path / f"noise{suffix}"
    p.write_bytes(np.random.default_rng(1).integers(0, 256, 500, dtype=np.uint8).tobytes())
    assert "empty" not in _raises(p, "unreadable")
    p.write_text("hello\nthis is not a mesh\n")
    _raises(p, "unreadable")


@pytest.mark.parametrize("name", ["x.obj", "x.step"])
def test_directory_is_not_a_file(tmp_path, name):
    (tmp_path / name).mkdir()
    _raises(tmp_path / name, "is a directory")


# ------------------------------------------------------------------ polygons

QUADS = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nv 2 1 0\n"
PLY_HEAD = ("ply\nformat {fmt} 1.0\nelement vertex 6\nproperty float x\nproperty float y\n"
            "property float z\nelement face {nf}\nproperty list uchar int vertex_indices\nend_header\n")


def _polygon_files(tmp_path):
    """The same mesh (a quad, a triangle, a 2-vertex face) as OBJ, OFF and ASCII PLY."""
    faces = [[0, 1, 2, 3], [1, 4, 5], [0, 4]]
    xyz = [[float(c) for c in ln.split()[1:]] for ln in QUADS.splitlines()]
    files = {"obj": QUADS + "".join("f " + " ".join(str(i + 1) for i in f) + "\n" for f in faces),
             "off": "OFF\n6 3 0\n" + "".join(" ".join(map(str, v)) + "\n" for v in xyz)
                    + "".join(f"{len(f)} " + " ".join(map(str, f)) + "\n" for f in faces),
             "ply": PLY_HEAD.format(fmt="ascii", nf=3) + "".join(" ".join(map(str, v)) + "\n" for v in xyz)
                    + "".join(f"{len(f)} " + " ".join(map(str, f)) + "\n" for f in faces)}
    out = []
    for ext, text in files.items():
        out.append(tmp_path / f"poly.{ext}")
        out[-1].write_text(text)
    return out


def test_polygons_triangulated_and_short_faces_counted(tmp_path):
    for p in _polygon_files(tmp_path):
        V, F, rep = load_mesh(p)
        assert len(F) == 3 and rep["polygons_triangulated"] == 1 and rep["short_faces_dropped"] == 1, p.name
        assert np.isclose(trimesh.Trimesh(V, F).area, 1.5), p.name  # the quad's two triangles + 1/2


def test_binary_ply_quads_counted(tmp_path):
    # trimesh reads binary PLY lists of one length only (mixed sizes are a MeshError)
    xyz = np.array([[float(c) for c in ln.split()[1:]] for ln in QUADS.splitlines()], "<f4")
    rows = np.zeros(2, dtype=[("n", "u1"), ("idx", "<i4", 4)])  # packed: uchar count, 4 int indices
    rows["n"], rows["idx"] = 4, [[0, 1, 2, 3], [1, 4, 5, 2]]
    p = tmp_path / "quads.ply"
    p.write_bytes(PLY_HEAD.format(fmt="binary_little_endian", nf=2).encode() + xyz.tobytes() + rows.tobytes())
    V, F, rep = load_mesh(p)
    assert len(F) == 4 and rep["polygons_triangulated"] == 2 and rep["short_faces_dropped"] == 0
    assert np.isclose(trimesh.Trimesh(V, F).area, 2.0)


def test_validate_triangulates_polygon_arrays():
    V = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [-1, 0.5, 0]], float)
    _, F, rep = validate(V, [[0, 1, 2, 3]], "quad")
    assert len(F) == 2 and rep["polygons_triangulated"] == 1 and rep["n_faces_in"] == 1
    _, F, rep = validate(V, [[0, 1, 2, 3, 4]], "pentagon")
    assert len(F) == 3 and rep["polygons_triangulated"] == 1
    assert validate(*box(), "tri")[2]["polygons_triangulated"] == 0


def test_roundtrip_ply(tmp_path):
    from swfg.io import write_mesh

    V, F = box(1)
    write_mesh(tmp_path / "b.ply", V, F)
    V2, F2, rep = load_mesh(tmp_path / "b.ply")
    assert np.array_equal(V2, V) and np.array_equal(F2, F) and rep["watertight"]  # float64 kept exactly


@pytest.mark.parametrize("repair", [True, False])
def test_load_mesh_hands_over_the_topology_of_its_arrays(tmp_path, repair):
    from swfg.io import write_mesh

    tm = trimesh.creation.annulus(r_min=0.3, r_max=1.0, height=0.4, sections=24)
    F = np.asarray(tm.faces).copy()
    F[::7] = F[::7, ::-1]  # faces to re-wind: the repair returns a new F
    write_mesh(tmp_path / "a.ply", np.asarray(tm.vertices), F)
    V, F, rep, topo = load_mesh(tmp_path / "a.ply", repair=repair, topology=True)
    assert rep["flipped_faces"] == (len(F[::7]) if repair else 0)
    assert topo.V is V and topo.F is F  # the topology of exactly the returned mesh
    fresh = Topology(V, F)
    for name in ("edges", "face_neighbors", "face_components", "vertex_normals", "face_areas"):
        assert np.array_equal(getattr(topo, name), getattr(fresh, name))
    assert "corner_fans" not in topo.__dict__  # the checks' own caches are not carried along


def test_moved_topology_is_a_fresh_topology_of_the_new_positions():
    """Every cached property of ``topo.moved(V2)`` equals a Topology built on ``V2`` (the
    connectivity carried over, the geometry recomputed), for a normalisation and a bend."""
    V, F = box(2)
    topo = Topology(V, F).build_all()
    for V2 in (normalize(V)[0], V + 0.1 * np.sin(3 * V[:, [1, 2, 0]])):
        got, ref = topo.moved(V2).build_all(), Topology(V2, F).build_all()
        assert set(got.__dict__) == set(ref.__dict__)
        for name, value in ref.__dict__.items():
            if name in ("V", "F"):
                continue
            other = got.__dict__[name]
            if isinstance(value, dict):  # k-rings
                assert value.keys() == other.keys() and all((value[k] != other[k]).nnz == 0 for k in value)
            elif hasattr(value, "tocsr"):
                assert (value != other).nnz == 0, name
            elif isinstance(value, (list, tuple)):
                assert len(value) == len(other) and all(np.array_equal(a, b) for a, b in zip(value, other))
            else:
                assert np.array_equal(value, other), name
    with pytest.raises(ValueError, match="shape"):
        topo.moved(V[:-1])


def test_own_ply_is_read_as_trimesh_reads_it(tmp_path):
    V, F = box(2)
    V = V + 1e-3 * np.sin(np.arange(V.size)).reshape(V.shape)  # coordinates with all 64 bits
    (tmp_path / "own.ply").write_bytes(ply_bytes(V, F))
    got, ref = read_own_ply(tmp_path / "own.ply"), _read_trimesh(tmp_path / "own.ply")
    assert got[0].dtype == ref[0].dtype == np.float64 and got[1].dtype == ref[1].dtype == np.int64
    assert np.array_equal(got[0], ref[0]) and np.array_equal(got[1], ref[1]) and np.array_equal(got[1], F)
    # any other PLY (trimesh's own float32 export, a truncated file) is left to trimesh
    (tmp_path / "tm.ply").write_bytes(trimesh.Trimesh(V, F, process=False).export(file_type="ply"))
    (tmp_path / "cut.ply").write_bytes(ply_bytes(V, F)[:-3])
    assert read_own_ply(tmp_path / "tm.ply") is None and read_own_ply(tmp_path / "cut.ply") is None


@pytest.mark.parametrize("shape", ["box", "sphere", "degenerate"])
def test_normals_and_areas_are_trimeshs_bit_for_bit(shape):
    if shape == "box":
        V, F = box(2)
    elif shape == "sphere":
        m = trimesh.creation.icosphere(3)
        V, F = np.asarray(m.vertices) * 1e-3 + 7.0, np.asarray(m.faces)
    else:  # a zero-area face, a sliver and a vertex without faces
        V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [2, 0, 0], [5, 5, 5], [0.5, 1e-9, 0]], float)
        F = np.array([[0, 1, 2], [0, 1, 3], [1, 3, 5], [2, 1, 3]])
    topo, tm = Topology(V, F), trimesh.Trimesh(V, F, process=False, validate=False)
    assert np.array_equal(topo.face_normals, tm.face_normals)
    assert np.array_equal(topo.face_areas, tm.area_faces)
    assert np.array_equal(topo.vertex_normals, tm.vertex_normals)


@pytest.mark.shared
def test_hexme_step_watertight_near_target(hexme_dir):
    """Issue 2: every HexMe STEP part meshes watertight and manifold within ±10% of 50k."""
    paths = sorted(hexme_dir.glob("*.st*p"))
    for p, (V, F, rep) in zip(paths, in_processes(partial(load_mesh, n_triangles=50_000), paths)):
        assert abs(len(F) / 50_000 - 1) <= 0.10, (p.name, len(F))
        assert rep["watertight"] and rep["winding_consistent"], p.name


# ------------------------------------------------------------------ normalisation

def test_normalize_unit_diagonal_and_transform():
    V, _ = box()
    V = V * 7 + [3, -2, 11]
    Vn, T = normalize(V)
    lo, hi = Vn.min(0), Vn.max(0)
    assert np.allclose((lo + hi) / 2, 0) and np.isclose(np.linalg.norm(hi - lo), 1)
    assert np.allclose((np.c_[V, np.ones(len(V))] @ T.T)[:, :3], Vn)


# ------------------------------------------------------------------ topology

def test_cube_topology():
    V, F = box()
    T = Topology(V, F)
    assert T.edges.shape == (18, 2) and np.all(T.edge_face_count == 2)
    assert np.allclose(T.face_areas.sum(), 2 * (2 * 1 + 2 * 0.5 + 1 * 0.5))
    d = np.degrees(T.dihedral)
    assert np.sum(np.isclose(d, 90)) == 12 and np.sum(np.isclose(d, 0)) == 6
    assert T.face_adjacency.shape == (18, 2)
    assert (T.face_neighbors >= 0).all()
    assert T.boundary_loops == [] and T.face_components.max() == 0 and T.winding_consistent
    # every face's neighbour across edge j shares that edge
    for f in range(len(F)):
        for j in range(3):
            g = T.face_neighbors[f, j]
            assert T.face_edges[f, j] in T.face_edges[g]


def test_half_edges_and_corner_fans_against_their_definitions():
    """Each edge's half-edges are edge j of face f (``3 f + j``) with the edge's two vertices,
    and the corner fans are the components of the corners joined across interior edges, checked
    against a per-vertex walk (scipy on a small graph), on a closed mesh, an open one and one
    with a flipped face (the two faces of an edge then run it the same way)."""
    import scipy.sparse as sp
    from scipy.sparse.csgraph import connected_components

    from shapes import bowtie

    V, F = box(2)
    Fflip = F.copy()
    Fflip[3] = Fflip[3, ::-1]
    for V_, F_ in ((V, F), (V, F[5:]), (V, Fflip), bowtie()):
        T = Topology(V_, F_)
        he = T.edge_halfedges
        for col in (0, 1):
            h = he[:, col]
            ok = h >= 0
            a, b = F_.ravel()[h[ok]], F_[h[ok] // 3, (h[ok] % 3 + 1) % 3]
            assert np.array_equal(np.sort(np.stack([a, b], 1), axis=1), T.edges[ok])
        assert np.array_equal(T.edge_faces, np.where(he >= 0, he // 3, -1))
        # reference: corners of vertex v in faces f, g joined when f and g share an edge at v
        pairs = []
        for e in np.flatnonzero(T.edge_face_count == 2):
            f, g = T.edge_faces[e]
            for v in T.edges[e]:
                pairs.append((3 * f + list(F_[f]).index(v), 3 * g + list(F_[g]).index(v)))
        a, b = np.array(pairs).T
        n = 3 * len(F_)
        ref = connected_components(sp.coo_matrix((np.ones(len(a)), (a, b)), shape=(n, n)), directed=False)[1]
        assert np.array_equal(T.corner_fans, ref)


def test_concave_dihedral_is_negative():
    # an L-shaped prism has one concave edge running along its length
    import gmsh  # noqa: F401
    from swfg.cad import gmsh_session, mesh_current_model

    with gmsh_session() as g:
        a = g.model.occ.addBox(0, 0, 0, 2, 1, 1)
        b = g.model.occ.addBox(0, 0, 0, 1, 2, 1)
        g.model.occ.fuse([(3, a)], [(3, b)])
        g.model.occ.synchronize()
        V, F = mesh_current_model(g, 2000).mesh
    V, F, rep = validate(V, F, "L")
    assert rep["watertight"]
    T = Topology(V, F)
    d = np.degrees(T.dihedral)
    concave = T.edges[np.isclose(d, -90, atol=1e-6)]
    assert len(concave) > 0
    pts = V[concave.ravel()]
    assert np.allclose(pts[:, :2], [1, 1])  # the re-entrant edge x = y = 1


def test_rings_and_edge_ids():
    V, F = box(2)
    T = Topology(V, F)
    v = 0
    ring = T.one_ring(v)
    assert set(ring) == set(T.edges[T.edges[:, 0] == v, 1]) | set(T.edges[T.edges[:, 1] == v, 0])
    R2 = T.k_ring(2)
    two = set(R2.indices[R2.indptr[v]:R2.indptr[v + 1]])
    expect = set(ring) | {w for u in ring for w in T.one_ring(u)}
    assert two == expect - {v}
    ids = T.edge_ids(np.vstack([T.edges[::-1, ::-1], [[0, 0]]]))
    assert np.array_equal(ids[:-1], np.arange(len(T.edges))[::-1]) and ids[-1] == -1


def test_boundary_loops_of_open_mesh():
    m = trimesh.creation.cylinder(radius=1, height=1, sections=32)
    # drop both caps: faces whose normal is vertical
    keep = np.abs(m.face_normals[:, 2]) < 0.5
    V, F, rep = validate(m.vertices, m.faces[keep], "tube")
    T = Topology(V, F)
    loops = T.boundary_loops
    assert len(loops) == 2 and all(lp[0] == lp[-1] and len(lp) == 33 for lp in loops)
    assert rep["n_boundary_loops"] == 2


def test_winding_made_consistent_and_outward():
    V, F = box(1)
    inverted = F[:, ::-1]
    _, F2, rep = validate(V, inverted, "inside-out")
    assert rep["flipped_faces"] == len(F) and np.array_equal(F2, F)
    mixed = F.copy()
    mixed[::3] = mixed[::3, ::-1]
    _, F3, rep = validate(V, mixed, "mixed")
    assert rep["winding_consistent"] and rep["flipped_faces"] == len(F[::3])
    assert Topology(V, F3).winding_consistent
    assert np.isclose(trimesh.Trimesh(V, F3, process=False).volume, 1.0)


def test_mesherror_importable_from_mesh_and_errors():
    from swfg import errors, mesh

    assert mesh.MeshError is errors.MeshError and issubclass(errors.MeshError, ValueError)
