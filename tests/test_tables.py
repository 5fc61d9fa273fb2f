"""Tables from metrics records: our numbers, N.A. for failed/N.A. cells, the paper's numbers
beside them, and the stand-in note in every format."""
from __future__ import annotations

import math

import pandas as pd
import pytest

from swfg import paper, tables
from swfg.io import write_json

METHODS = ["swfg", "dihedral"]
LABELS = {"swfg": "SWFG", "dihedral": "Dihedral"}


def _ok(model, method, h, rms, wall, n_proxies=None, n_patches=None):
    return {"status": "ok", "stage": "evaluate", "model": model, "method": method,
            "n_faces": 1000, "n_patches": n_patches, "n_proxies": n_proxies,
            "extraction": {"wall_s": wall, "cpu_s": wall, "cpu_percent": 99.0, "peak_rss_mb": 150.0},
            "wireframe": {"n_curves": 12, "sharp_ratio": 1.0},
            "hausdorff": h, "rms": rms, "recon_method": "cycles", "sharp_ratio": 0.5,
            "groundtruth": {"sharp": {"precision@0.01": 0.9, "recall@0.01": 0.8, "f1@0.01": 0.847,
                                      "chamfer": 0.001},
                            "all": {"precision@0.01": 0.7, "recall@0.01": 0.6, "f1@0.01": 0.646,
                                    "chamfer": 0.002}}}


@pytest.fixture
def summary(tmp_path):
    recs = {
        ("gear", "swfg"): _ok("gear", "swfg", 0.0123, 0.0045, 1.25, n_proxies=43, n_patches=40),
        ("gear", "dihedral"): _ok("gear", "dihedral", 0.0456, 0.0089, 0.05),
        ("vase", "swfg"): {"status": "failed", "stage": "upstream", "origin": "mesh",
                           "reason": "mesh failed: MeshError: vase.obj: empty file",
                           "model": "vase", "method": "swfg"},
        ("vase", "dihedral"): {**_ok("vase", "dihedral", None, None, 0.02), "status": "na",
                               "reason": "a surface component has no wireframe vertex"},
    }
    paths, ext_paths = [], []
    for (model, method), rec in recs.items():
        p = tmp_path / "metrics" / method / f"{model}.json"
        write_json(p, rec)
        paths.append(p)
        e = tmp_path / "wireframes" / method / f"{model}.record.json"
        write_json(e, {k: rec.get(k) for k in ("status", "n_faces", "n_patches", "n_proxies")}
                   | {"timing": rec.get("extraction"), "status": "failed" if model == "vase" and
                      method == "swfg" else "ok"})
        ext_paths.append(e)
    # evaluation failed after a successful extraction: Table 3 still has the extraction time
    write_json(paths[1], {"status": "failed", "stage": "evaluate", "reason": "timeout",
                          "model": "gear", "method": "dihedral"})
    df = tables.collect_metrics(paths, ext_paths)
    out = tmp_path / "summary.csv"
    out.write_text(df.to_csv(index=False))
    return out


@pytest.fixture
def written(summary, tmp_path):
    outputs = {f"{n}_{f}": str(tmp_path / "tables" / f"{n}.{f}")
               for n in tables.TABLES for f in tables.TABLE_FORMATS}
    params = {"methods": METHODS, "labels": LABELS, "patch_methods": ["swfg"],
              "meshsets": [{"type": "standins"}], "models": ["gear", "vase"], "standins": ["gear", "vase"], "taus": [0.01],
              "sharp_ratio_threshold": 0.3}
    tables.write_all(summary, outputs, params)
    return tmp_path / "tables"


def _csv(path):
    return pd.read_csv(path, comment="#", keep_default_na=False).set_index(
        "Model" if "Model" in pd.read_csv(path, comment="#", nrows=0).columns else "Mesh")


