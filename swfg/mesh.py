"""Mesh kernel: loading, validation, normalisation and cached topology.

Meshes are ``(V, F)``: ``V`` float64 ``(n, 3)``, ``F`` int64 ``(m, 3)``. Everything that enters the
pipeline goes through :func:`load_mesh` (or :func:`validate`) and :func:`normalize`; every stage
then asks one :class:`Topology` for adjacency instead of recomputing it.
"""
from __future__ import annotations

import hashlib
import os
import re
from functools import cached_property
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from . import graph
from .errors import MeshError, check_input_file

if TYPE_CHECKING:  # scipy.sparse is imported where a matrix is made: `swfg evaluate`'s first
    import scipy.sparse as sp  # process imports this module (for its defaults), not scipy

__all__ = ["MeshError", "load_mesh", "validate", "validated_topology", "normalize", "mesh_sha256", "Topology",
           "MESH_SUFFIXES", "CAD_SUFFIXES"]

MESH_SUFFIXES = (".obj", ".ply", ".stl", ".off")
CAD_SUFFIXES = (".step", ".stp", ".brep", ".brp", ".iges", ".igs")


# --------------------------------------------------------------------------------------------
# loading


def load_mesh(path: str | os.PathLike, n_triangles: int = 50_000, *, repair: bool = True, topology: bool = False):
    """Read a triangle mesh or mesh a CAD file, then :func:`validate` it.

    OBJ/PLY/STL/OFF are read with trimesh (polygons are fanned into triangles and counted as
    ``polygons_triangulated``, faces of 1-2 vertices dropped and counted as
    ``short_faces_dropped``); STEP/STP/BREP/IGES are
    meshed by gmsh's OpenCASCADE kernel to about ``n_triangles`` triangles (see
    :func:`swfg.cad.mesh_cad`).

    Parameters
    ----------
    path : path to the file
    n_triangles : target triangle count for CAD files (ignored for meshes)
    repair : passed to :func:`validate`
    topology : also return the mesh's :class:`Topology` (built by the validation; pass it on to
        an extraction or evaluation of exactly this ``V`` and ``F`` instead of building another)

    Returns
    -------
    V : (n, 3) float64
    F : (m, 3) int64
    report : dict from :func:`validate`
    topo : Topology of ``V`` and ``F`` (only with ``topology``)

    Raises
    ------
    MeshError
        missing file or a directory, empty, truncated, unreadable or malformed file (the message
        starts with the file name and says which), or any fatal defect found by :func:`validate`.
    """
    path = check_input_file(path)
    name = str(path)
    suffix = path.suffix.lower()
    if suffix in CAD_SUFFIXES:
        from .cad import mesh_cad

        V, F = mesh_cad(path, n_triangles).mesh
        counts = {}
    elif suffix in MESH_SUFFIXES:
        from .io import read_own_ply

        own = read_own_ply(path) if suffix == ".ply" else None
        if own is not None:  # the workflow's own PLY: read without importing trimesh
            V, F, counts = *own, {"polygons_triangulated": 0, "short_faces_dropped": 0}
        else:
            V, F, counts = _read_trimesh(path)
    else:
        raise MeshError(name, f"unsupported file type {suffix!r} "
                              f"(expected one of {', '.join(MESH_SUFFIXES + CAD_SUFFIXES)})")
    V, F, report, topo = validated_topology(V, F, name, repair=repair)
    report.update(counts)  # the file's polygons, which reach validate as triangles already
    return (V, F, report, topo) if topology else (V, F, report)


def _read_trimesh(path: Path):
    """Read an OBJ/PLY/STL/OFF file with trimesh.

    trimesh fans polygons into triangles and drops faces of fewer than three vertices without a
    word, and returns an empty scene for a file it cannot parse; here both are counted or named.

    Returns
    -------
    V : (n, 3) float64
    F : (m, 3) int64
    counts : dict ``polygons_triangulated`` (faces of more than 3 vertices, fanned),
        ``short_faces_dropped`` (faces of 1 or 2 vertices)

    Raises
    ------
    MeshError
        unreadable or truncated file, or a file without any triangle.
    """
    import trimesh

    name, fmt = str(path), path.suffix[1:].upper()
    try:
        loaded = trimesh.load(path, process=False, maintain_order=True)
        if isinstance(loaded, trimesh.Scene) and loaded.geometry:
            loaded = loaded.to_mesh()
        sizes = _face_sizes(path)
    except Exception as exc:  # trimesh raises many types for garbage input
        raise MeshError(name, f"unreadable {fmt} file ({type(exc).__name__}: {exc})") from None
    V = np.asarray(getattr(loaded, "vertices", np.empty((0, 3))), dtype=np.float64)
    F = np.asarray(getattr(loaded, "faces", np.empty((0, 3))), dtype=np.int64)
    counts = {"polygons_triangulated": int((sizes > 3).sum()), "short_faces_dropped": int((sizes < 3).sum())}
    if V.size == 0 and F.size == 0:
        if path.suffix.lower() == ".stl":
            raise MeshError(name, _stl_defect(path.read_bytes()))
        raise MeshError(name, f"unreadable {fmt} file: "
                              + (f"{len(sizes)} faces but no vertices" if len(sizes) else "no vertices or faces found"))
    if F.size == 0 and counts["short_faces_dropped"]:
        raise MeshError(name, f"{len(V)} vertices but no triangles ({counts['short_faces_dropped']} faces "
                              f"of fewer than 3 vertices)")
    return V, F, counts


