"""The paper's tables from the workflow's metrics records (pandas), beside the paper's own numbers.

``collect_metrics`` flattens every ``results/metrics/{method}/{model}.json`` into one long table
(one row per method × model, nested keys joined by ``.``). ``write_all`` builds from it:

- ``table1_patches``  — patch count per model (paper Table 1);
- ``table2_distance`` — Hausdorff and RMS per method (paper Table 2);
- ``table3_time``     — extraction time per method, triangles, CPU %, peak memory (paper Table 3);
- ``sharp_ratio``     — sharp-segment ratio and the reconstruction it selected (paper Fig. 5);
- ``groundtruth``     — precision / recall / F1 / Chamfer against the CAD curves (beyond the paper);
- ``status``          — every job's status and, for N.A. cells, the reason;
- ``paper_table1..3`` — the paper's numbers alone (:mod:`swfg.paper`).

each as CSV (raw numbers, ``N.A.`` for missing, the note as ``#`` comment lines: read back with
``pandas.read_csv(path, comment="#")``), Markdown, LaTeX and HTML (formatted, with the note).
Every table carries the note that says what the meshes are, so a reader never takes a stand-in
number for the paper's.
"""
from __future__ import annotations

import html
import math
from pathlib import Path

import pandas as pd

from . import paper
from .harness import records
from .io import atomic_write

TABLES = ("table1_patches", "table2_distance", "table3_time", "sharp_ratio", "groundtruth",
          "status", "paper_table1", "paper_table2", "paper_table3")
TABLE_FORMATS = ("csv", "md", "tex", "html")
NA = "N.A."

NA_NOTE = ("N.A.: no number — the job failed (reason in the status table) or, as in the paper, "
           "the wireframe admits no reconstruction.")


# --------------------------------------------------------------------------------------------
# collection


def collect_metrics(paths, extract_paths=None, keys=None) -> pd.DataFrame:
    """One row per metrics record, nested dicts flattened to ``a.b`` columns (lists dropped).

    ``extract_paths`` (same order as ``paths``): the extraction records, whose status, timing
    and patch counts are added as ``extract.*`` columns — Table 3 is about the extraction and
    holds its numbers even when the evaluation of that wireframe failed. ``keys`` (same order):
    columns set on each row over the record's own (a study's method, variant, model, swept value).
    """
    rows = []
    for i, p in enumerate(paths):
        method, model = Path(p).parent.name, Path(p).name.partition(".")[0]
        row = _flatten(records.read(p))
        row.setdefault("method", method)
        row.setdefault("model", model)
        if extract_paths is not None:
            ext = records.read(extract_paths[i])
            row.update(_flatten({k: ext.get(k) for k in ("status", "timing", "stages", "n_patches",
                                                         "n_proxies", "n_faces")}, "extract."))
        if keys is not None:
            row.update(keys[i])
        rows.append(row)
    df = pd.DataFrame(rows)
    for col in ("model", "method", "status", "stage", "reason"):
        if col not in df:
            df[col] = None
    return df


def _flatten(d: dict, prefix: str = "") -> dict:
    out = {}
    for k, v in d.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(_flatten(v, key + "."))
        elif not isinstance(v, (list, tuple)):
            out[key] = v
    return out


def read_summary(path) -> pd.DataFrame:
    # only empty cells are missing: a model may well be called "NA" or "null"
    return pd.read_csv(path, keep_default_na=False, na_values=[""])


# --------------------------------------------------------------------------------------------
# helpers


def data_note(meshsets) -> str:
    """What the meshes are, for every table's note."""
    kinds = {m.get("type") for m in meshsets}
    if kinds == {"standins"}:
        what = ("Our meshes are stand-ins: parametric CAD models built by this project and named "
                "after the paper's 12 meshes, not the paper's meshes (Gao et al. 2019)")
    else:
        sets = ", ".join(m["type"] + (f" {m['path']}" if m.get("path") else "") for m in meshsets)
        what = (f"Our meshes come from the mesh sets {sets} (stand-ins where the set is 'standins'), "
                f"not the paper's meshes (Gao et al. 2019)")
    return (f"{what}. Columns marked 'paper' are the paper's own numbers for its own meshes of "
            f"that name, so the comparison is of trends, not of values. Distances are fractions "
            f"of the bounding-box diagonal. {NA_NOTE}")