def test_table2_has_our_numbers_and_na(written):
    t = _csv(written / "table2_distance.csv")
    assert float(t.loc["gear", "SWFG Hausdorff"]) == pytest.approx(0.0123)
    assert t.loc["gear", "Dihedral RMS"] == "N.A."         # its evaluation failed
    assert t.loc["vase", "SWFG Hausdorff"] == "N.A."       # failed job
    assert t.loc["vase", "Dihedral Hausdorff"] == "N.A."   # no reconstruction (paper's N.A.)
    # the paper's numbers beside ours, labelled as the paper's
    assert float(t.loc["gear", "SWFG Hausdorff (paper)"]) == pytest.approx(0.0161)
    assert float(t.loc["vase", "SWFG RMS (paper)"]) == pytest.approx(0.0883)


def test_table1_and_table3(written):
    t1 = _csv(written / "table1_patches.csv")
    assert int(t1.loc["gear", "SWFG n"]) == 43 and int(t1.loc["gear", "SWFG patches"]) == 40
    assert int(t1.loc["gear", "Patches (paper)"]) == 43 and t1.loc["vase", "SWFG n"] == "N.A."
    t3 = _csv(written / "table3_time.csv")
    assert float(t3.loc["gear", "SWFG time (s)"]) == pytest.approx(1.25)
    # an N.A. reconstruction still has its extraction time; a failed job has none
    assert float(t3.loc["vase", "Dihedral time (s)"]) == pytest.approx(0.02)
    assert t3.loc["vase", "SWFG time (s)"] == "N.A."
    assert float(t3.loc["gear", "Dihedral time (s)"]) == pytest.approx(0.05)  # evaluation failed
    assert int(t3.loc["gear", "Triangles (paper)"]) == 29596


def test_status_groundtruth_sharp_ratio(written):
    st = pd.read_csv(written / "status.csv", comment="#", keep_default_na=False)
    row = st[(st.Model == "vase") & (st.Method == "SWFG")].iloc[0]
    assert row.Status == "failed" and row.Stage == "mesh" and "empty file" in row.Reason
    gt = pd.read_csv(written / "groundtruth.csv", comment="#", keep_default_na=False)
    g = gt[(gt.Model == "gear") & (gt.Method == "SWFG")].iloc[0]
    assert float(g["sharp F1@0.01"]) == pytest.approx(0.847)
    assert float(g["all R@0.01"]) == pytest.approx(0.6)
    sr = _csv(written / "sharp_ratio.csv")
    assert sr.loc["gear", "SWFG reconstruction"] == "cycles"


def test_every_format_carries_the_standin_note(written):
    for name in tables.TABLES:
        for fmt in tables.TABLE_FORMATS:
            text = (written / f"{name}.{fmt}").read_text()
            assert "stand-ins" in text, (name, fmt)
    md = (written / "table2_distance.md").read_text()
    assert "| gear" in md and "0.0123" in md and "N.A." in md
    tex = (written / "table2_distance.tex").read_text()
    assert "\\begin{tabular}" in tex and "0.0123" in tex
    assert "<table" in (written / "table2_distance.html").read_text()


def test_folder_note_is_not_called_standins():
    note = tables.data_note([{"type": "folder", "path": "/data/hexme"}])
    assert "/data/hexme" in note and "not the paper's meshes" in note


def test_paper_tables_typed_in_consistently():
    from swfg.datasets import PAPER_TRIANGLES

    for table in (paper.TABLE1_PATCHES, paper.TABLE2, paper.TABLE3_TIME, paper.TABLE3_TRIANGLES,
                  paper.TABLE3_CPU_PERCENT, paper.TABLE3_MEMORY_MB):
        assert tuple(table) == paper.MODELS
    # two independent transcriptions of Table 3's triangle counts agree
    assert paper.TABLE3_TRIANGLES == PAPER_TRIANGLES
    # spot checks against the paper's text
    assert paper.TABLE2["latch"]["SWFG"] == (0.0197, 0.0209)
    assert paper.TABLE2["mixer"]["FCNE"] == (None, None)
    assert paper.TABLE3_TIME["roller"]["SWFG"] == 5.6732
    # N.A. pattern: SWFG never N.A. in the paper; a Hausdorff is N.A. iff its RMS is
    for by in paper.TABLE2.values():
        assert None not in by["SWFG"]
        assert all((h is None) == (r is None) for h, r in by.values())
    # a method N.A. in Table 3 is N.A. in Table 2 too
    for model, by in paper.TABLE3_TIME.items():
        for m, t in by.items():
            if t is None:
                assert paper.TABLE2[model][m] == (None, None), (model, m)