def _face_sizes(path: Path) -> np.ndarray:
    """(k,) int64 number of vertices of each face as the file writes it (empty for STL: all
    triangles). Only for counting what trimesh's readers triangulate or drop."""
    suffix = path.suffix.lower()
    if suffix == ".obj":
        # face lines "f v1 v2/vt2 v3//vn3 ...", a trailing comment aside
        lines = re.findall(rb"(?m)^[ \t]*f[ \t]+([^\r\n#]*)", path.read_bytes())
        return np.array([len(x.split()) for x in lines], dtype=np.int64)
    if suffix == ".off":
        # as trimesh.exchange.off: comment-free lines after the (C)OFF keyword; counts, vertices, faces
        from trimesh.util import comment_strip, decode_text

        raw = re.split("(?:C?OFF)", comment_strip(decode_text(path.read_bytes())).strip(), maxsplit=1)[-1]
        lines = [ln.split() for ln in raw.splitlines() if ln.strip()]
        nv, nf = int(lines[0][0]), int(lines[0][1])
        return np.array([int(ln[0]) for ln in lines[1 + nv:1 + nv + nf]], dtype=np.int64)
    if suffix == ".ply":
        # the face element's list lengths, from trimesh's own PLY parser (ASCII and binary)
        from trimesh.exchange import ply

        with open(path, "rb") as fh:
            elements, is_ascii, _ = ply._parse_header(fh)
            (ply._ply_ascii if is_ascii else ply._ply_binary)(elements, fh)
        data = elements.get("face", {}).get("data")
        if data is None or len(data) == 0:
            return np.empty(0, dtype=np.int64)
        keys = data.dtype.names if isinstance(data, np.ndarray) else list(data)
        key = next((k for k in ("vertex_indices", "vertex_index") if k in keys), keys[0])
        if isinstance(data, np.ndarray):  # binary, one list size: structured (count, indices)
            return np.asarray(data[key]["f0"], dtype=np.int64)
        lists = data[key]
        if lists.dtype == object:  # ragged: several polygon sizes
            return np.array([len(x) for x in lists], dtype=np.int64)
        return np.full(len(lists), lists.shape[1] if lists.ndim == 2 else 1, dtype=np.int64)
    return np.empty(0, dtype=np.int64)


# one binary STL triangle record: normal, three vertices, attribute (50 bytes)
_STL_RECORD = np.dtype([("normal", "<f4", 3), ("vertices", "<f4", (3, 3)), ("attribute", "<u2")])