def _col(df: pd.DataFrame, name: str) -> pd.Series:
    """Column ``name`` (as a Series), all-missing when the summary has no such column."""
    return df[name] if name in df else pd.Series([None] * len(df), index=df.index, dtype=object)


def cell(df, model, method, name, statuses):
    """One cell of the long table, None unless the row's status is one of ``statuses``."""
    row = df[(df["model"] == model) & (df["method"] == method)]
    if row.empty or row["status"].iloc[0] not in statuses:
        return None
    v = _col(row, name).iloc[0]
    return None if v is None or (isinstance(v, float) and math.isnan(v)) else v


def _value(df, model, method, name):
    """A measurement of (model, method): None unless its evaluation is ``ok``."""
    return cell(df, model, method, name, (records.OK,))


def _value_any(df, model, method, name):
    """A wireframe property of (model, method): also for ``na`` rows (the wireframe exists
    without a reconstruction)."""
    return cell(df, model, method, name, (records.OK, records.NA))


def _extracted(df, model, method, name):
    """A number from the extraction record of (model, method), None unless it succeeded."""
    row = df[(df["model"] == model) & (df["method"] == method)]
    if row.empty or "extract.status" not in row or row["extract.status"].iloc[0] != "ok":
        return None
    v = _col(row, f"extract.{name}").iloc[0]
    return None if v is None or (isinstance(v, float) and math.isnan(v)) else v


def _paper(table: dict, model: str, p, *keys):
    """The paper's number for a stand-in of that name (None for any other mesh: a folder mesh
    that happens to be called "vase" is not the paper's vase)."""
    if model not in p.get("standins", ()):
        return None
    v = table.get(model.lower())
    for k in keys:
        v = None if v is None else v[k] if not isinstance(v, dict) or k in v else None
    return v


# --------------------------------------------------------------------------------------------
# the tables: each returns (DataFrame of raw values, {column: format}, caption)


def table1(df, p):
    rows = []
    patch_methods = p.get("patch_methods", [])
    for model in p["models"]:
        r = {"Model": model, "Triangles": _first(df, model, "n_faces", "extract.n_faces")}
        for m in patch_methods:
            r[f"{p['labels'][m]} n"] = _extracted(df, model, m, "n_proxies")
            r[f"{p['labels'][m]} patches"] = _extracted(df, model, m, "n_patches")
        r["Patches (paper)"] = _paper(paper.TABLE1_PATCHES, model, p)
        r["Triangles (paper)"] = _paper(paper.TABLE3_TRIANGLES, model, p)
        rows.append(r)
    return (pd.DataFrame(rows), {}, "Table 1: number of patches per mesh: n is the VSA proxy "
            "count chosen by SWFG's patch-count search (or fixed in the config), as the paper's "
            "'Patches Num' (Fig. 6 searches over it); 'patches' is the count left after merging, "
            "splitting and smoothing. Beside the paper's Table 1.")


def _first(df, model, *cols):
    rows = df[(df["model"] == model)]
    for col in cols:
        vals = _col(rows, col).dropna() if len(rows) else []
        if len(vals):
            return vals.iloc[0]
    return None


COMPLEXITY = (("curves", "wireframe.n_curves", "{:d}"), ("length", "wireframe.total_length", "{:.2f}"),
              ("pinned", "wireframe.pinned_fraction", "{:.3f}"),
              ("junctions", "wireframe.n_junctions", "{:d}"))
"""The size of a wireframe beside its distances (summary column, format): number of curves,
total length (diagonal = 1), fraction of the mesh's vertices it pins, junctions (degree ≥ 3)."""

RECON_NOTE = ("The reconstruction pins every wireframe vertex at its position on the input mesh and "
              "fairs the rest of the input mesh's own connectivity (not the wireframe alone), so a "
              "denser wireframe can only lower the Hausdorff distance.")


