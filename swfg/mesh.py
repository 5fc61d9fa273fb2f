"""Mesh kernel: loading, validation, normalisation and cached topology.

Meshes are ``(V, F)``: ``V`` float64 ``(n, 3)``, ``F`` int64 ``(m, 3)``. Everything that enters the
pipeline goes through :func:`load_mesh` (or :func:`validate`) and :func:`normalize`; every stage
then asks one :class:`Topology` for adjacency instead of recomputing it.
"""
from __future__ import annotations

import hashlib
import os
from functools import cached_property
from pathlib import Path

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from . import graph

MESH_SUFFIXES = (".obj", ".ply", ".stl", ".off")
CAD_SUFFIXES = (".step", ".stp", ".brep", ".brp", ".iges", ".igs")


class MeshError(ValueError):
    """Bad input mesh; the message names the file and the defect."""

    def __init__(self, name, defect: str):
        self.name, self.defect = str(name), defect
        super().__init__(f"{name}: {defect}")


# --------------------------------------------------------------------------------------------
# loading


def load_mesh(path: str | os.PathLike, n_triangles: int = 50_000, *, repair: bool = True):
    """Read a triangle mesh or mesh a CAD file, then :func:`validate` it.

    OBJ/PLY/STL/OFF are read with trimesh (polygons are triangulated); STEP/STP/BREP/IGES are
    meshed by gmsh's OpenCASCADE kernel to about ``n_triangles`` triangles (see
    :func:`swfg.cad.mesh_cad`).

    Parameters
    ----------
    path : path to the file
    n_triangles : target triangle count for CAD files (ignored for meshes)
    repair : passed to :func:`validate`

    Returns
    -------
    V : (n, 3) float64
    F : (m, 3) int64
    report : dict from :func:`validate`

    Raises
    ------
    MeshError
        unreadable, empty or malformed file, or any fatal defect found by :func:`validate`.
    """
    path = Path(path)
    name = str(path)
    if not path.is_file():
        raise MeshError(name, "no such file")
    suffix = path.suffix.lower()
    if suffix in CAD_SUFFIXES:
        from .cad import mesh_cad

        V, F = mesh_cad(path, n_triangles).mesh
    elif suffix in MESH_SUFFIXES:
        V, F = _read_trimesh(path)
    else:
        raise MeshError(name, f"unsupported file type {suffix!r} "
                              f"(expected one of {', '.join(MESH_SUFFIXES + CAD_SUFFIXES)})")
    return validate(V, F, name, repair=repair)


def _read_trimesh(path: Path):
    import trimesh

    name = str(path)
    if path.stat().st_size == 0:
        raise MeshError(name, "empty file")
    try:
        loaded = trimesh.load(path, force="mesh", process=False, maintain_order=True)
    except Exception as exc:  # trimesh raises many types for garbage input
        raise MeshError(name, f"unreadable mesh file ({type(exc).__name__}: {exc})") from None
    V = np.asarray(getattr(loaded, "vertices", np.empty((0, 3))), dtype=np.float64)
    F = np.asarray(getattr(loaded, "faces", np.empty((0, 3))), dtype=np.int64)
    return V, F


# --------------------------------------------------------------------------------------------
# validation and repair


