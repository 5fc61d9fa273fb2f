"""The common output type of every extractor: curves as mesh-vertex chains (DESIGN.md §4).

SWFG and the baselines all return a :class:`Wireframe`; reconstruction and metrics read only this.
Conventions: a curve is a path along mesh edges; a closed curve repeats its first vertex at the
end; curves meet only at endpoints (junctions). The optional ``points`` keep an exact polyline
(e.g. a crest line traced inside triangles) beside the snapped edge path.
"""
from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import graph
from .io import atomic_write, dumps_json, read_json

FORMAT = "swfg-wireframe/1"
KINDS = ("boundary", "feature", "extension")
#: The step of a method that made a curve (SWFG: a patch boundary, a crest line with the
#: extensions joined to it, or a piece of extension path alone; None for methods that do not say).
STAGES = ("boundary", "crest", "extension")
#: A curve is sharp when the median |dihedral| along it is at least this (DESIGN.md §6).
SHARP_ANGLE_DEG = 30.0


@dataclass
class Curve:
    """One wireframe curve.

    Attributes
    ----------
    vertices : (k,) int64 mesh-vertex chain along mesh edges; closed ⇒ ``vertices[0] == vertices[-1]``
    kind : "boundary" (patch boundary), "feature" (crest / sharp-edge line) or "extension": the
        kind of most of the curve's length
    sharp : median dihedral angle along the curve ≥ the sharp threshold (DESIGN.md §6)
    points : (p, 3) float64 exact polyline, optional
    stage : provenance, one of :data:`STAGES` or None. Unlike ``kind`` (a majority of edge
        length) it names the step that made the curve: SWFG's crest line of 4 edges with
        extensions of 5 is kind "extension" but stage "crest".
    """

    vertices: np.ndarray
    kind: str = "feature"
    sharp: bool = False
    points: np.ndarray | None = None
    stage: str | None = None

    def __post_init__(self):
        self.vertices = np.asarray(self.vertices, dtype=np.int64).reshape(-1)
        if self.kind not in KINDS:
            raise ValueError(f"curve kind must be one of {KINDS}, got {self.kind!r}")
        if self.stage is not None and self.stage not in STAGES:
            raise ValueError(f"curve stage must be one of {STAGES} or None, got {self.stage!r}")
        if self.points is not None:
            self.points = np.asarray(self.points, dtype=np.float64).reshape(-1, 3)

    @property
    def closed(self) -> bool:
        return len(self.vertices) > 2 and self.vertices[0] == self.vertices[-1]

    @property
    def edges(self) -> np.ndarray:
        """(k-1, 2) consecutive vertex pairs."""
        return np.stack([self.vertices[:-1], self.vertices[1:]], axis=1)


def pack_curves(curves):
    """Curves without points as a few arrays, for pickling (the search's worker sends back
    hundreds a candidate: 681 Curve objects on the vase's proxy took 2.7 ms to pickle and 1.8
    to unpickle); :func:`unpack_curves` makes them again. Curves with points stay a list."""
    curves = list(curves)
    if any(c.points is not None for c in curves):
        return curves
    v = [c.vertices for c in curves]
    return {"vertices": np.concatenate(v) if v else np.zeros(0, dtype=np.int64),
            "sizes": np.array([len(x) for x in v], dtype=np.int64),
            "kind": [c.kind for c in curves], "sharp": [c.sharp for c in curves], "stage": [c.stage for c in curves]}


def unpack_curves(packed) -> list[Curve]:
    """The curves :func:`pack_curves` packed (their vertices views of one array): valid when
    packed, they are made again without their checks (:func:`made_curve`)."""
    if isinstance(packed, list):
        return packed
    ends = np.cumsum(packed["sizes"])
    v = packed["vertices"]
    return [made_curve(v[a:b], kind, stage, sharp) for a, b, kind, sharp, stage in
            zip((ends - packed["sizes"]).tolist(), ends.tolist(), packed["kind"], packed["sharp"], packed["stage"])]


def made_curve(vertices: np.ndarray, kind: str, stage: str | None, sharp: bool = False) -> Curve:
    """A Curve without its checks, from parts known to be valid: (k,) int64 ``vertices`` and a
    ``kind`` and ``stage`` of :data:`KINDS` and :data:`STAGES` (a search candidate's merge
    makes hundreds of curves: the vase's proxy 681, in 1.6 ms with their checks, 0.9 without)."""
    c = object.__new__(Curve)
    c.__dict__.update(vertices=vertices, kind=kind, sharp=sharp, points=None, stage=stage)
    return c


