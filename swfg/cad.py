"""Meshing B-rep CAD files (STEP, BREP, IGES) with gmsh's OpenCASCADE kernel.

The mesh keeps its link to the B-rep: each triangle's surface tag and each B-rep edge as a chain
of mesh vertices, from which :mod:`swfg.groundtruth` derives the ground-truth feature curves.
"""
from __future__ import annotations

import contextlib
import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .errors import MeshError, check_input_file


@dataclass
class CadMesh:
    """A triangle mesh of a B-rep model, with its B-rep structure.

    Attributes
    ----------
    V : (n, 3) float64 vertex positions (model units)
    F : (m, 3) int64 triangles, outward winding where the solid is closed
    face_surface : (m,) int64 B-rep surface tag of each triangle
    curves : list of dicts ``{"tag", "vertices", "surfaces"}``: each B-rep edge as a chain of mesh
        vertex ids (closed loops repeat the first id) and the tags of the surfaces it bounds
        (the same tag twice, or one tag, for a seam).
    """

    V: np.ndarray
    F: np.ndarray
    face_surface: np.ndarray
    curves: list = field(default_factory=list)

    @property
    def mesh(self):
        return self.V, self.F


@contextlib.contextmanager
def gmsh_session(name: str = "swfg"):
    """A private gmsh state: initialise, yield the module, finalise.

    gmsh is process-global and not thread-safe: run one session per process (Snakemake jobs use
    ``script:``/``shell:``, never threaded ``run:`` blocks). ``interruptible=False`` keeps gmsh from
    installing a SIGINT handler, which only the main thread may do.
    """
    import gmsh

    if gmsh.isInitialized():
        gmsh.finalize()
    gmsh.initialize(readConfigFiles=False, interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.option.setNumber("General.Verbosity", 1)
        gmsh.option.setNumber("General.NumThreads", 1)  # determinism
        gmsh.model.add(name)
        yield gmsh
    finally:
        gmsh.finalize()


def import_cad(gmsh, path: Path) -> None:
    """Import a CAD file into the current gmsh model, with a clear error when it cannot."""
    try:
        gmsh.model.occ.importShapes(str(path))
        gmsh.model.occ.synchronize()
    except Exception as exc:
        raise MeshError(path, f"unreadable CAD file ({exc})") from None
    if not gmsh.model.getEntities(2):
        raise MeshError(path, "CAD file has no surfaces")


def _total_area(gmsh) -> float:
    return float(sum(gmsh.model.occ.getMass(2, t) for _, t in gmsh.model.getEntities(2)))


def _mesh_at(gmsh, h: float) -> int:
    gmsh.model.mesh.clear()
    gmsh.option.setNumber("Mesh.MeshSizeMin", h)
    gmsh.option.setNumber("Mesh.MeshSizeMax", h)
    gmsh.model.mesh.generate(2)
    types, tags, _ = gmsh.model.mesh.getElements(2)
    return int(sum(len(t) for ty, t in zip(types, tags) if ty == 2))


def mesh_current_model(gmsh, n_triangles: int, name="<model>", tol: float = 0.05,
                       max_rounds: int = 5) -> CadMesh:
    """Mesh the surfaces of the current gmsh model to ``n_triangles`` (within ``tol``) and read
    the result back as a :class:`CadMesh`.

    The size field is uniform; the element count scales as ``area / h**2``, so a coarse first
    pass calibrates ``h`` and a secant-like update in ``log h`` converges in 2-3 rounds.
    """
    gmsh.option.setNumber("Mesh.Algorithm", 6)  # Frontal-Delaunay: regular, near-equilateral
    gmsh.option.setNumber("Mesh.MeshSizeFromCurvature", 0)
    gmsh.option.setNumber("Mesh.MeshSizeFromPoints", 0)
    gmsh.option.setNumber("Mesh.MeshSizeExtendFromBoundary", 0)
    gmsh.option.setNumber("Mesh.ElementOrder", 1)
    area = _total_area(gmsh)
    if not area > 0:
        raise MeshError(name, "CAD surfaces have zero area")
    h = math.sqrt(4.0 * area / (math.sqrt(3.0) * n_triangles))
    best = None
    for _ in range(max_rounds):
        n = _mesh_at(gmsh, h)
        if n == 0:
            raise MeshError(name, "gmsh produced no triangles")
        err = n / n_triangles - 1.0
        if best is None or abs(err) < abs(best[1]):
            best = (h, err)
        if abs(err) <= tol:
            break
        h *= math.sqrt(n / n_triangles)
    if abs(best[1]) > tol:
        _mesh_at(gmsh, best[0])
    # No removeDuplicateNodes: B-rep edges shared by faces already share nodes, while touching
    # solids of an assembly must stay apart; validate() merges what is safe to merge.
    return _read_back(gmsh)


def _read_back(gmsh) -> CadMesh:
    node_tags, coords, _ = gmsh.model.mesh.getNodes()
    node_tags = np.asarray(node_tags, dtype=np.int64)
    V = np.asarray(coords, dtype=np.float64).reshape(-1, 3)
    index = np.full(int(node_tags.max()) + 1, -1, dtype=np.int64)
    index[node_tags] = np.arange(len(node_tags))
    Fs, Ss = [], []
    for _, s in gmsh.model.getEntities(2):
        types, _, enodes = gmsh.model.mesh.getElements(2, s)
        for ty, nodes in zip(types, enodes):
            if ty == 2:
                tri = index[np.asarray(nodes, dtype=np.int64)].reshape(-1, 3)
                Fs.append(tri)
                Ss.append(np.full(len(tri), s, dtype=np.int64))
    F = np.concatenate(Fs) if Fs else np.empty((0, 3), np.int64)
    S = np.concatenate(Ss) if Ss else np.empty(0, np.int64)
    curves = []
    from .graph import chains

    for _, c in gmsh.model.getEntities(1):
        types, _, enodes = gmsh.model.mesh.getElements(1, c)
        segs = [index[np.asarray(nd, dtype=np.int64)].reshape(-1, 2) for ty, nd in zip(types, enodes) if ty == 1]
        if not segs:
            continue
        up, _ = gmsh.model.getAdjacencies(1, c)
        for verts, _closed in chains(np.concatenate(segs)):
            curves.append({"tag": int(c), "vertices": verts, "surfaces": [int(u) for u in up]})
    # drop nodes not used by any triangle (points, curve-only nodes) and renumber
    used = np.zeros(len(V), dtype=bool)
    used[F.ravel()] = True
    remap = np.where(used, np.cumsum(used) - 1, -1)
    for cv in curves:
        cv["vertices"] = remap[cv["vertices"]]
    # a degenerate B-rep edge (e.g. on a revolution axis) has nodes no triangle uses: not a curve
    curves = [cv for cv in curves if (cv["vertices"] >= 0).all()]
    return CadMesh(V[used], remap[F], S, curves)


def mesh_cad(path: str | os.PathLike, n_triangles: int = 50_000, tol: float = 0.05) -> CadMesh:
    """Import a STEP/BREP/IGES file and mesh its surfaces to about ``n_triangles`` triangles.

    Shared B-rep edges give shared mesh nodes, so a closed solid yields a watertight mesh;
    coincident nodes of unsewn faces are merged later by :func:`swfg.mesh.validate`.

    Parameters
    ----------
    path : CAD file
    n_triangles : target triangle count
    tol : accepted relative deviation from the target

    Returns
    -------
    CadMesh
    """
    path = check_input_file(path)
    with gmsh_session(path.stem) as gmsh:
        import_cad(gmsh, path)
        return mesh_current_model(gmsh, n_triangles, name=str(path), tol=tol)