def _stl_defect(data: bytes) -> str:
    """Why trimesh read no triangle from an STL file: the defect for the message.

    A binary STL whose length falls short of its header's triangle count is called truncated when
    its complete records look like STL data (finite coordinates, unit or zero normals) or, cut
    inside the first record, when the count is plausible; else the file is not STL at all."""
    head = data.lstrip()[:5].lower()
    if head == b"solid" and b"\0" not in data[:1024]:
        if b"endsolid" not in data.lower():
            return "truncated ASCII STL (no 'endsolid' line)"
        return "unreadable ASCII STL: no complete 'facet ... vertex x y z ... endfacet' found"
    n = len(data)
    if n < 84:
        return f"truncated binary STL: {n} bytes, shorter than the 84-byte header"
    count = int(np.frombuffer(data, "<u4", 1, 80)[0])
    expected = 84 + _STL_RECORD.itemsize * count
    if count == 0:
        return "binary STL without triangles (its header declares 0)"
    rec = np.frombuffer(data, _STL_RECORD, min(count, (n - 84) // _STL_RECORD.itemsize), 84)
    with np.errstate(over="ignore", invalid="ignore"):
        plausible = bool(
            np.isfinite(rec["vertices"]).all() and (np.abs(rec["vertices"]) < 1e20).all()
            and (np.linalg.norm(rec["normal"], axis=1) <= 1.01).all()) if len(rec) else count < 2**24
    sizes = f"header declares {count} triangles ({expected} bytes), file has {n} bytes"
    if n < expected and plausible:
        return f"truncated binary STL: {sizes}"
    return f"unreadable STL file: not ASCII STL, and as binary STL its {sizes}"


# --------------------------------------------------------------------------------------------
# validation and repair


def validate(V, F, name="<mesh>", *, repair: bool = True, split_nonmanifold: bool = False):
    """Check a mesh and repair the harmless defects (:func:`validated_topology` without the
    topology it builds).

    Fatal (raise :class:`MeshError` naming ``name`` and the defect): no vertices or no faces, faces
    of fewer than 3 vertices, non-finite coordinates, indices out of range, non-manifold edges (an
    edge shared by more than two faces).

    Always done and counted: polygons (``F`` of shape ``(m, k > 3)``) fanned into triangles
    (``polygons_triangulated``).

    Repaired and counted (when ``repair``): duplicate vertices (exactly equal coordinates) merged
    (unless merging would glue touching parts along non-manifold edges: then they are kept apart
    and counted as ``coincident_vertices_kept``),
    faces with a repeated index or zero area dropped, duplicate faces (same vertex set) dropped,
    unreferenced vertices removed, faces re-wound consistently and outward on
    closed components (the dihedral sign convention needs it; gmsh meshes some OCC faces, e.g.
    lofts, against the solid's orientation). Open boundaries and several components are allowed
    and reported.

    Non-manifold vertices (bowties: two or more fans of faces meeting only at the vertex, e.g. a
    gmsh pinch point where two B-rep surfaces touch) are counted as ``non_manifold_vertices`` and
    kept unless ``split_nonmanifold``: then each extra fan gets its own copy of the vertex
    (``split_vertices``). Not by default because the copies share one position, so the
    coordinate-based remapping of CAD ground truth (and re-validating a written mesh, which
    merges them again) cannot tell them apart.

    Parameters
    ----------
    V : (n, 3) array_like of float
    F : (m, 3) or (m, k) array_like of int, triangles or polygons of ``k`` vertices
    name : str, used in messages (normally the file path)
    repair : repair the harmless defects (else only check and count)
    split_nonmanifold : with ``repair``, split non-manifold vertices, one vertex per fan

    Returns
    -------
    V : (n', 3) float64
    F : (m', 3) int64
    report : dict with the repair counts (``polygons_triangulated``, ``short_faces_dropped`` [0
        here; files only]) and ``n_boundary_loops``, ``n_components``,
        ``watertight``, ``winding_consistent``, ``outward`` (closed, consistently wound and
        every component of positive volume: its faces face out).
    """
    return validated_topology(V, F, name, repair=repair, split_nonmanifold=split_nonmanifold)[:3]


def validated_topology(V, F, name="<mesh>", *, repair: bool = True, split_nonmanifold: bool = False):
    """:func:`validate`, and the :class:`Topology` of the mesh it returns (its adjacency
    already built by the checks; building it again cost ~2.4 s at 1M faces).

    Returns
    -------
    V, F, report : as :func:`validate`
    topo : Topology of exactly these ``V`` and ``F``
    """
    try:
        V = np.asarray(V, dtype=np.float64)
        F = np.asarray(F)
    except (TypeError, ValueError) as exc:
        raise MeshError(name, f"arrays are not numeric ({exc})") from None
    if V.ndim != 2 or V.shape[1] != 3:
        if V.size == 0:
            V = np.empty((0, 3))
        else:
            raise MeshError(name, f"vertices must have shape (n, 3), got {V.shape}")
    if len(V) == 0 or F.size == 0:
        raise MeshError(name, "empty mesh (no vertices or faces)" if len(V) == F.size == 0 else
                        f"{len(V)} vertices but no faces" if len(V) else f"{len(F)} faces but no vertices")
    if F.ndim != 2 or F.shape[1] < 3:
        raise MeshError(name, f"faces must be triangles (m, 3) or polygons (m, k > 3), got shape {F.shape}")
    if not np.issubdtype(F.dtype, np.integer):
        if not np.all(np.isfinite(F)) or np.any(F != np.round(F)):
            raise MeshError(name, "face indices are not integers")
    F = F.astype(np.int64)
    bad = ~np.isfinite(V).all(axis=1)
    if bad.any():
        raise MeshError(name, f"{int(bad.sum())} vertices have non-finite (NaN/inf) coordinates, "
                              f"first at index {int(np.flatnonzero(bad)[0])}")
    out = (F < 0) | (F >= len(V))
    if out.any():
        i = int(np.flatnonzero(out.any(axis=1))[0])
        raise MeshError(name, f"{int(out.any(axis=1).sum())} faces index vertices out of range "
                              f"[0, {len(V)}), first face {i}: {F[i].tolist()}")
    n_faces_in = n_polygons = len(F)
    if F.shape[1] > 3:
        # polygons: fanned into triangles, as trimesh's readers do with polygons in files
        from trimesh.geometry import triangulate_quads

        F = triangulate_quads(F).reshape(-1, 3)
    else:
        n_polygons = 0
    report = {"n_vertices_in": int(len(V)), "n_faces_in": int(n_faces_in),
              "polygons_triangulated": int(n_polygons),
              "short_faces_dropped": 0, "merged_vertices": 0, "degenerate_faces": 0, "duplicate_faces": 0,
              "unreferenced_vertices": 0, "coincident_vertices_kept": 0, "non_manifold_vertices": 0,
              "split_vertices": 0, "flipped_faces": 0}
    if repair:
        V0, F0 = V, F
        V, F, report = _repair(V0, F0, dict(report))
        if len(F) == 0:
            # not "empty": the file has faces, and a few far-off vertices (a corrupted
            # coordinate) make every other face degenerate at the bounding box's scale
            extent = float(np.ptp(V0, axis=0).max()) if len(V0) else 0.0
            raise MeshError(name, f"all {len(F0)} faces are degenerate (zero area, or collapsed at the "
                                  f"scale of the bounding box, largest extent {extent:.3g}: vertices far "
                                  f"from the others?)")
        if report["merged_vertices"] and (Topology(V, F).edge_face_count > 2).any():
            # Coincident vertices of separate parts that touch (a CAD assembly, say): merging them
            # would glue the parts along non-manifold edges, so keep them apart if that is manifold.
            V1, F1, rep1 = _repair(V0, F0, dict(report, merged_vertices=0), merge=False)
            if not (Topology(V1, F1).edge_face_count > 2).any():
                rep1["coincident_vertices_kept"] = report["merged_vertices"]
                V, F, report = V1, F1, rep1
    topo = Topology(V, F)
    counts = topo.edge_face_count
    if (counts > 2).any():
        k = int(np.flatnonzero(counts > 2)[0])
        a, b = topo.edges[k]
        raise MeshError(name, f"{int((counts > 2).sum())} non-manifold edges (shared by more than two "
                              f"faces), first between vertices {a} and {b} ({int(counts[k])} faces)")
    report["non_manifold_vertices"] = int(len(topo.non_manifold_vertices))
    if repair and split_nonmanifold and report["non_manifold_vertices"]:
        # a bowtie: one vertex per fan makes it manifold without moving or dropping anything
        V, F = _split_fans(topo)
        report["split_vertices"] = int(len(V) - len(topo.V))
        topo = Topology(V, F)
    volumes = None
    if repair:
        F, report["flipped_faces"], volumes = _orient(topo)
        if report["flipped_faces"]:
            topo = Topology(V, F)
    report.update(n_vertices=int(len(V)), n_faces=int(len(F)),
                  n_boundary_edges=int((counts == 1).sum()),
                  n_boundary_loops=len(topo.boundary_loops),
                  n_components=int(topo.face_components.max() + 1),
                  watertight=bool((counts == 2).all()),
                  winding_consistent=topo.winding_consistent)
    # what a picture may cull (swfg.render.render_mesh(closed=...)): every face turned away from
    # the viewer is hidden behind others; true after the repair of any closed orientable mesh
    closed = report["watertight"] and report["winding_consistent"]
    if closed and volumes is None:  # without the repair, which has them: 0.13 s at 1M faces
        volumes = component_volumes(V, F, topo.face_components)
    report["outward"] = bool(closed and (volumes > 0).all())
    for cache in ("corner_fans", "non_manifold_vertices"):  # only the checks need them
        topo.__dict__.pop(cache, None)
    return V, F, report, topo


def _repair(V, F, report, merge=True):
    # exact duplicate vertices: merge (STL soups, CAD faces meshed separately)
    if merge:
        uv, first, inv = graph.unique_rows(V)
    if merge and len(uv) < len(V):
        # keep first-occurrence order so repaired meshes stay close to the input numbering
        order = np.argsort(first)
        rank = np.empty_like(order)
        rank[order] = np.arange(len(order))
        report["merged_vertices"] = int(len(V) - len(uv))
        V, F = uv[order], rank[inv][F]
    # repeated index or zero area
    e1, e2 = V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]]
    area2 = np.linalg.norm(np.cross(e1, e2), axis=1)
    scale = float(np.ptp(V, axis=0).max()) or 1.0
    with np.errstate(over="ignore", invalid="ignore"):  # astronomically large coordinates
        tiny = (area2 / scale) / scale <= 1e-14
    degenerate = (F[:, 0] == F[:, 1]) | (F[:, 1] == F[:, 2]) | (F[:, 0] == F[:, 2]) | tiny
    report["degenerate_faces"] = int(degenerate.sum())
    F = F[~degenerate]
    # duplicate faces: same vertex set, whatever the winding; one key per sorted row where it
    # fits in int64 (np.unique(axis=0) sorted the rows in 2.3 s at 1M faces, the keys in 0.2 s)
    S = np.sort(F, axis=1)
    n = len(V)
    if n < 2**21:
        _, first = np.unique((S[:, 0] * n + S[:, 1]) * n + S[:, 2], return_index=True)
    else:
        first = graph.unique_rows(S)[1]
    report["duplicate_faces"] = int(len(F) - len(first))
    F = F[np.sort(first)]
    # unreferenced vertices
    used = np.zeros(len(V), dtype=bool)
    used[F.ravel()] = True
    if not used.all():
        remap = np.cumsum(used) - 1
        report["unreferenced_vertices"] = int((~used).sum())
        V, F = V[used], remap[F]
    return V, F, report


