"""The workflow's figures (matplotlib PNG; meshes drawn by :mod:`swfg.render`).

- :func:`search_curve_figure` — Fig. 6: reconstruction Hausdorff vs patch count of the search;
- :func:`panel_figure` — Fig. 14: original mesh, VSA patches, wireframe, reconstruction;
- :func:`methods_figure` — every method's wireframe on one model, side by side;
- :func:`distance_bars` — Table 2 as grouped bars, with each wireframe's size;
- :func:`ratedistortion_figure` — Hausdorff / RMS / sharp F1 against wireframe length along
  each method's sweep;
- :func:`na_figure` — the placeholder for a figure whose inputs failed.
"""
from __future__ import annotations

import math
from pathlib import Path
import textwrap

import numpy as np

from .render import render_mesh, save_figure, patch_colors, wireframe_curves  # noqa: F401 (sets Agg)

import matplotlib.pyplot as plt  # noqa: E402 (after swfg.render chose the Agg backend)


def _na_axes(ax, title, reason):
    ax.set_axis_off()
    ax.text(0.5, 0.5, "N.A.\n" + "\n".join(textwrap.wrap(str(reason), 40)[:8]),
            ha="center", va="center", fontsize=8, transform=ax.transAxes, color="0.3")
    if title:
        ax.set_title(title, fontsize=9)


def na_figure(path, title: str, reason: str):
    """A small PNG saying N.A. and why (stands in for a figure whose job failed)."""
    fig, ax = plt.subplots(figsize=(4, 3))
    _na_axes(ax, title, reason)
    return save_figure(fig, path)


def _load(path):
    from .mesh import load_mesh

    V, F, _ = load_mesh(path, repair=False)
    return V, F


def _record(path) -> dict:
    from .harness.records import read

    return read(path)


def search_curve_figure(record_path, out, model: str, paper_n=None):
    """Fig. 6: the objective (the reconstruction's distance quantile, ``SearchParams.quantile``)
    at each patch count the search tried, with the chosen count marked (and the paper's Table 1
    count for a model of that name)."""
    rec = _record(record_path)
    curve = [(n, h) for n, h in rec.get("search_curve") or [] if h is not None]
    chosen, final = rec.get("n_proxies"), rec.get("n_patches")
    if chosen is None:
        chosen, final = final, None
    fig, ax = plt.subplots(figsize=(5, 3.4))
    if curve:
        n, h = np.array(curve, dtype=float).T
        ax.plot(n, h, "o-", color="C0", ms=4, label="search")
        ax.set_xlabel("number of patches n")
        ax.set_ylabel("search objective (reconstruction distance\non the proxy mesh, quantile)")
        ax.grid(alpha=0.3)
    else:
        ax.text(0.5, 0.55, "no search curve recorded\n(fixed patch count or no search)",
                ha="center", va="center", transform=ax.transAxes, fontsize=9, color="0.3")
        ax.set_xlabel("number of patches n")
    if chosen is not None:
        extra = f" ({final} patches after merge/split)" if final is not None else ""
        ax.axvline(chosen, color="C3", ls="--", lw=1, label=f"chosen n = {chosen}{extra}")
    if paper_n is not None:
        ax.axvline(paper_n, color="0.5", ls=":", lw=1, label=f"paper's n = {paper_n} (its mesh)")
    if chosen is not None or paper_n is not None or curve:
        ax.legend(fontsize=7)
    ax.set_title(f"{model}: patch-count search", fontsize=10)
    return save_figure(fig, out)


def _metrics_line(rec: dict) -> str:
    if rec.get("status") == "ok" and rec.get("hausdorff") is not None:
        return f"H = {rec['hausdorff']:.4f}, RMS = {rec.get('rms', float('nan')):.4f}"
    return "N.A."