@dataclass
class Wireframe:
    """A set of curves on one mesh, with provenance.

    Attributes
    ----------
    curves : list of Curve
    method : name of the extractor ("swfg", "dihedral", "crest", ...)
    params : the extractor's parameters (JSON-able)
    mesh : ``{"n_vertices", "n_faces", "sha256"}`` of the mesh the curves index
    stats : filled by :func:`compute_stats` (plus any method-specific entries)
    timing : ``{"total_s": .., "stages": {...}}``
    """

    curves: list = field(default_factory=list)
    method: str = ""
    params: dict = field(default_factory=dict)
    mesh: dict = field(default_factory=dict)
    stats: dict = field(default_factory=dict)
    timing: dict = field(default_factory=dict)

    def edges(self) -> np.ndarray:
        """(k, 2) unique undirected mesh edges used by any curve (``a < b``)."""
        if not self.curves:
            return np.empty((0, 2), dtype=np.int64)
        return graph.unique_edges(graph.chain_steps([c.vertices for c in self.curves])[0])

    def vertex_ids(self) -> np.ndarray:
        """Sorted unique mesh-vertex ids on any curve."""
        if not self.curves:
            return np.empty(0, dtype=np.int64)
        return np.unique(np.concatenate([c.vertices for c in self.curves]))


def mesh_info(V, F) -> dict:
    from .mesh import mesh_sha256

    return {"n_vertices": int(len(V)), "n_faces": int(len(F)), "sha256": mesh_sha256(V, F)}


def curves_from_edges(edges, kind="feature", breaks=None) -> list[Curve]:
    """Chain an edge set into curves split at junctions, endpoints and ``breaks``."""
    return [Curve(v, kind=kind) for v, _ in graph.chains(edges, breaks)]


def is_sharp(curve: Curve, topo, angle_deg: float = SHARP_ANGLE_DEG) -> bool:
    """Median |dihedral| along the curve's mesh edges ≥ ``angle_deg`` (DESIGN.md §6)."""
    ids = topo.edge_ids(curve.edges)
    ids = ids[ids >= 0]
    if len(ids) == 0:
        return False
    return bool(np.degrees(np.median(np.abs(topo.dihedral[ids]))) >= angle_deg)


def classify_sharp(curves, topo, angle_deg: float = SHARP_ANGLE_DEG) -> list[Curve]:
    """Set each curve's ``sharp`` flag in place (and return the list): :func:`is_sharp` for all
    curves at once (one edge look-up and one sort instead of one median per curve: a search
    candidate has hundreds of curves)."""
    curves = list(curves)
    if not curves:
        return curves
    pairs, owner = graph.chain_steps([c.vertices for c in curves])
    ids = topo.edge_ids(pairs) if len(pairs) else np.empty(0, np.int64)
    ok = ids >= 0
    owner, val = owner[ok], np.abs(topo.dihedral[ids[ok]])
    order = np.lexsort((val, owner))  # by curve, then by value
    val = val[order]
    count = np.bincount(owner, minlength=len(curves))
    start = np.r_[0, np.cumsum(count)[:-1]]
    has = count > 0
    lo = start + (count - 1) // 2
    hi = start + count // 2
    med = np.zeros(len(curves))
    # np.median's value: the middle element, or the mean of the two middle ones
    med[has] = (val[lo[has]] + val[hi[has]]) / 2
    sharp = has & (np.degrees(med) >= angle_deg)
    for c, s in zip(curves, sharp):
        c.sharp = bool(s)
    return curves


def compute_stats(wf: Wireframe, V) -> dict:
    """Curve counts, sharp ratio, total length, junctions, open endpoints and the mesh vertices
    the wireframe pins (``n_pinned``, ``pinned_fraction`` of all mesh vertices: the
    reconstruction holds exactly these at their input positions); merged into ``wf.stats``
    (method-specific entries already there are kept)."""
    V = np.asarray(V)
    E = wf.edges()
    deg = np.bincount(E.ravel(), minlength=len(V)) if len(E) else np.zeros(len(V), int)
    n = len(wf.curves)
    n_sharp = sum(bool(c.sharp) for c in wf.curves)
    by_kind = {k: sum(c.kind == k for c in wf.curves) for k in KINDS}
    staged = [c for c in wf.curves if c.stage is not None]
    length = float(np.linalg.norm(V[E[:, 1]] - V[E[:, 0]], axis=1).sum()) if len(E) else 0.0
    open_ends = np.flatnonzero(deg == 1)
    # every curve vertex is pinned, isolated single-vertex curves included
    ids = [np.asarray(c.vertices, dtype=np.int64) for c in wf.curves]
    n_pinned = int(len(np.unique(np.concatenate(ids)))) if ids else 0
    wf.stats.update({
        "n_curves": n,
        "n_sharp": int(n_sharp),
        "sharp_ratio": (n_sharp / n) if n else 0.0,
        "total_length": length,
        "n_edges": int(len(E)),
        "n_junctions": int((deg >= 3).sum()),
        "n_open_endpoints": int(len(open_ends)),
        "n_pinned": n_pinned,
        "pinned_fraction": n_pinned / len(V) if len(V) else 0.0,
        "open_endpoints": open_ends.tolist(),
        "by_kind": by_kind,
    })
    if staged:  # curves (and their length) in the final wireframe per stage that made them
        wf.stats["by_stage"] = {g: sum(c.stage == g for c in staged) for g in STAGES}
        wf.stats["length_by_stage"] = {g: float(sum(np.linalg.norm(np.diff(V[c.vertices], axis=0), axis=1).sum()
                                                     for c in staged if c.stage == g)) for g in STAGES}
    return wf.stats