def _split_fans(topo: "Topology"):
    """Give each fan of a non-manifold vertex its own copy of the vertex.

    The fan holding a vertex's first corner keeps its id; the other fans get new vertices
    appended in fan order, at the same position.

    Returns
    -------
    V : (n + k, 3) float64, F : (m, 3) int64 — k = number of extra fans
    """
    n, fan = len(topo.V), topo.corner_fans
    corners = np.arange(fan.size)
    first = np.full(fan.max() + 1, fan.size)
    np.minimum.at(first, fan, corners)  # first corner of each fan
    vert = topo.F.ravel()[first]  # the vertex of each fan
    vfirst = np.full(n, fan.size)
    np.minimum.at(vfirst, topo.F.ravel(), corners)
    extra = first != vfirst[vert]
    new_id = np.where(extra, n + np.cumsum(extra) - 1, vert)
    return np.vstack([topo.V, topo.V[vert[extra]]]), new_id[fan].reshape(-1, 3)


def component_volumes(V, F, components) -> np.ndarray:
    """Signed volume of each component (divergence theorem): positive where a closed component is
    wound outward.

    Parameters
    ----------
    V : (n, 3) float, F : (m, 3) int
    components : (m,) int component of each face, 0..k-1

    Returns
    -------
    (k,) float64
    """
    a, b, c = (V[F[:, i]] for i in range(3))
    return np.bincount(components, weights=np.einsum("ij,ij->i", a, np.cross(b, c)) / 6.0)