def panel_figure(mesh_path, patches_path, wire_path, recon_path, metrics_path, out, model, method,
                 label=None, closed=False):
    """Fig. 14: original, patches (per-face colours), wireframe (sharp red, others blue; its
    size above it, :func:`swfg.wireframe.size_line`) and the reconstruction, side by side.
    ``closed``: the mesh is closed and wound outward (its validation's ``outward``), so its back
    faces are not drawn (:func:`swfg.render.render_mesh`); never for the reconstruction, which
    may fold."""
    from . import wireframe as wfm
    from .io import read_patches
    from .methods import check_outputs

    label = label or method
    V, F = _load(mesh_path)
    patches = read_patches(patches_path, wire_sha256=check_outputs(wire_path))
    labels = patches["labels"]
    wf = wfm.read(wire_path)
    rec = _record(metrics_path)
    fig, axes = plt.subplots(1, 4, figsize=(14, 3.8))
    render_mesh(axes[0], V, F, title=f"{model}: original ({len(F)} triangles)", closed=closed)
    render_mesh(axes[1], V, F, face_colors=patch_colors(labels),
                title=f"{label} patches ({patches['n_patches']})", closed=closed)
    size = wfm.size_line(wfm.compute_stats(wf, V))  # beside the score (every pin is exact); from its curves
    render_mesh(axes[2], V, F, curves=wireframe_curves(wf, V),
                title=f"wireframe, {sum(c.sharp for c in wf.curves)} sharp:\n{size}",
                closed=closed)
    if rec.get("status") == "ok":
        Vr, Fr = _load(recon_path)
        render_mesh(axes[3], Vr, Fr, title=f"reconstruction: {_metrics_line(rec)}")
    else:
        _na_axes(axes[3], "reconstruction", rec.get("reason") or rec.get("status"))
    fig.tight_layout()
    return save_figure(fig, out)


def methods_figure(mesh_path, wires: dict, metrics: dict, out, model, labels=None, closed=False):
    """One panel per method: its wireframe on the mesh, with its size (curves, length, pinned
    vertices, junctions) and its reconstruction distances. ``closed``: as :func:`panel_figure`'s."""
    from . import wireframe as wfm

    labels = labels or {}
    V, F = _load(mesh_path)
    fig, axes = plt.subplots(1, len(wires), figsize=(4.2 * len(wires), 4), squeeze=False)
    for ax, (method, path) in zip(axes[0], wires.items()):
        rec = _record(metrics[method])
        lab = labels.get(method, method)
        from .io import read_json

        # a wireframe JSON has no status; a failed extraction left a failure record in its place
        wrec = read_json(path) if Path(path).stat().st_size else {"status": "failed", "reason": "empty file"}
        if wrec.get("status") == "failed":
            _na_axes(ax, lab, wrec.get("reason"))
            continue
        wf = wfm.read(path)
        size = wfm.size_line(wfm.compute_stats(wf, V))  # from its curves: a file's stats may lack it
        render_mesh(ax, V, F, curves=wireframe_curves(wf, V), title=f"{lab}: {size}\n{_metrics_line(rec)}",
                    closed=closed)
    fig.suptitle(model, fontsize=11)
    fig.tight_layout(rect=(0, 0, 1, 0.93))  # leave room for the suptitle above the titles
    return save_figure(fig, out)


def distance_bars(summary_csv, out, methods, labels=None):
    """Table 2 as grouped bars: Hausdorff and RMS per model, one colour per method, and below
    them each wireframe's size as the share of the mesh's vertices it pins. Every pinned vertex
    is reproduced exactly, so a denser wireframe can only lower the distances: the size panel
    keeps that beside the scores (the comparison at one size is ``table2_budget``). N.A. cells
    are marked on the axis instead of a bar; a wireframe without a reconstruction (``na``) still
    has a size, as in Table 2 (a failed evaluation records none)."""
    from .harness.records import NA, OK
    from .tables import cell, read_summary

    labels = labels or {}
    df = read_summary(summary_csv)
    models = sorted(df["model"].dropna().unique()) if len(df) else []
    panels = (("hausdorff", "Hausdorff (diagonal = 1)", 1.0, (OK,)),
              ("rms", "RMS (diagonal = 1)", 1.0, (OK,)),
              ("wireframe.pinned_fraction", "pinned vertices (% of the mesh's)", 100.0, (OK, NA)))
    w = max(6.0, 0.3 * len(models) * len(methods) + 2)
    fig, axes = plt.subplots(len(panels), 1, figsize=(w, 8.4), sharex=True)
    width = 0.8 / max(1, len(methods))
    x = np.arange(len(models))
    for ax, (col, name, scale, statuses) in zip(axes, panels):
        for i, m in enumerate(methods):
            vals = np.array([np.nan if (v := cell(df, model, m, col, statuses)) is None else scale * float(v)
                             for model in models])
            xs = x - 0.4 + width * (i + 0.5)
            ax.bar(xs, np.nan_to_num(vals), width, label=labels.get(m, m), color=f"C{i}")
            for xx in xs[np.isnan(vals)]:
                ax.text(xx, 0, "N.A.", rotation=90, ha="center", va="bottom", fontsize=6)
        ax.set_ylabel(name)
        ax.set_ylim(bottom=0)  # every cell N.A. would otherwise centre the axis on 0
        ax.grid(axis="y", alpha=0.3)
    axes[0].legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.005, 1))  # beside: never over a bar
    axes[-1].set_xticks(x, models, rotation=45, ha="right")
    axes[0].set_title(textwrap.fill("Reconstruction error per model and method (Table 2), with each wireframe's "
                                    "size (bottom): every pinned vertex is exact, so more pins can only lower "
                                    "the error", int(14 * w)), fontsize=10)
    fig.tight_layout()
    return save_figure(fig, out)


