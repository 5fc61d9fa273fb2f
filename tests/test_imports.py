"""No import cycles among the project's modules (swfg/, baselines/); what an extraction loads.

The graph is read statically from every ``import`` / ``from ... import`` statement, including the
lazy ones inside functions (a lazy import hides a cycle from Python but not from readers), resolved
to project modules. Imports under ``if TYPE_CHECKING:`` never run and are skipped.
"""
from __future__ import annotations

import ast
from pathlib import Path

import numpy as np

import networkx as nx

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("swfg", "baselines")


def _module_names(root: Path, packages) -> dict[str, Path]:
    """Dotted module name -> file, for every ``.py`` under the packages (``pkg/__init__.py`` -> ``pkg``)."""
    out = {}
    for pkg in packages:
        for f in sorted((root / pkg).rglob("*.py")):
            parts = f.relative_to(root).with_suffix("").parts
            out[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = f
    return out


def _is_type_checking(node) -> bool:
    t = node.test
    return (isinstance(t, ast.Name) and t.id == "TYPE_CHECKING") or \
        (isinstance(t, ast.Attribute) and t.attr == "TYPE_CHECKING")


def _imports(tree: ast.AST):
    """Every Import / ImportFrom node of a module, at any depth, outside ``if TYPE_CHECKING:``."""
    stack = [tree]
    while stack:
        node = stack.pop()
        if isinstance(node, ast.If) and _is_type_checking(node):
            stack.extend(node.orelse)
            continue
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            yield node
        stack.extend(ast.iter_child_nodes(node))


def _targets(node, module: str, is_package: bool, modules) -> set[str]:
    """Project modules an import statement of ``module`` loads."""
    if isinstance(node, ast.Import):
        names = [a.name for a in node.names]
    else:
        base = node.module or ""
        if node.level:
            # relative to the package: the module itself for an __init__, else its parent
            pkg = module.split(".") if is_package else module.split(".")[:-1]
            pkg = pkg[:len(pkg) - (node.level - 1)]
            base = ".".join(pkg + ([base] if base else []))
        # `from pkg import sub` loads pkg.sub when that is a module, else a name of pkg
        names = [f"{base}.{a.name}" if f"{base}.{a.name}" in modules else base for a in node.names]
    out = set()
    for name in names:
        # `import a.b.c` of a non-module name: the longest prefix that is a project module
        parts = name.split(".")
        while parts and ".".join(parts) not in modules:
            parts.pop()
        if parts:
            out.add(".".join(parts))
    return out


def import_graph(root: Path = ROOT, packages=PACKAGES) -> nx.DiGraph:
    """Directed graph module -> project module it imports."""
    modules = _module_names(root, packages)
    G = nx.DiGraph()
    G.add_nodes_from(modules)
    for mod, f in modules.items():
        tree = ast.parse(f.read_text(encoding="utf-8"), filename=str(f))
        for node in _imports(tree):
            for dep in _targets(node, mod, f.name == "__init__.py", modules):
                if dep != mod:
                    G.add_edge(mod, dep)
    return G


def import_cycles(G: nx.DiGraph) -> list[list[str]]:
    """Every elementary cycle, each rotated to start at its smallest name, sorted."""
    cycles = []
    for c in nx.simple_cycles(G):
        i = c.index(min(c))
        cycles.append(c[i:] + c[:i])
    return sorted(cycles)


def test_checker_finds_lazy_and_relative_cycles(tmp_path):
    pkg = tmp_path / "pkg"
    (pkg / "sub").mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "a.py").write_text("from .b import f\n")
    (pkg / "b.py").write_text("def f():\n    from . import a\n")          # lazy, relative
    (pkg / "sub" / "__init__.py").write_text("from .. import c\n")
    (pkg / "c.py").write_text("import pkg.sub.d\n")
    (pkg / "sub" / "d.py").write_text("from pkg.c import x\n"
                                      "from typing import TYPE_CHECKING\n"
                                      "if TYPE_CHECKING:\n    from pkg import a\n")
    G = import_graph(tmp_path, ["pkg"])
    assert import_cycles(G) == [["pkg.a", "pkg.b"], ["pkg.c", "pkg.sub.d"]]
    assert not G.has_edge("pkg.sub.d", "pkg.a")                      # TYPE_CHECKING only


def test_mesh_and_cad_do_not_import_each_other_in_a_cycle():
    cycles = [c for c in import_cycles(import_graph()) if {"swfg.mesh", "swfg.cad"} & set(c)]
    assert not cycles, cycles


def test_no_import_cycles():
    """Reports every cycle at once (not just the first)."""
    cycles = import_cycles(import_graph())
    assert not cycles, "import cycles:\n" + "\n".join(" -> ".join(c + c[:1]) for c in cycles)


def test_an_swfg_extraction_job_loads_no_meshlab_trimesh_or_mkl(tmp_path):
    """Issue 14 item 3: an extract job (the workflow's PLY in, the search at its defaults, outputs
    written) runs without pymeshlab, trimesh (+ networkx) and MKL (pypardiso): ~200 MB resident
    that it does not need; nor numba (~130 MB) when the kernels were compiled ahead of time
    (swfg.jit). Checked in a fresh interpreter, as the job runs."""
    import json
    import subprocess
    import sys

    import trimesh

    from swfg.io import write_mesh
    from swfg.mesh import normalize

    tm = trimesh.creation.icosphere(subdivisions=5)  # 20,480 faces: the search decimates it
    V = np.asarray(tm.vertices) * [1.0, 0.7, 0.4]
    write_mesh(tmp_path / "m.ply", normalize(V)[0], np.asarray(tm.faces))
    code = (
        "import json, sys\n"
        "from swfg import methods\n"
        "from swfg.mesh import load_mesh\n"
        f"V, F, _ = load_mesh({str(tmp_path / 'm.ply')!r}, repair=False)\n"
        "ext = methods.run('swfg.pipeline:extract', V, F, {}, method='swfg')\n"
        f"methods.write_outputs(ext, V, {str(tmp_path / 'w.json')!r}, {str(tmp_path / 'w.obj')!r}, "
        f"{str(tmp_path / 'p.npz')!r})\n"
        "print(json.dumps({'n': int(ext.n_proxies), 'tried': len(ext.search_curve), "
        "'loaded': sorted(m for m in ('pymeshlab', 'trimesh', 'networkx', 'pypardiso', 'numba') if m in sys.modules)}))\n")
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True)
    got = json.loads(out.stdout.strip().splitlines()[-1])
    from swfg import jit

    assert got["tried"] >= 2 and got["loaded"] == ([] if jit._module() else ["numba"]), got