def _orient(topo: "Topology"):
    """Faces wound consistently per component and outward where the component is closed.

    Returns the faces, how many were flipped and each component's signed volume with them
    (:func:`component_volumes`)."""
    F = topo.F
    if not topo.winding_consistent:
        import trimesh

        tm = trimesh.Trimesh(topo.V, F, process=False, validate=False)
        trimesh.repair.fix_winding(tm)
        F = np.asarray(tm.faces, dtype=np.int64)
    # flip the closed components that point inward
    comp = topo.face_components
    vol = component_volumes(topo.V, F, comp)
    open_edges = topo.edge_face_count == 1
    open_comp = np.zeros(len(vol), dtype=bool)
    open_comp[comp[topo.edge_faces[open_edges, 0]]] = True
    inward = (vol < 0) & ~open_comp
    if inward.any():
        F = np.where(inward[comp][:, None], F[:, ::-1], F)
    flipped = int((F != topo.F).any(axis=1).sum())
    return (F if flipped else topo.F), flipped, np.where(inward, -vol, vol)


# --------------------------------------------------------------------------------------------
# normalisation


def normalize(V):
    """Centre the bounding box at the origin and scale its diagonal to 1.

    Parameters
    ----------
    V : (n, 3) float

    Returns
    -------
    Vn : (n, 3) float64, ``Vn = (V - c) * s``
    T : (4, 4) float64 homogeneous transform with ``[Vn, 1] = T @ [V, 1]``
    """
    V = np.asarray(V, dtype=np.float64)
    lo, hi = V.min(axis=0), V.max(axis=0)
    c = 0.5 * (lo + hi)
    d = float(np.linalg.norm(hi - lo))
    s = 1.0 / d if d > 0 else 1.0
    T = np.eye(4)
    T[:3, :3] *= s
    T[:3, 3] = -c * s
    return (V - c) * s, T


def mesh_sha256(V, F) -> str:
    """Content hash of a mesh (vertex coordinates and faces), to tie outputs to their input."""
    h = hashlib.sha256()
    h.update(np.ascontiguousarray(V, dtype="<f8").tobytes())
    h.update(np.ascontiguousarray(F, dtype="<i8").tobytes())
    return h.hexdigest()


# --------------------------------------------------------------------------------------------
# cached topology


def _unitize(X):
    """``(unit rows, valid)`` as ``trimesh.util.unitize``: rows of norm ≤ 1e-13 are left as they
    are (scaled by their norm) and flagged invalid."""
    norm = np.sqrt(np.dot(X * X, [1.0] * X.shape[1]))
    valid = norm > float(np.finfo(np.float64).resolution * 100)
    norm[valid] **= -1
    return X * norm.reshape((-1, 1)), valid