def table2(df, p):
    rows = []
    fmt = {}
    for model in p["models"]:
        r = {"Model": model}
        for m in p["methods"]:
            lab = p["labels"][m]
            r[f"{lab} Hausdorff"] = _value(df, model, m, "hausdorff")
            r[f"{lab} RMS"] = _value(df, model, m, "rms")
            for name, col, f in COMPLEXITY:  # the wireframe exists for N.A. reconstructions too
                r[f"{lab} {name}"] = _value_any(df, model, m, col)
                fmt[f"{lab} {name}"] = f
        h, rms = _paper(paper.TABLE2, model, p, "SWFG") or (None, None)
        r["SWFG Hausdorff (paper)"], r["SWFG RMS (paper)"] = h, rms
        rows.append(r)
    out = pd.DataFrame(rows)
    fmt = {c: fmt.get(c, "{:.4f}") for c in out.columns if c != "Model"}
    fmt = {c: f for c, f in fmt.items() if f != "{:d}"}  # counts are shown as integers anyway
    return (out, fmt, "Table 2: Hausdorff and RMS distance between the surface reconstructed from "
            "each method's wireframe and the original mesh, with the wireframe's size: number of "
            "curves, total length (diagonal = 1), fraction of the mesh vertices it pins, "
            "junctions; beside the paper's SWFG column (its DFN/FASCC/FCNE columns: "
            "paper_table2). " + RECON_NOTE + " So read H with the wireframe's size, and compare "
            "methods at one size in table2_budget. Our RMS pools both directions' squared "
            "distances; the paper's RMS exceeds its Hausdorff in some cells, so it is not the "
            "RMS of the same distances. " + distance_note(df))


def distance_note(df) -> str:
    """How the distances of ``df``'s rows were measured (samples per face, cap, engine), from the
    records themselves."""
    def values(col):  # a column with N.A. rows is float: 10.0 is written 10
        return sorted({str(int(v)) if isinstance(v, float) and v.is_integer() else str(v)
                       for v in df[col].dropna()}) if col in df else []

    spf, cap, engine = values("samples_per_face"), values("max_samples"), values("distance_engine")
    return (f"Each direction: {' / '.join(spf) or '?'} seeded samples per face of the larger mesh "
            f"(at most {' / '.join(cap) or 'no cap'} per direction), each sample's exact distance "
            f"to the other surface by {' / '.join(engine) or '?'} (swfg.metrics.ENGINES).")


def table3(df, p):
    # methods whose extraction records a search stage (one reconstruction + Hausdorff per n)
    col = df["extract.stages.search_s"] if "extract.stages.search_s" in df else pd.Series(dtype=float)
    searching = set(df.loc[col.notna() & (col > 0), "method"]) if len(col) else set()
    rows = []
    for model in p["models"]:
        r = {"Model": model, "Triangles": _first(df, model, "n_faces", "extract.n_faces")}
        for m in p["methods"]:
            lab = p["labels"][m]
            r[f"{lab} time (s)"] = _extracted(df, model, m, "timing.wall_s")
            if m in searching:  # SWFG's time includes its patch-count search
                r[f"{lab} search time (s)"] = _extracted(df, model, m, "stages.search_s")
        for m in p["methods"]:
            lab = p["labels"][m]
            r[f"{lab} CPU %"] = _extracted(df, model, m, "timing.cpu_percent")
            r[f"{lab} peak memory (MB)"] = _extracted(df, model, m, "timing.peak_rss_mb")
        r["SWFG time (s) (paper)"] = _paper(paper.TABLE3_TIME, model, p, "SWFG")
        r["Triangles (paper)"] = _paper(paper.TABLE3_TRIANGLES, model, p)
        r["SWFG CPU % (paper)"] = _paper(paper.TABLE3_CPU_PERCENT, model, p)
        r["SWFG memory (MB) (paper)"] = _paper(paper.TABLE3_MEMORY_MB, model, p)
        rows.append(r)
    out = pd.DataFrame(rows)
    fmt = {c: "{:.3f}" if "time" in c else "{:.1f}" for c in out.columns
           if c not in ("Model", "Triangles", "Triangles (paper)")}
    return (out, fmt, "Table 3: extraction wall time (the extraction call only: imports and I/O "
            "excluded; for SWFG including the patch-count search, whose share is shown), our "
            "triangle counts, CPU % (CPU time / wall time of the job process, "
            "100 % = one core busy; the paper does not say what its CPU % is a share of) and peak RSS of "
            "the job process (resident shared-library pages included, which vary with the page "
            "cache; an SWFG job no longer maps numba's, 78-108 MB of them, when its kernels were compiled "
            "ahead of time), beside the paper's Table 3 "
            "for SWFG (other methods: paper_table3). "
            "Timings are from a shared 2-core machine and indicative only.")