def size_line(stats: dict) -> str:
    """A wireframe's size in one line from its :func:`compute_stats`: curves, total length, the
    share of the mesh's vertices it pins, junctions. Shown beside every score: each pinned vertex
    is reproduced exactly, so a denser wireframe can only score better."""
    return (f"{stats['n_curves']} curves, L = {stats['total_length']:.2f}, "
            f"{100 * stats['pinned_fraction']:.1f} % pinned, {stats['n_junctions']} junctions")


def to_dict(wf: Wireframe, V=None) -> dict:
    curves = []
    for c in wf.curves:
        d = {"vertices": c.vertices.tolist(), "closed": c.closed, "kind": c.kind, "sharp": bool(c.sharp)}
        if c.stage is not None:
            d["stage"] = c.stage
        if c.points is not None:
            d["points"] = np.round(c.points, 9).tolist()
        curves.append(d)
    return {"format": FORMAT, "method": wf.method, "params": wf.params, "mesh": wf.mesh,
            "curves": curves, "stats": wf.stats, "timing": wf.timing}


def from_dict(d: dict, name="<wireframe>") -> Wireframe:
    if d.get("format") != FORMAT:
        raise ValueError(f"{name}: not a {FORMAT} file (format={d.get('format')!r})")
    curves = [Curve(c["vertices"], kind=c.get("kind", "feature"), sharp=bool(c.get("sharp", False)),
                    points=c.get("points"), stage=c.get("stage")) for c in d.get("curves", [])]
    return Wireframe(curves=curves, method=d.get("method", ""), params=d.get("params", {}),
                     mesh=d.get("mesh", {}), stats=d.get("stats", {}), timing=d.get("timing", {}))


def json_text(wf: Wireframe) -> str:
    """The ``*.wire.json`` text of ``wf``."""
    return dumps_json(to_dict(wf), indent=None)


def write_json_file(wf: Wireframe, path: str | os.PathLike) -> Path:
    """Atomically write ``*.wire.json``."""
    return atomic_write(path, json_text(wf))


def read(path: str | os.PathLike) -> Wireframe:
    """Read ``*.wire.json``, checking it against the mesh it claims when the caller compares
    ``wf.mesh`` with :func:`mesh_info`."""
    try:
        d = read_json(path)
    except (OSError, ValueError) as exc:
        raise ValueError(f"{path}: unreadable wireframe ({exc})") from None
    return from_dict(d, name=str(path))


def obj_text(wf: Wireframe, V, wire_sha256: str = "") -> str:
    """A viewer-friendly OBJ: the used vertices as ``v`` lines and one ``l`` polyline per curve
    (1-based indices), grouped ``g sharp`` / ``g smooth``; the header names the hash of the
    ``*.wire.json`` it was written with (:func:`obj_wire_sha256` reads it back)."""
    V = np.asarray(V)
    ids = wf.vertex_ids()
    local = {int(v): i + 1 for i, v in enumerate(ids)}
    lines = [f"# {FORMAT} method={wf.method} curves={len(wf.curves)}"
             + (f" wire_sha256={wire_sha256}" if wire_sha256 else "")]
    lines += [f"v {x:.9g} {y:.9g} {z:.9g}" for x, y, z in V[ids]]
    for flag in (True, False):
        group = [c for c in wf.curves if bool(c.sharp) == flag]
        if group:
            lines.append("g sharp" if flag else "g smooth")
            lines += ["l " + " ".join(str(local[int(v)]) for v in c.vertices) for c in group]
    return "\n".join(lines) + "\n"