def _truthy(v) -> bool:
    return str(v).lower() in ("true", "1")


def ratedistortion_figure(df, out, model, methods, labels=None, tau: float = 0.02):
    """Rate-distortion of one model: Hausdorff, RMS (log-log) and, where the mesh has sharp
    ground-truth curves, sharp-curve F1 at ``tau`` against total wireframe length, one line per
    method through its sweep points (sorted by length; the swept value beside each), its
    default run marked with a star, and the sharp B-rep curves' total length as a vertical line.

    Parameters
    ----------
    df : a study summary (:func:`swfg.tables.collect_metrics` with the key columns ``method``,
        ``variant``, ``default``, ``param``, ``value``) restricted to ``model``
    """
    import matplotlib.ticker as mticker
    import pandas as pd

    labels = labels or {}
    num = lambda c: pd.to_numeric(df[c], errors="coerce") if c in df else pd.Series(np.nan, index=df.index)  # noqa: E731
    L, H, R = num("wireframe.total_length"), num("hausdorff"), num("rms")
    F1 = num(f"groundtruth.sharp.f1@{tau:g}")
    gt_len = num("groundtruth.sharp.length").dropna()
    gt_len = float(gt_len.iloc[0]) if len(gt_len) and gt_len.iloc[0] > 0 else None
    ok = (df["status"] == "ok") if "status" in df else pd.Series(False, index=df.index)
    panels = [("Hausdorff", H, True), ("RMS", R, True)]
    if gt_len is not None:
        panels.append((f"sharp-curve F1 @ τ={tau:g}", F1, False))
    fig, axes = plt.subplots(1, len(panels), figsize=(4.6 * len(panels), 3.9), squeeze=False)
    missing = []
    for ax, (name, y, log_y) in zip(axes[0], panels):
        for i, m in enumerate(methods):
            sel = (df["method"] == m) & ok & (L > 0) & y.notna() & ((y > 0) | (not log_y))
            lab = labels.get(m, m)
            if name == "Hausdorff":
                n_all = int((df["method"] == m).sum())
                if int(sel.sum()) < n_all:
                    missing.append(f"{lab}: {n_all - int(sel.sum())} of {n_all} points N.A.")
            if not sel.any():
                continue
            order = L[sel].sort_values().index
            ax.plot(L[order], y[order], "o-", color=f"C{i}", ms=3.5, lw=1.2, label=lab)
            for j in order:
                v = df.at[j, "value"] if "value" in df else None
                if v is not None and not (isinstance(v, float) and math.isnan(v)):
                    ax.annotate(f"{v:g}" if isinstance(v, (int, float)) else str(v), (L[j], y[j]),
                                textcoords="offset points", xytext=(3, 3), fontsize=5.5,
                                color=f"C{i}")
            d = [j for j in order if _truthy(df.at[j, "default"])] if "default" in df else []
            if d:
                ax.plot(L[d], y[d], "*", color=f"C{i}", ms=12, mec="k", mew=0.6,
                        label=f"{lab} default")
        if gt_len is not None:
            ax.axvline(gt_len, color="0.4", ls="--", lw=1, label="sharp B-rep length")
        ax.set_xscale("log")
        ax.xaxis.set_major_formatter(mticker.FormatStrFormatter("%g"))
        ax.xaxis.set_minor_formatter(mticker.FormatStrFormatter("%g"))
        ax.tick_params(axis="x", which="minor", labelsize=6.5)
        if log_y:
            ax.set_yscale("log")
        else:
            lo = np.nanmin(y[ok].to_numpy(dtype=float)) if ok.any() and y[ok].notna().any() else 0.0
            ax.set_ylim(max(-0.02, min(0.8, lo) - 0.05), 1.02)
        ax.set_xlabel("total wireframe length (diagonal = 1)")
        ax.set_ylabel(name)
        ax.grid(alpha=0.3, which="both")
    axes[0][0].legend(fontsize=6.5)
    title = f"{model}: error vs wireframe length along each method's sweep"
    if missing:
        title += "\n(" + "; ".join(missing) + ")"
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    return save_figure(fig, out)