def sharp_ratio(df, p):
    rows = []
    for model in p["models"]:
        r = {"Model": model}
        for m in p["methods"]:
            lab = p["labels"][m]
            r[f"{lab} sharp ratio"] = _value_any(df, model, m, "sharp_ratio")
            r[f"{lab} reconstruction"] = _value_any(df, model, m, "recon_method")
        rows.append(r)
    out = pd.DataFrame(rows)
    fmt = {c: "{:.3f}" for c in out.columns if c.endswith("ratio")}
    return (out, fmt, f"Sharp-segment ratio (sharp curves / all curves) per wireframe and the "
            f"reconstruction it selects (< {p.get('sharp_ratio_threshold', 0.3)} → smooth, "
            f"otherwise cycles; paper §3.3.1, Fig. 5).")


def groundtruth(df, p):
    rows = []
    taus = [float(t) for t in p.get("taus", (0.01, 0.02))]
    for model in p["models"]:
        for m in p["methods"]:
            r = {"Model": model, "Method": p["labels"][m]}
            for subset in ("sharp", "all"):
                for tau in taus:
                    for k, lab in (("precision", "P"), ("recall", "R"), ("f1", "F1")):
                        r[f"{subset} {lab}@{tau:g}"] = _value_any(df, model, m,
                                                                  f"groundtruth.{subset}.{k}@{tau:g}")
                r[f"{subset} Chamfer"] = _value_any(df, model, m, f"groundtruth.{subset}.chamfer")
            rows.append(r)
    out = pd.DataFrame(rows)
    fmt = {c: "{:.3f}" if "Chamfer" not in c else "{:.4f}" for c in out.columns
           if c not in ("Model", "Method")}
    return (out, fmt, "Feature-curve precision (P), recall (R) and F1 of each wireframe against "
            "the CAD model's B-rep curves, at distance thresholds τ (fractions of the diagonal), "
            "for the sharp curves and for all non-seam curves, and the Chamfer distance; "
            "N.A. also where the mesh came without CAD ground truth. Not in the paper.")


def status(df, p):
    cols = {"Model": "model", "Method": "method", "Status": "status", "Stage": "stage",
            "Reason": "reason"}
    # object columns throughout: pandas reads an all-empty column back as float64, which would
    # refuse the "" written below (every model ok)
    out = pd.DataFrame({k: _col(df, v).astype(object) for k, v in cols.items()})
    out["Method"] = out["Method"].map(lambda m: p["labels"].get(m, m))
    # a propagated failure names the stage where it happened (its "origin")
    origin = _col(df, "origin").astype(object)
    out["Stage"] = origin.where(origin.notna(), out["Stage"])
    out["Stage"] = out["Stage"].where(out["Status"] == records.FAILED, "")
    out["Reason"] = out["Reason"].where((out["Status"] != records.OK) & out["Reason"].notna(), "")
    return (out.sort_values(["Model", "Method"]).reset_index(drop=True), {},
            "Status of every (model, method) evaluation: ok; na (the wireframe admits no "
            "reconstruction, reason given); failed, with the stage where the failure happened "
            "(mesh, extract or evaluate; later stages of that model are skipped) and the reason.")


def paper_table1(df, p):
    out = pd.DataFrame({"Mesh": list(paper.TABLE1_PATCHES),
                        "Patches (paper)": list(paper.TABLE1_PATCHES.values())})
    return out, {}, "The paper's Table 1 as published: SWFG patch count per mesh (its meshes)."


def paper_table2(df, p):
    rows = []
    for model, by in paper.TABLE2.items():
        r = {"Mesh": model}
        for m in paper.METHODS:
            r[f"{m} Hausdorff (paper)"], r[f"{m} RMS (paper)"] = by[m]
        rows.append(r)
    out = pd.DataFrame(rows)
    return (out, {c: "{:.4f}" for c in out.columns if c != "Mesh"},
            "The paper's Table 2 as published: Hausdorff and RMS of reconstructions from DFN, "
            "FASCC, FCNE and SWFG wireframes on its meshes (N.A. as published).")


def paper_table3(df, p):
    rows = []
    for model, by in paper.TABLE3_TIME.items():
        r = {"Mesh": model, **{f"{m} time (s) (paper)": by[m] for m in paper.METHODS}}
        r["Triangles (paper)"] = paper.TABLE3_TRIANGLES[model]
        r["SWFG CPU % (paper)"] = paper.TABLE3_CPU_PERCENT[model]
        r["SWFG memory (MB) (paper)"] = paper.TABLE3_MEMORY_MB[model]
        rows.append(r)
    out = pd.DataFrame(rows)
    fmt = {c: "{:.4f}" for c in out.columns if "time" in c}
    fmt.update({"SWFG CPU % (paper)": "{:.1f}", "SWFG memory (MB) (paper)": "{:.1f}"})
    return (out, fmt, "The paper's Table 3 as published: running time per method (s), triangle "
            "count, and SWFG's CPU and memory use, on its meshes and machine.")