def test_formatted_marks_missing_as_na():
    df = pd.DataFrame({"a": [1.23456, None, math.nan], "b": ["x", None, "z"]})
    f = tables.formatted(df, {"a": "{:.2f}"})
    assert f["a"].tolist() == ["1.23", "N.A.", "N.A."]
    assert f["b"].tolist() == ["x", "N.A.", "z"]


@pytest.mark.parametrize("statuses", [("ok", "ok"), ("na", "na"), ("failed", "failed"), ("ok", "failed")])
def test_tables_job_for_every_mix_of_statuses(tmp_path, statuses):
    """The real tables job on a summary written by the real collect job, for runs where every
    cell is ok (the reason column all empty: pandas reads it back as float64), all N.A., all
    failed and mixed; paper columns only for stand-in models."""
    from swfg.harness import jobs
    from swfg.tables import TABLE_FORMATS, TABLES

    metrics, extracts = [], []
    for model, status in zip(("gear", "part"), statuses):
        m = tmp_path / "metrics" / "swfg" / f"{model}.json"
        e = tmp_path / "wireframes" / "swfg" / f"{model}.record.json"
        rec = {"status": status, "stage": "evaluate", "reason": "" if status == "ok" else "why",
               "model": model, "method": "swfg", "n_faces": 100,
               **({"hausdorff": 0.01, "rms": 0.001} if status == "ok" else {})}
        write_json(m, rec)
        write_json(e, {"status": "ok" if status != "failed" else "failed", "stage": "extract",
                       "reason": "", "n_patches": 5, "n_proxies": 6, "n_faces": 100,
                       "timing": {"wall_s": 1.0, "cpu_s": 1.0, "cpu_percent": 100.0, "peak_rss_mb": 10.0}})
        metrics.append(str(m))
        extracts.append(str(e))
    summary = tmp_path / "summary.csv"
    jobs.collect({"input": {"metrics": metrics, "extract_records": extracts}, "output": {"summary": str(summary)}})
    outputs = {f"{n}_{f}": str(tmp_path / "tables" / f"{n}.{f}") for n in TABLES for f in TABLE_FORMATS}
    params = {"methods": ["swfg"], "patch_methods": ["swfg"], "labels": {"swfg": "SWFG"},
              "meshsets": [{"type": "standins"}, {"type": "folder", "path": "/x"}],
              "models": ["gear", "part"], "standins": ["gear"], "taus": [0.01]}
    jobs.tables({"input": {"summary": str(summary)}, "output": outputs, "params": params})
    st = pd.read_csv(outputs["status_csv"], comment="#", keep_default_na=False).set_index("Model")
    for model, status in zip(("gear", "part"), statuses):
        assert st.loc[model, "Status"] == status
        assert st.loc[model, "Reason"] == ("" if status == "ok" else "why")
    t1 = pd.read_csv(outputs["table1_patches_csv"], comment="#", keep_default_na=False).set_index("Model")
    assert t1.loc["gear", "Patches (paper)"] == "43" and t1.loc["part", "Patches (paper)"] == "N.A."


def test_distance_note_says_how_the_records_were_measured():
    """The Table 2 and table2_budget captions state the sampling and the distance engine as the
    records give them (both engines named when a table mixes them)."""
    df = pd.DataFrame({"samples_per_face": [10, 10, None], "max_samples": [3_000_000, 3_000_000, None],
                       "distance_engine": ["libigl", "meshlab", None]})
    note = tables.distance_note(df)
    assert "10 seeded samples per face" in note and "at most 3000000" in note
    assert "libigl / meshlab" in note
    assert "by libigl (" in tables.distance_note(df.iloc[:1])