def ablation_figure(df, out, p):
    """The ablation study at a glance: for every row but the full method, its change against
    the full method on each model (dots) and the median over the models (bar): H / H_full and
    length / length_full on log axes, F1 - F1_full on a linear one (:mod:`swfg.ablation`).

    Parameters
    ----------
    df : the ablation study's summary (:func:`swfg.tables.collect_metrics` with key columns)
    out : PNG path
    p : the ablation table's parameters (``rows``, ``models``, ``taus``; :func:`swfg.ablation.points`)
    """
    from . import ablation

    tau = min(float(t) for t in p.get("taus") or [0.01])
    pts = ablation.points(df, p)
    med = ablation.medians(pts, p).set_index("Variant")
    full = p["rows"][0]["label"]
    rows = [r["label"] for r in p["rows"][1:]]
    panels = [(c, how) for c, _, how in ablation.changes(tau)]
    fig, axes = plt.subplots(1, len(panels), figsize=(4.2 * len(panels), 0.42 * len(rows) + 1.6),
                             sharey=True, squeeze=False)
    y = np.arange(len(rows))[::-1]
    for ax, (col, how) in zip(axes[0], panels):
        # ratios as x / x_full (log axis, 1 = unchanged), differences as they are
        to_x = (lambda v: 1.0 + np.asarray(v, dtype=float) / 100.0) if how == "ratio" else (lambda v: np.asarray(v, dtype=float))
        lo_hi = []
        for yy, lab in zip(y, rows):
            v = to_x(_floats(pts.loc[pts["Variant"] == lab, col]))
            v = v[np.isfinite(v) & ((v > 0) | (how != "ratio"))]
            m = to_x([med.at[lab, col]])[0] if med.at[lab, col] is not None else np.nan
            base = 1.0 if how == "ratio" else 0.0
            if np.isfinite(m):
                ax.barh(yy, m - base, left=base, height=0.6, color="C0", alpha=0.35)
                ax.plot([m], [yy], "|", color="C0", ms=14, mew=2)
            ax.plot(v, np.full(len(v), yy), "o", color="k", ms=2.8, alpha=0.6)
            if not len(v):
                ax.text(base, yy, "  N.A.", va="center", fontsize=7)
            lo_hi += list(v) + ([m] if np.isfinite(m) else [])
        if how == "ratio":
            import matplotlib.ticker as mticker

            lim = 1.25
            if lo_hi:
                lim = max(lim, float(np.nanmax(np.maximum(lo_hi, 1.0 / np.clip(lo_hi, 1e-9, None)))) * 1.15)
            ax.set_xscale("log")
            ax.set_xlim(1.0 / lim, lim)
            subs = (1.0, 2.0, 5.0) if lim > 3 else (1.0, 1.2, 1.5, 2.0, 3.0, 5.0, 7.0)  # ticks inside a narrow range too
            ax.xaxis.set_major_locator(mticker.LogLocator(base=10, subs=subs))
            ax.xaxis.set_major_formatter(mticker.FuncFormatter(lambda v, _: f"{v:g}"))
            ax.xaxis.set_minor_formatter(mticker.NullFormatter())
            ax.axvline(1.0, color="0.3", lw=0.8)
            name = col.replace(" %", "").replace("Δ", "")
            ax.set_xlabel(f"{name} / {name} of {full}  (log; 1 = unchanged)")
        else:
            ax.axvline(0.0, color="0.3", lw=0.8)
            ax.set_xlabel(f"{col.replace('Δ', '')} − {col.replace('Δ', '')} of {full}")
        ax.grid(axis="x", alpha=0.3, which="both")
        ax.set_title({"ΔH %": "Hausdorff distance", "Δlength %": "wireframe length"}.get(col, "sharp-curve F1"
                     f" @ τ={tau:g}"), fontsize=9)
    axes[0][0].set_yticks(y, [textwrap.shorten(r, 40) for r in rows], fontsize=8)
    n_models = len(p["models"])
    fig.suptitle(f"What each step contributes: change against {full} per model (dots) and its "
                 f"median over {n_models} models (bar)", fontsize=9.5)
    fig.tight_layout()
    return save_figure(fig, out)


def _floats(s):
    """A Series as floats (non-numbers NaN)."""
    import pandas as pd

    return pd.to_numeric(s, errors="coerce").to_numpy(dtype=float)