BUILDERS = {"table1_patches": table1, "table2_distance": table2, "table3_time": table3,
            "sharp_ratio": sharp_ratio, "groundtruth": groundtruth, "status": status,
            "paper_table1": paper_table1, "paper_table2": paper_table2,
            "paper_table3": paper_table3}
assert tuple(BUILDERS) == TABLES


# --------------------------------------------------------------------------------------------
# writing


def formatted(df: pd.DataFrame, fmt: dict) -> pd.DataFrame:
    """Strings for display: numbers by ``fmt`` (ints plain), missing as ``N.A.``."""
    def cell(v, f):
        if v is None or v is pd.NA or (isinstance(v, float) and math.isnan(v)):
            return NA
        if isinstance(v, bool) or isinstance(v, str):
            return str(v)
        if f and isinstance(v, (int, float)):
            return f.format(v)
        if isinstance(v, float) and v.is_integer():
            return str(int(v))
        return str(v)

    return pd.DataFrame({c: [cell(v, fmt.get(c)) for v in df[c]] for c in df.columns})


def _integer_columns(df: pd.DataFrame) -> pd.DataFrame:
    """Counts read back as floats (missing cells make pandas use float) → nullable ints."""
    df = df.copy()
    for c in df.columns:
        col = pd.to_numeric(df[c], errors="coerce") if df[c].dtype == object else df[c]
        vals = col.dropna()
        if (len(vals) and len(vals) == df[c].notna().sum() and pd.api.types.is_numeric_dtype(col)
                and not pd.api.types.is_bool_dtype(col) and (vals == vals.round()).all()
                and not fmt_is_float(c)):
            df[c] = col.astype("Int64")
    return df


def fmt_is_float(column: str) -> bool:
    """Columns that hold measurements (never shown as integers even when whole)."""
    return any(k in column for k in ("Hausdorff", "RMS", "time", "CPU", "memory", "ratio",
                                     "P@", "R@", "F1@", "Chamfer", "length", "pinned", " H",
                                     "Budget", "jaggedness", "Δ"))


def write_table(df: pd.DataFrame, fmt: dict, caption: str, note: str, paths: dict) -> None:
    """Write one table in every format in ``paths`` (``{"csv": path, "md": ..., ...}``)."""
    df = _integer_columns(df)
    shown = formatted(df, fmt)
    if "csv" in paths:
        head = "".join(f"# {line}\n" for line in (caption, note))
        atomic_write(paths["csv"], head + df.to_csv(index=False, na_rep=NA))
    if "md" in paths:
        atomic_write(paths["md"], f"**{caption}**\n\n{shown.to_markdown(index=False)}\n\n"
                                  f"*{note}*\n")
    if "tex" in paths:
        atomic_write(paths["tex"], shown.to_latex(index=False, caption=f"{caption} {note}",
                                                  escape=True))
    if "html" in paths:
        body = shown.to_html(index=False, border=0, classes="swfg-table", escape=True)
        atomic_write(paths["html"], _HTML.format(caption=html.escape(caption),
                                                 note=html.escape(note), body=body))


_HTML = """<!DOCTYPE html>
<html><head><meta charset="utf-8"><style>
body {{ font-family: sans-serif; font-size: 13px; }}
table.swfg-table {{ border-collapse: collapse; }}
table.swfg-table th, table.swfg-table td {{ padding: 2px 8px; text-align: right; }}
table.swfg-table tr:nth-child(even) {{ background: #f3f3f3; }}
</style></head><body>
<p><b>{caption}</b></p>
{body}
<p><i>{note}</i></p>
</body></html>
"""


# --------------------------------------------------------------------------------------------
# the budget-matched Table 2 (from a sweep study's summary: results/sweeps/summary.csv)