def validate(V, F, name="<mesh>", *, repair: bool = True):
    """Check a mesh and repair the harmless defects.

    Fatal (raise :class:`MeshError` naming ``name`` and the defect): no vertices or faces, faces not
    of shape ``(m, 3)``, non-finite coordinates, indices out of range, non-manifold edges (an edge
    shared by more than two faces).

    Repaired and counted (when ``repair``): duplicate vertices (exactly equal coordinates) merged
    (unless merging would glue touching parts along non-manifold edges: then they are kept apart
    and counted as ``coincident_vertices_kept``),
    faces with a repeated index or zero area dropped, duplicate faces (same vertex set) dropped,
    unreferenced vertices removed, faces re-wound consistently and outward on closed components
    (the dihedral sign convention needs it; gmsh meshes some OCC faces, e.g. lofts, against the
    solid's orientation). Open boundaries and several components are allowed and reported.

    Parameters
    ----------
    V : (n, 3) array_like of float
    F : (m, 3) array_like of int
    name : str, used in messages (normally the file path)

    Returns
    -------
    V : (n', 3) float64
    F : (m', 3) int64
    report : dict with the repair counts and ``n_boundary_loops``, ``n_components``,
        ``watertight``, ``winding_consistent``.
    """
    try:
        V = np.asarray(V, dtype=np.float64)
        F = np.asarray(F)
    except (TypeError, ValueError) as exc:
        raise MeshError(name, f"arrays are not numeric ({exc})") from None
    if V.ndim != 2 or V.shape[1] != 3:
        if V.size == 0:
            raise MeshError(name, "empty mesh (no vertices)")
        raise MeshError(name, f"vertices must have shape (n, 3), got {V.shape}")
    if F.size == 0:
        raise MeshError(name, "empty mesh (no faces)" if len(V) else "empty mesh (no vertices)")
    if F.ndim != 2 or F.shape[1] != 3:
        raise MeshError(name, f"faces must be triangles of shape (m, 3), got {F.shape}")
    if not np.issubdtype(F.dtype, np.integer):
        if not np.all(np.isfinite(F)) or np.any(F != np.round(F)):
            raise MeshError(name, "face indices are not integers")
    F = F.astype(np.int64)
    if len(V) == 0:
        raise MeshError(name, "empty mesh (no vertices)")
    bad = ~np.isfinite(V).all(axis=1)
    if bad.any():
        raise MeshError(name, f"{int(bad.sum())} vertices have non-finite (NaN/inf) coordinates, "
                              f"first at index {int(np.flatnonzero(bad)[0])}")
    out = (F < 0) | (F >= len(V))
    if out.any():
        i = int(np.flatnonzero(out.any(axis=1))[0])
        raise MeshError(name, f"{int(out.any(axis=1).sum())} faces index vertices out of range "
                              f"[0, {len(V)}), first face {i}: {F[i].tolist()}")
    report = {"n_vertices_in": int(len(V)), "n_faces_in": int(len(F)),
              "merged_vertices": 0, "degenerate_faces": 0, "duplicate_faces": 0,
              "unreferenced_vertices": 0, "coincident_vertices_kept": 0, "flipped_faces": 0}
    if repair:
        V0, F0 = V, F
        V, F, report = _repair(V0, F0, dict(report))
        if len(F) == 0:
            raise MeshError(name, "empty mesh (every face is degenerate)")
        if report["merged_vertices"] and (Topology(V, F).edge_face_count > 2).any():
            # Coincident vertices of separate parts that touch (a CAD assembly, say): merging them
            # would glue the parts along non-manifold edges, so keep them apart if that is manifold.
            V1, F1, rep1 = _repair(V0, F0, dict(report, merged_vertices=0), merge=False)
            if not (Topology(V1, F1).edge_face_count > 2).any():
                rep1["coincident_vertices_kept"] = report["merged_vertices"]
                V, F, report = V1, F1, rep1
    topo = Topology(V, F)
    counts = topo.edge_face_count
    if repair and not (counts > 2).any():
        F, report["flipped_faces"] = _orient(topo)
        if report["flipped_faces"]:
            topo = Topology(V, F)
    if (counts > 2).any():
        k = int(np.flatnonzero(counts > 2)[0])
        a, b = topo.edges[k]
        raise MeshError(name, f"{int((counts > 2).sum())} non-manifold edges (shared by more than two "
                              f"faces), first between vertices {a} and {b} ({int(counts[k])} faces)")
    report.update(n_vertices=int(len(V)), n_faces=int(len(F)),
                  n_boundary_edges=int((counts == 1).sum()),
                  n_boundary_loops=len(topo.boundary_loops),
                  n_components=int(topo.face_components.max() + 1),
                  watertight=bool((counts == 2).all()),
                  winding_consistent=topo.winding_consistent)
    return V, F, report


def _repair(V, F, report, merge=True):
    # exact duplicate vertices: merge (STL soups, CAD faces meshed separately)
    if merge:
        uv, inv = np.unique(V, axis=0, return_inverse=True)
        inv = inv.reshape(-1)
    if merge and len(uv) < len(V):
        # keep first-occurrence order so repaired meshes stay close to the input numbering
        first = np.full(len(uv), len(V), dtype=np.int64)
        np.minimum.at(first, inv, np.arange(len(V)))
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
    # duplicate faces: same vertex set, whatever the winding
    _, first = np.unique(np.sort(F, axis=1), axis=0, return_index=True)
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