def write_obj(wf: Wireframe, V, path: str | os.PathLike) -> Path:
    """Atomically write :func:`obj_text`."""
    return atomic_write(path, obj_text(wf, V))


def obj_wire_sha256(path: str | os.PathLike) -> str:
    """The ``wire_sha256`` in a ``*.wire.obj`` header ("" when it has none)."""
    with open(path, encoding="utf-8") as fh:
        head = fh.readline()
    for tok in head.split():
        if tok.startswith("wire_sha256="):
            return tok.split("=", 1)[1]
    return ""


def read_obj(path: str | os.PathLike):
    """Read a ``*.wire.obj`` (or any OBJ's ``v`` / ``l`` lines).

    trimesh's own OBJ loader drops ``l`` elements (it returns a PointCloud), so polylines are
    parsed here. Negative (relative) indices are resolved as OBJ specifies.

    Returns
    -------
    points : (n, 3) float64 the ``v`` positions
    polylines : list of (k,) int64 0-based indices into ``points``, one per ``l`` line
    groups : list of str, the ``g`` group of each polyline ("" when none)
    """
    pts, polys, groups, group = [], [], [], ""
    with open(path, encoding="utf-8") as fh:
        for lineno, line in enumerate(fh, 1):
            tok = line.split()
            if not tok or tok[0].startswith("#"):
                continue
            try:
                if tok[0] == "v":
                    pts.append([float(t) for t in tok[1:4]])
                elif tok[0] == "g":
                    group = " ".join(tok[1:])
                elif tok[0] == "l":
                    idx = np.array([int(t.split("/")[0]) for t in tok[1:]], dtype=np.int64)
                    idx = np.where(idx < 0, len(pts) + idx, idx - 1)
                    if len(idx) < 2 or idx.min() < 0 or idx.max() >= len(pts):
                        raise ValueError("polyline needs >= 2 valid vertex indices")
                    polys.append(idx)
                    groups.append(group)
            except ValueError as exc:
                raise ValueError(f"{path}:{lineno}: bad OBJ line {line.strip()!r} ({exc})") from None
    return np.asarray(pts, dtype=np.float64).reshape(-1, 3), polys, groups


def obj_path(path: str | os.PathLike):
    """A wireframe OBJ as a ``trimesh.path.Path3D`` (one Line entity per ``l`` polyline)."""
    import trimesh
    from trimesh.path.entities import Line

    points, polys, _ = read_obj(path)
    return trimesh.path.Path3D(entities=[Line(p) for p in polys], vertices=points, process=False)


def corners(chain_list, V, corner_angle_deg: float) -> np.ndarray:
    """Interior chain vertices where the turning angle between the incoming and outgoing edge
    exceeds ``corner_angle_deg``; for closed chains the start vertex is tested too.

    Parameters
    ----------
    chain_list : list of (vertices, closed) from :func:`swfg.graph.chains`
    V : (n, 3)

    Returns
    -------
    (c,) int64 vertex ids
    """
    if corner_angle_deg >= 180 or not chain_list:
        return np.empty(0, dtype=np.int64)
    prev, mid, nxt = [], [], []
    for c, closed in chain_list:
        if closed:  # c[0] == c[-1]: wrap around so the start vertex is tested as well
            ring = c[:-1]
            prev.append(np.roll(ring, 1)), mid.append(ring), nxt.append(np.roll(ring, -1))
        elif len(c) >= 3:
            prev.append(c[:-2]), mid.append(c[1:-1]), nxt.append(c[2:])
    if not mid:
        return np.empty(0, dtype=np.int64)
    p, m, n = (np.concatenate(x) for x in (prev, mid, nxt))
    a, b = V[m] - V[p], V[n] - V[m]
    cos = np.einsum("ij,ij->i", a, b) / np.maximum(np.linalg.norm(a, axis=1) * np.linalg.norm(b, axis=1), 1e-300)
    return np.unique(m[cos < np.cos(np.radians(corner_angle_deg))])


def split_and_prune(edges, topo, corner_angle_deg, min_length, kind="feature"):
    """Chain ``edges``, split at junctions and corners, drop chains shorter than
    ``min_length * topo.diagonal``. Returns a list of :class:`swfg.wireframe.Curve`."""
    first = graph.chains(edges)
    brk = corners(first, topo.V, corner_angle_deg)
    curves = curves_from_edges(edges, kind=kind, breaks=brk) if len(brk) else \
        [Curve(v, kind=kind) for v, _ in first]
    V = topo.V
    bar = min_length * topo.diagonal
    return [c for c in curves if np.linalg.norm(np.diff(V[c.vertices], axis=0), axis=1).sum() >= bar]