def table2_budget(df, p):
    """Every method's Hausdorff and RMS at one wireframe-length budget per model, read off its
    own sweep (:mod:`swfg.ratedistortion`), the best method per model, and a summary row."""
    from . import ratedistortion as rd

    ok = df[df["status"] == records.OK] if len(df) else df
    have = df[df["status"].isin((records.OK, records.NA))] if len(df) else df
    rows, best_count, matched = [], {m: 0 for m in p["methods"]}, []
    for model in p["models"]:
        mine = have[have["model"] == model]
        gt = pd.to_numeric(_col(mine, "groundtruth.sharp.length"), errors="coerce").dropna()
        dflt = mine[_col(mine, "default").astype(str).isin(("True", "true", "1"))]
        sweeps = {}
        for m in p["methods"]:
            pts = ok[(ok["model"] == model) & (ok["method"] == m)]
            sweeps[m] = (pd.to_numeric(_col(pts, "wireframe.total_length"), errors="coerce"),
                         pd.to_numeric(_col(pts, "hausdorff"), errors="coerce"),
                         pd.to_numeric(_col(pts, "rms"), errors="coerce"))
        B, goal, rule = rd.budget(gt.iloc[0] if len(gt) else None,
                                  pd.to_numeric(_col(dflt, "wireframe.total_length"), errors="coerce"),
                                  [rd.swept_range(L, H) for L, H, _ in sweeps.values()])
        r = {"Model": model, "Target": goal, "Budget": B, "Budget rule": rule}
        hs = {}
        for m in p["methods"]:
            L, H, R = sweeps[m]
            lab = p["labels"][m]
            hs[m] = rd.at_budget(L, H, B)
            r[f"{lab} H"] = hs[m]
            r[f"{lab} RMS"] = rd.at_budget(L, R, B)
            r[f"{lab} points"] = int(((L > 0) & (H > 0)).sum())  # NaN compares False
        numbers = {m: h for m, h in hs.items() if h is not None}
        for m in p["methods"]:
            # "best" needs a rival: with fewer than two numbers the cell is N.A.; ties all count
            r[f"{p['labels'][m]} best"] = (int(numbers.get(m) == min(numbers.values()))
                                           if len(numbers) >= 2 else None)
            best_count[m] += r[f"{p['labels'][m]} best"] or 0
        rows.append((r, numbers))
    # the geometric means are over one common set of models: those where every method with a
    # number anywhere has one (a method N.A. on every model would otherwise leave no model)
    scored = {m for _, numbers in rows for m in numbers}
    matched = [r for r, numbers in rows if scored and scored <= set(numbers)]
    rows = [r for r, _ in rows]
    summ = {"Model": f"summary ({len(matched)} models with every H)", "Target": None, "Budget": None,
            "Budget rule": "best: count; H, RMS: geometric mean"}
    for m in p["methods"]:
        lab = p["labels"][m]
        summ[f"{lab} H"] = rd.geometric_mean([r[f"{lab} H"] for r in matched])
        summ[f"{lab} RMS"] = rd.geometric_mean([r[f"{lab} RMS"] for r in matched])
        summ[f"{lab} points"] = None
        summ[f"{lab} best"] = best_count[m]
    out = pd.DataFrame(rows + [summ])
    fmt = {c: "{:.4f}" for c in out.columns if c.endswith((" H", " RMS"))}
    fmt["Budget"] = fmt["Target"] = "{:.3f}"
    return (out, fmt, "Table 2 at a matched wireframe budget: for each model one common total "
            "wireframe length (Budget, diagonal = 1). Its Target is the total length of the CAD "
            "model's sharp B-rep curves where ground truth has some, else the median of the "
            "methods' default wireframe lengths; where fewer sweeps cover the Target than cover "
            "some other length, the Budget is the nearest length (in log) that the most sweeps "
            "cover (rule 'moved to the nearest length k of m sweeps cover'; with a range all sweeps "
            "share, its nearest end), so that as many methods as possible are read off their own "
            "measurements. Each method's Hausdorff (H) and RMS at that length are read off its "
            "own rate-distortion sweep (its default run included; 'points': how many of them "
            "reconstructed): on the sweep's monotone lower envelope (the points no shorter point "
            "beats), linear in log(length)-log(error) between envelope points. A budget outside a "
            "method's swept lengths is N.A. (no extrapolation). 'best' is 1 for the lowest H of a "
            "model (ties all count; N.A. with fewer than two numbers); the summary row counts them "
            "and gives the geometric mean of H and RMS over the models where every method has a "
            "number (methods without any number left out of that rule). "
            + RECON_NOTE + " " + distance_note(df))