def _orient(topo: "Topology"):
    """Faces wound consistently per component and outward where the component is closed.

    Returns the faces and how many were flipped."""
    F = topo.F
    if not topo.winding_consistent:
        import trimesh

        tm = trimesh.Trimesh(topo.V, F, process=False, validate=False)
        trimesh.repair.fix_winding(tm)
        F = np.asarray(tm.faces, dtype=np.int64)
    # signed volume per component (divergence theorem); flip closed components that point inward
    comp = topo.face_components
    a, b, c = (topo.V[F[:, i]] for i in range(3))
    vol = np.bincount(comp, weights=np.einsum("ij,ij->i", a, np.cross(b, c)) / 6.0)
    open_edges = topo.edge_face_count == 1
    open_comp = np.zeros(len(vol), dtype=bool)
    open_comp[comp[topo.edge_faces[open_edges, 0]]] = True
    inward = (vol < 0) & ~open_comp
    if inward.any():
        F = np.where(inward[comp][:, None], F[:, ::-1], F)
    flipped = int((F != topo.F).any(axis=1).sum())
    return (F if flipped else topo.F), flipped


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


class Topology:
    """Lazily computed, cached topology and geometry of a triangle mesh.

    Built on trimesh where trimesh has the quantity (face normals and areas, vertex normals); edges
    are numbered here in sorted order (trimesh's ``edges_unique`` is in first-seen order) so that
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

    # --- trimesh-backed geometry
    @cached_property
    def trimesh(self):
        import trimesh

        return trimesh.Trimesh(self.V, self.F, process=False, validate=False)

    @cached_property
    def face_normals(self) -> np.ndarray:
        """(m, 3) unit face normals (right-hand rule on the face's winding)."""
        return np.asarray(self.trimesh.face_normals)

    @cached_property
    def face_areas(self) -> np.ndarray:
        """(m,) face areas."""
        return np.asarray(self.trimesh.area_faces)

    @cached_property
    def face_centroids(self) -> np.ndarray:
        """(m, 3) face centroids."""
        return self.V[self.F].mean(axis=1)

    @cached_property
    def vertex_normals(self) -> np.ndarray:
        """(n, 3) unit vertex normals, face normals weighted by incident angle (trimesh)."""
        return np.asarray(self.trimesh.vertex_normals)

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
    def edge_faces(self) -> np.ndarray:
        """(e, 2) the faces on each edge, ``-1`` in column 1 for boundary edges.

        Only meaningful for manifold meshes (at most two faces per edge).
        """
        fe = self.face_edges.ravel()
        order = np.argsort(fe, kind="stable")
        faces = order // 3
        start = np.r_[0, np.cumsum(self.edge_face_count)[:-1]]
        out = np.full((len(self.edges), 2), -1, dtype=np.int64)
        out[:, 0] = faces[start]
        two = self.edge_face_count >= 2
        out[two, 1] = faces[start[two] + 1]
        return out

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
        m = len(self.F)
        return sp.csr_matrix((np.ones(3 * m, dtype=bool), (self.F.ravel(), np.repeat(np.arange(m), 3))),
                             shape=(len(self.V), m))

    # --- global structure
    @cached_property
    def face_components(self) -> np.ndarray:
        """(m,) connected-component label of each face (faces joined across shared edges)."""
        m = len(self.F)
        fa = self.face_adjacency
        G = sp.coo_matrix((np.ones(len(fa)), (fa[:, 0], fa[:, 1])), shape=(m, m))
        return connected_components(G, directed=False)[1].astype(np.int64)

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

    def build_all(self) -> "Topology":
        """Compute every cached property now (benchmarks, or before forking workers)."""
        for name in ("face_normals", "face_areas", "face_centroids", "vertex_normals", "edges", "face_edges",
                     "edge_face_count", "edge_faces", "edge_lengths", "dihedral", "face_adjacency",
                     "face_neighbors", "vertex_adjacency", "vertex_faces", "face_components",
                     "boundary_loops", "winding_consistent"):
            getattr(self, name)
        self.k_ring(2)
        return self
