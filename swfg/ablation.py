"""The ablation study of SWFG's steps (issue #16): what switching one step off changes.

The workflow runs SWFG with each step of :data:`swfg.harness.config.ABLATION_STEPS` switched off
(results/ablation/swfg/{variant}/) beside the full method and the compared methods (their own
Table 2 runs) and collects them into ``results/ablation/summary.csv``. :func:`points` reads that
summary into one row per (variant, model) with the measurements, the wireframe's size and the
stats of every step (curves per stage, removed per step, patches after each patch step), and
each variant's change against the full method on the same model; :func:`medians` summarises each
variant over the models. ``swfg.tables.ablation_table`` and ``swfg.figures.ablation_figure``
show them.
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd

from .harness import records

EVAL, WIRE = "eval", "wire"

COLUMNS = (
    ("H", "hausdorff", "{:.4f}", EVAL),
    ("RMS", "rms", "{:.4f}", EVAL),
    ("sharp F1@{tau}", "groundtruth.sharp.f1@{tau}", "{:.3f}", WIRE),
    ("curves", "wireframe.n_curves", "{:.0f}", WIRE),
    ("length", "wireframe.total_length", "{:.2f}", WIRE),
    ("patches", "n_patches", "{:.0f}", WIRE),
    ("jaggedness", "wireframe.boundary_jaggedness", "{:.3f}", WIRE),
    ("n", "n_proxies", "{:.0f}", WIRE),
    ("boundary curves", "wireframe.by_stage.boundary", "{:.0f}", WIRE),
    ("crest curves", "wireframe.by_stage.crest", "{:.0f}", WIRE),
    ("extension curves", "wireframe.by_stage.extension", "{:.0f}", WIRE),
    ("crest traced", "wireframe.n_crest_lines", "{:.0f}", WIRE),
    ("crest cut: not edge paths", "wireframe.n_crest_invalid", "{:.0f}", WIRE),
    ("crest cut: beta", "wireframe.n_crest_removed_beta", "{:.0f}", WIRE),
    ("extensions joined", "wireframe.n_extensions_joined", "{:.0f}", WIRE),
    ("extensions cut: length", "wireframe.n_extensions_dropped", "{:.0f}", WIRE),
    ("chains cut: near-duplicate", "wireframe.n_chains_dropped", "{:.0f}", WIRE),
    ("VSA patches", "wireframe.n_patches_vsa", "{:.0f}", WIRE),
    ("after merge", "wireframe.n_patches_after_merge", "{:.0f}", WIRE),
    ("after alpha", "wireframe.n_patches_after_alpha", "{:.0f}", WIRE),
    ("faces relabelled", "wireframe.n_faces_relabelled", "{:.0f}", WIRE),
    ("faces smoothed", "wireframe.n_faces_smoothed", "{:.0f}", WIRE),
)
"""(column, summary column, format, kind) of every per-point number: ``eval`` numbers need a
reconstruction (status ok), ``wire`` numbers are the wireframe's (status ok or na). ``{tau}`` is
the smallest ground-truth distance threshold of the run."""

CHANGES = (("ΔH %", "H", "ratio"), ("ΔF1", "sharp F1@{tau}", "diff"), ("Δlength %", "length", "ratio"))
"""(column, of which column, how): the change of a variant against the full method on the same
model: ``ratio`` as 100 (x / x_full - 1) %, ``diff`` as x - x_full."""


def columns(tau: float) -> list[tuple]:
    """:data:`COLUMNS` with ``{tau}`` filled in."""
    return [(c.format(tau=f"{tau:g}"), s.format(tau=f"{tau:g}"), f, k) for c, s, f, k in COLUMNS]


def changes(tau: float) -> list[tuple]:
    """:data:`CHANGES` with ``{tau}`` filled in."""
    return [(c, of.format(tau=f"{tau:g}"), how) for c, of, how in CHANGES]


def _num(v):
    try:
        v = float(v)
    except (TypeError, ValueError):
        return None
    return None if math.isnan(v) else v


def points(df: pd.DataFrame, p: dict) -> pd.DataFrame:
    """One row per (ablation row, model) with every number of :func:`columns`.

    Parameters
    ----------
    df : the ablation study's summary (:func:`swfg.tables.collect_metrics` with the key columns
        ``method``, ``variant``, ``model``)
    p : ``rows`` (list of ``{"method", "variant", "label", "same": [models whose variant
        resolves to the method's own run], "skipped": {model: reason}}``, the first row the full
        method), ``models``, ``taus``

    Returns
    -------
    DataFrame with columns ``Variant``, ``Model``, ``Status``, ``Reason``, the
    :func:`columns` and the :func:`changes` against the first row on the same model
    (NaN where either side has no number).
    """
    tau = min(float(t) for t in p.get("taus") or [0.01])
    cols = columns(tau)
    out = []
    for row in p["rows"]:
        for model in p["models"]:
            r = {"Variant": row["label"], "Model": model}
            variant = "default" if model in (row.get("same") or ()) else row["variant"]
            reason = (row.get("skipped") or {}).get(model)
            hit = df[(df["method"] == row["method"]) & (df["variant"] == variant) & (df["model"] == model)]
            if reason is None and hit.empty:
                reason = "not run"
            status = records.NA if reason is not None else hit["status"].iloc[0]
            if reason is None:
                reason = hit["reason"].iloc[0] if "reason" in hit and status != records.OK else ""
                reason = "" if reason is None or (isinstance(reason, float) and math.isnan(reason)) else reason
            if variant != row["variant"] and row["variant"] != "default":
                reason = (reason + "; " if reason else "") + "same parameters as the full method: its run"
            r["Status"], r["Reason"] = status, reason
            for name, col, _, kind in cols:
                ok = (status == records.OK) if kind == EVAL else status in (records.OK, records.NA)
                r[name] = _num(hit[col].iloc[0]) if ok and not hit.empty and col in hit else None
            out.append(r)
    pts = pd.DataFrame(out, columns=["Variant", "Model", "Status", "Reason"] + [c[0] for c in cols])
    full = pts[pts["Variant"] == p["rows"][0]["label"]].set_index("Model")
    for name, of, how in changes(tau):
        base = pts["Model"].map(full[of]).astype(float)
        x = pts[of].astype(float)
        pts[name] = 100.0 * (x / base.where(base > 0) - 1.0) if how == "ratio" else x - base
    return pts


def medians(pts: pd.DataFrame, p: dict) -> pd.DataFrame:
    """One row per ablation row: the median over the models of every number of :func:`points`
    (each over the models that have it), ``models`` = how many models have an H.

    Returns
    -------
    DataFrame with columns ``Variant``, ``Model`` (``median``), ``models``, the numbers.
    """
    numbers = [c for c in pts.columns if c not in ("Variant", "Model", "Status", "Reason")]
    rows = []
    for row in p["rows"]:
        mine = pts[pts["Variant"] == row["label"]]
        r = {"Variant": row["label"], "Model": "median", "models": f"{int(mine['H'].notna().sum())}/{len(mine)}"}
        for c in numbers:
            v = pd.to_numeric(mine[c], errors="coerce").dropna()
            r[c] = float(np.median(v)) if len(v) else None
        rows.append(r)
    return pd.DataFrame(rows, columns=["Variant", "Model", "models"] + numbers)