def write_study_table(name: str, summary_csv, outputs: dict, params: dict) -> None:
    """Write the table ``name`` of :data:`STUDY_TABLES`, built from a study's summary CSV, in
    every format named in ``outputs`` (keys ``{name}_{fmt}``)."""
    table, fmt, caption = STUDY_TABLES[name](read_summary(summary_csv), params)
    paths = {f: outputs[f"{name}_{f}"] for f in TABLE_FORMATS if f"{name}_{f}" in outputs}
    write_table(table, fmt, caption, data_note(params["meshsets"]), paths)


# --------------------------------------------------------------------------------------------
# the ablation of SWFG's steps (from results/ablation/summary.csv; swfg.ablation)


def ablation_table(df, p):
    """Per ablation row (full method, each step switched off, compared methods) the medians over
    the models and the change against the full method, then every (model, row) point: H, RMS,
    sharp F1, the wireframe's size, boundary jaggedness and every step's counts
    (:mod:`swfg.ablation`)."""
    from . import ablation

    tau = min(float(t) for t in p.get("taus") or [0.01])
    pts = ablation.points(df, p)
    med = ablation.medians(pts, p)
    pts = pts.sort_values("Model", kind="stable")  # the rows of one model together, in row order
    out = pd.concat([med, pts], ignore_index=True)
    lead = ["Variant", "Model", "models", "Status", "Reason"]
    out = out[lead + [c for c in out.columns if c not in lead]]
    out[lead[2:]] = out[lead[2:]].astype(object).where(out[lead[2:]].notna(), "")  # not numbers: no N.A.
    fmt = {c: f for c, _, f, _ in ablation.columns(tau)}
    fmt.update({c: "{:+.1f}" if how == "ratio" else "{:+.3f}" for c, _, how in ablation.changes(tau)})
    full = p["rows"][0]["label"]
    return (out, fmt, f"Ablation of SWFG's steps: each row switches one step off through its "
            f"parameters (swfg.harness.config.ABLATION_STEPS) and is extracted and evaluated "
            f"exactly as Table 2 (same reconstruction rule, sampling and seeds); the compared "
            f"methods are their own Table 2 runs. First one row per variant: medians over the "
            f"models (each number over the models that have it; 'models': how many have an H), "
            f"ΔH % and Δlength % the median over models of 100 (x / x_full - 1) against "
            f"'{full}' on the same model, ΔF1 the median of F1 - F1_full; then every model. "
            f"H, RMS: distances of the reconstruction (diagonal = 1); sharp F1@{tau:g}: the sharp "
            f"curves against the CAD model's sharp B-rep curves at τ = {tau:g} (N.A. without "
            f"CAD ground truth); curves, length (diagonal = 1), patches (after smoothing), "
            f"jaggedness (median over non-sharp boundary curves of length / length after "
            f"Laplacian smoothing; 1 = straight), n (VSA proxies: chosen by the search or "
            f"fixed); the final curves per stage that made them (boundary / crest / "
            f"extension), the crest lines traced and cut (not mesh-edge paths, β filter), "
            f"extensions joined and cut (length cap), chains cut as near-duplicates in the "
            f"merge, the patch count after VSA, the coplanar merge and the alpha separation, "
            f"the faces moved by Eq. 3 relabelling and by Alg. 1 smoothing. fixed n is N.A. "
            f"on models without a paper Table 1 count. " + RECON_NOTE)


STUDY_TABLES = {"table2_budget": table2_budget, "ablation": ablation_table}
"""Tables built from a study's summary (``results/{study}/summary.csv``), by name."""


def build_all(df: pd.DataFrame, params: dict) -> dict:
    """``{name: (DataFrame, fmt, caption)}`` for every table in :data:`TABLES`."""
    return {name: BUILDERS[name](df, params) for name in TABLES}


def write_all(summary_csv, outputs: dict, params: dict) -> None:
    """Build every table from the summary CSV and write the files named in ``outputs``
    (keys ``{table}_{fmt}``, as the workflow's tables rule declares them)."""
    df = read_summary(summary_csv)
    note = data_note(params["meshsets"])
    for name, (table, fmt, caption) in build_all(df, params).items():
        paths = {f: outputs[f"{name}_{f}"] for f in TABLE_FORMATS if f"{name}_{f}" in outputs}
        write_table(table, fmt, caption, note, paths)