class Topology:
    """Lazily computed, cached topology and geometry of a triangle mesh.

    Face normals and areas and vertex normals follow trimesh's formulas; edges are numbered here in sorted order (trimesh's ``edges_unique`` is in first-seen order) so that
    vertex pairs map to edge ids by binary search. Every property is
    computed once on first access.

    Parameters
    ----------
    V : (n, 3) float
    F : (m, 3) int, validated (see :func:`validate`)
    """

    def __init__(self, V, F):
        self.V = np.asarray(V, dtype=np.float64)
        self.F = np.asarray(F, dtype=np.int64)

    # --- geometry: trimesh's formulas and operation order (bit-identical, tested), in numpy so
    # that an extraction does not import trimesh (+ networkx, ~55 MB resident)
    @cached_property
    def _face_cross(self) -> np.ndarray:
        """(m, 3) cross product of each face's edges v1 - v0 and v2 - v1 (trimesh.triangles.cross)."""
        T = self.V[self.F]
        e = T[:, 1:, :] - T[:, :2, :]
        return np.cross(e[:, 0], e[:, 1])

    @cached_property
    def face_normals(self) -> np.ndarray:
        """(m, 3) unit face normals (right-hand rule on the face's winding); zero for a degenerate face."""
        unit, valid = _unitize(self._face_cross)
        unit[~valid] = 0.0
        return unit

    @cached_property
    def face_areas(self) -> np.ndarray:
        """(m,) face areas."""
        return np.sqrt((self._face_cross ** 2).sum(axis=1)) / 2.0

    @cached_property
    def face_centroids(self) -> np.ndarray:
        """(m, 3) face centroids."""
        V, F = self.V, self.F  # the three corners summed, then /3: V[F].mean's bits, at 1/3 its time
        return (V[F[:, 0]] + V[F[:, 1]] + V[F[:, 2]]) / 3.0

    @cached_property
    def vertex_normals(self) -> np.ndarray:
        """(n, 3) unit vertex normals, face normals weighted by incident angle
        (``trimesh.geometry.weighted_vertex_normals``); zero at vertices without faces."""
        F, N = self.F, self.face_normals
        T = self.V[F]
        u, v, w = (_unitize(T[:, j] - T[:, i])[0] for i, j in ((0, 1), (0, 2), (1, 2)))
        angles = np.zeros((len(F), 3))
        angles[:, 0] = np.arccos(np.clip(np.dot(u * v, [1.0] * 3), -1, 1))
        angles[:, 1] = np.arccos(np.clip(np.dot(-u * w, [1.0] * 3), -1, 1))
        angles[:, 2] = np.pi - angles[:, 0] - angles[:, 1]
        angles[(angles < 1e-8).any(axis=1), :] = 0.0  # a degenerate face (trimesh's tol.merge)
        ok = np.dot(N * N, [1.0] * 3) > 0.5  # faces with a valid normal
        if not ok.all():
            F, N, angles = F[ok], N[ok], angles[ok]
        if not angles.all():
            # thin faces: equal weights at vertices that would otherwise get none
            weight = np.bincount(F.ravel(), weights=angles.ravel(), minlength=len(self.V))
            angles = np.where(weight[F] > 0.0, angles, 1.0)
        import scipy.sparse as sp

        col = np.tile(np.arange(len(F)).reshape((-1, 1)), (1, 3)).reshape(-1)
        A = sp.coo_matrix((angles.ravel(), (F.reshape(-1), col)), shape=(len(self.V), len(F)))
        return _unitize(A.dot(N))[0]

    # --- edges
    @cached_property
    def _edges_and_inverse(self):
        he = np.sort(self.F[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1)
        keys, inv = graph.unique_keys(he[:, 0] * len(self.V) + he[:, 1], return_inverse=True)
        n = len(self.V)
        return np.stack([keys // n, keys % n], axis=1), keys, inv.reshape(-1, 3)

    @cached_property
    def edges(self) -> np.ndarray:
        """(e, 2) unique undirected edges, ``a < b``, sorted lexicographically."""
        return self._edges_and_inverse[0]

    @cached_property
    def face_edges(self) -> np.ndarray:
        """(m, 3) edge id of each face's edges (v0v1, v1v2, v2v0)."""
        return self._edges_and_inverse[2]

    @cached_property
    def edge_face_count(self) -> np.ndarray:
        """(e,) number of faces on each edge (1 = boundary, 2 = interior, > 2 = non-manifold)."""
        return np.bincount(self.face_edges.ravel(), minlength=len(self.edges))

    @cached_property
    def edge_halfedges(self) -> np.ndarray:
        """(e, 2) the half-edges on each edge, ``-1`` in column 1 for boundary edges; half-edge
        ``3 f + j`` is edge ``j`` of face ``f``, from ``F[f, j]`` to ``F[f, (j + 1) % 3]``.

        Only meaningful for manifold meshes (at most two faces per edge).
        """
        order = np.argsort(self.face_edges.ravel(), kind="stable")
        start = np.r_[0, np.cumsum(self.edge_face_count)[:-1]]
        out = np.full((len(self.edges), 2), -1, dtype=np.int64)
        out[:, 0] = order[start]
        two = self.edge_face_count >= 2
        out[two, 1] = order[start[two] + 1]
        return out

    @cached_property
    def edge_faces(self) -> np.ndarray:
        """(e, 2) the faces on each edge, ``-1`` in column 1 for boundary edges.

        Only meaningful for manifold meshes (at most two faces per edge).
        """
        he = self.edge_halfedges
        return np.where(he >= 0, he // 3, -1)

    @cached_property
    def edge_lengths(self) -> np.ndarray:
        """(e,) edge lengths."""
        return np.linalg.norm(self.V[self.edges[:, 1]] - self.V[self.edges[:, 0]], axis=1)

    def edge_ids(self, pairs) -> np.ndarray:
        """Edge id of each vertex pair (either order), ``-1`` where the pair is not a mesh edge.

        Parameters
        ----------
        pairs : (k, 2) int

        Returns
        -------
        (k,) int64
        """
        p = np.sort(np.asarray(pairs, dtype=np.int64).reshape(-1, 2), axis=1)
        keys = p[:, 0] * len(self.V) + p[:, 1]
        idx = np.searchsorted(self._edges_and_inverse[1], keys)
        idx = np.minimum(idx, len(self._edges_and_inverse[1]) - 1)
        return np.where(self._edges_and_inverse[1][idx] == keys, idx, -1)

    @cached_property
    def dihedral(self) -> np.ndarray:
        """(e,) signed dihedral angle per edge, radians: the angle between the two face normals,
        positive on convex edges, negative on concave ones, 0 on boundary edges.

        Assumes consistent winding (as from :func:`validate` on an oriented mesh).
        """
        ef = self.edge_faces
        interior = ef[:, 1] >= 0
        n0 = self.face_normals[ef[:, 0]]
        n1 = self.face_normals[np.where(interior, ef[:, 1], ef[:, 0])]
        ang = np.arccos(np.clip(np.einsum("ij,ij->i", n0, n1), -1.0, 1.0))
        # convex iff the far vertex of face 1 lies below the plane of face 0
        f1 = self.F[np.where(interior, ef[:, 1], ef[:, 0])]
        a = self.edges[:, 0]
        far = f1[np.arange(len(f1)), np.argmax((f1 != a[:, None]) & (f1 != self.edges[:, 1][:, None]), axis=1)]
        side = np.einsum("ij,ij->i", n0, self.V[far] - self.V[a])
        return np.where(interior, np.where(side <= 0, ang, -ang), 0.0)

    # --- adjacency
    @cached_property
    def face_adjacency(self) -> np.ndarray:
        """(k, 2) pairs of faces sharing an edge (one row per interior edge)."""
        ef = self.edge_faces
        return ef[ef[:, 1] >= 0]

    @cached_property
    def face_neighbors(self) -> np.ndarray:
        """(m, 3) the face across each of a face's three edges, ``-1`` across boundary edges."""
        ef = self.edge_faces[self.face_edges]  # (m, 3, 2)
        me = np.arange(len(self.F))[:, None]
        return np.where(ef[..., 0] == me, ef[..., 1], ef[..., 0])

    @cached_property
    def vertex_adjacency(self) -> sp.csr_matrix:
        """(n, n) symmetric CSR adjacency of the edge graph (sorted indices)."""
        import scipy.sparse as sp

        e, n = self.edges, len(self.V)
        A = sp.csr_matrix((np.ones(2 * len(e), dtype=np.int8), (np.r_[e[:, 0], e[:, 1]], np.r_[e[:, 1], e[:, 0]])),
                          shape=(n, n))
        A.sort_indices()
        return A

    def one_ring(self, v: int) -> np.ndarray:
        """Neighbours of vertex ``v`` (sorted ids)."""
        A = self.vertex_adjacency
        return A.indices[A.indptr[v]:A.indptr[v + 1]]

    def k_ring(self, k: int) -> sp.csr_matrix:
        """(n, n) boolean CSR: row ``v`` holds the vertices within ``k`` edges of ``v``, ``v`` itself
        excluded. Cached per ``k``."""
        cache = self.__dict__.setdefault("_k_rings", {})
        if k not in cache:
            A = self.vertex_adjacency.astype(bool)
            R = A.copy()
            for _ in range(k - 1):
                R = (R + R @ A).astype(bool)
            R.setdiag(False)
            R.eliminate_zeros()
            R.sort_indices()
            cache[k] = R.tocsr()
        return cache[k]

    @cached_property
    def vertex_faces(self) -> sp.csr_matrix:
        """(n, m) boolean CSR incidence: row ``v`` lists the faces around ``v``."""
        import scipy.sparse as sp

        m = len(self.F)
        return sp.csr_matrix((np.ones(3 * m, dtype=bool), (self.F.ravel(), np.repeat(np.arange(m), 3))),
                             shape=(len(self.V), m))

    @cached_property
    def corner_fans(self) -> np.ndarray:
        """(m * 3,) fan label of each face corner (corner ``3 f + i`` is vertex ``F[f, i]`` in face
        ``f``): corners of one vertex whose faces are joined across that vertex's edges share a
        label. Manifold edges assumed (as from :func:`validate`)."""
        m = len(self.F)
        h0, h1 = self.edge_halfedges[self.edge_face_count == 2].T
        # a half-edge's corners: its start 3 f + j and its end (the next corner of the face);
        # across an edge, a start meets the other side's end, or its start where the two faces
        # run the edge the same way (an unoriented mesh)
        end0, end1 = h0 + 1 - 3 * (h0 % 3 == 2), h1 + 1 - 3 * (h1 % 3 == 2)
        same = self.F.ravel()[h0] == self.F.ravel()[h1]
        a = np.r_[h0, end0]
        b = np.r_[np.where(same, h1, end1), np.where(same, end1, h1)]
        return graph.connected_components(3 * m, a, b)[1]

    @cached_property
    def non_manifold_vertices(self) -> np.ndarray:
        """(k,) sorted ids of vertices with more than one fan of faces (a bowtie: the faces
        around the vertex are not joined by its edges into one fan)."""
        fan = self.corner_fans
        vert = np.zeros(fan.max() + 1, dtype=np.int64)
        vert[fan] = self.F.ravel()
        return np.flatnonzero(np.bincount(vert, minlength=len(self.V)) > 1)

    # --- global structure
    @cached_property
    def face_components(self) -> np.ndarray:
        """(m,) connected-component label of each face (faces joined across shared edges)."""
        fa = self.face_adjacency
        return graph.connected_components(len(self.F), fa[:, 0], fa[:, 1])[1]

    @cached_property
    def boundary_edges(self) -> np.ndarray:
        """(b,) ids of edges with a single face."""
        return np.flatnonzero(self.edge_face_count == 1)

    @cached_property
    def boundary_loops(self) -> list[np.ndarray]:
        """Boundary curves as vertex chains (closed loops repeat their first vertex)."""
        return [c for c, _ in graph.chains(self.edges[self.boundary_edges])]

    @cached_property
    def winding_consistent(self) -> bool:
        """True when every interior edge is traversed in opposite directions by its two faces."""
        he = self.F[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2)
        forward = he[:, 0] < he[:, 1]
        fe = self.face_edges.ravel()
        interior = self.edge_face_count[fe] == 2
        s = np.bincount(fe[interior], weights=np.where(forward[interior], 1, -1), minlength=len(self.edges))
        return bool(np.all(s[self.edge_face_count == 2] == 0))

    @cached_property
    def diagonal(self) -> float:
        """Bounding-box diagonal length."""
        return float(np.linalg.norm(np.ptp(self.V, axis=0)))

    #: the cached properties that depend on the faces alone (kept by :meth:`moved`)
    CONNECTIVITY = ("_edges_and_inverse", "edges", "face_edges", "edge_face_count", "edge_halfedges", "edge_faces",
                    "face_adjacency", "face_neighbors", "vertex_adjacency", "_k_rings", "vertex_faces",
                    "face_components", "boundary_edges", "boundary_loops", "winding_consistent")

    def moved(self, V) -> "Topology":
        """The Topology of the same faces on the vertex positions ``V`` (same count; e.g. the
        mesh normalised after its validation): the connectivity computed so far is kept (~2 s
        at 1M faces), every geometric property is computed anew."""
        V = np.asarray(V, dtype=np.float64)
        if V.shape != self.V.shape:
            raise ValueError(f"moved: V must have shape {self.V.shape}, got {V.shape}")
        t = Topology(V, self.F)
        t.__dict__.update({k: v for k, v in self.__dict__.items() if k in self.CONNECTIVITY})
        return t

    def build_all(self) -> "Topology":
        """Compute every cached property now (benchmarks, or before forking workers)."""
        for name in ("face_normals", "face_areas", "face_centroids", "vertex_normals", "edges", "face_edges",
                     "edge_face_count", "edge_faces", "edge_lengths", "dihedral", "face_adjacency",
                     "face_neighbors", "vertex_adjacency", "vertex_faces", "face_components",
                     "boundary_loops", "winding_consistent"):
            getattr(self, name)
        self.k_ring(2)
        return self
