"""The ablation study (swfg.ablation, its table and figure, the variants of
swfg.harness.config.ABLATION_STEPS): medians and changes on hand-made summary rows with known
answers, N.A. with reasons, and each variant's overrides switching its step off, read off the
wireframe JSON's provenance (curve stages, per-step counts) rather than off the parameters."""
from __future__ import annotations

import json
import re

import numpy as np
import pandas as pd
import pytest
import trimesh
from shapes import box_mesh, subdivided

from swfg import ablation, methods
from swfg import wireframe as wfm
from swfg.harness import config as cfg
from swfg.mesh import normalize
from swfg.tables import ablation_table, read_summary, write_study_table

ROWS = [
    {"method": "swfg", "variant": "default", "label": "SWFG (full)", "same": [], "skipped": {}},
    {"method": "swfg", "variant": "no_merge", "label": "no merge", "same": [], "skipped": {}},
    {"method": "swfg", "variant": "no_crest", "label": "no crest", "same": ["b"], "skipped": {}},
    {"method": "swfg", "variant": "fixed_n", "label": "fixed n", "same": [], "skipped": {"c": cfg.NO_TABLE1}},
    {"method": "swfg_plus", "variant": "default", "label": "SWFG+", "same": [], "skipped": {}},
]
P = {"rows": ROWS, "models": ["a", "b", "c"], "taus": [0.02, 0.01], "meshsets": [{"type": "standins"}]}


def _row(method, variant, model, H, L, F1=None, status="ok", reason="", **extra):
    return {"study": "ablation", "method": method, "variant": variant, "model": model,
            "status": status, "reason": reason, "hausdorff": H, "rms": H / 4 if H else None,
            "groundtruth.sharp.f1@0.01": F1, "wireframe.n_curves": 10, "wireframe.total_length": L,
            "n_patches": 5, "wireframe.by_stage.crest": 2, **extra}


def summary():
    rows = [_row("swfg", "default", m, H, L, F1) for m, H, L, F1 in
            (("a", 1.0, 2.0, 0.5), ("b", 2.0, 4.0, 0.6), ("c", 3.0, 8.0, 0.9))]
    rows += [_row("swfg", "no_merge", "a", 2.0, 3.0, 0.4), _row("swfg", "no_merge", "b", 6.0, 4.0, 0.7),
             _row("swfg", "no_merge", "c", None, None, status="failed", reason="MemoryError: boom")]
    rows += [_row("swfg", "no_crest", "a", 1.5, 1.0, 0.5, **{"wireframe.by_stage.crest": 0}),
             _row("swfg", "no_crest", "c", 3.0, 8.0, 0.9, **{"wireframe.by_stage.crest": 0})]
    rows += [_row("swfg", "fixed_n", m, H, L) for m, H, L in (("a", 4.0, 1.0), ("b", 4.0, 2.0))]
    # a reconstruction that did not exist (na): its wireframe numbers count, its H does not
    rows += [_row("swfg_plus", "default", "a", None, 2.0, 0.5, status="na", reason="empty cycle"),
             _row("swfg_plus", "default", "b", 1.0, 2.0, 0.6), _row("swfg_plus", "default", "c", 3.0, 4.0, 0.9)]
    # another method of the study's summary, never shown
    rows += [_row("dihedral", "default", "a", 9.0, 9.0)]
    return pd.DataFrame(rows)


def test_points_take_each_rows_numbers_and_the_change_against_the_full_method():
    pts = ablation.points(summary(), P).set_index(["Variant", "Model"])
    assert pts.loc[("no merge", "a"), "H"] == 2.0 and pts.loc[("no merge", "b"), "ΔH %"] == pytest.approx(200.0)
    assert pts.loc[("no merge", "a"), "ΔF1"] == pytest.approx(-0.1)  # F1 at the smallest τ
    assert pts.loc[("no merge", "a"), "Δlength %"] == pytest.approx(50.0)
    # a failed point: N.A. with its reason, never a number
    c = pts.loc[("no merge", "c")]
    assert c["Status"] == "failed" and c["Reason"] == "MemoryError: boom" and pd.isna(c["H"])
    # a variant that resolves to the full method on b shows the full run, and says so
    b = pts.loc[("no crest", "b")]
    assert b["H"] == 2.0 and b["crest curves"] == 2 and "same parameters" in b["Reason"]
    assert pts.loc[("no crest", "a"), "crest curves"] == 0
    # fixed n on a model without a Table 1 count
    assert pts.loc[("fixed n", "c"), "Reason"] == cfg.NO_TABLE1 and pd.isna(pts.loc[("fixed n", "c"), "H"])
    # na: the wireframe's numbers, no distance
    a = pts.loc[("SWFG+", "a")]
    assert pd.isna(a["H"]) and a["length"] == 2.0 and a["Reason"] == "empty cycle"
    assert len(pts) == len(ROWS) * 3  # dihedral is not an ablation row


def test_medians_over_the_models_that_have_a_number():
    med = ablation.medians(ablation.points(summary(), P), P).set_index("Variant")
    assert med.loc["SWFG (full)", "H"] == 2.0 and med.loc["SWFG (full)", "length"] == 4.0
    assert med.loc["SWFG (full)", "ΔH %"] == 0.0
    nm = med.loc["no merge"]
    assert nm["H"] == 4.0 and nm["models"] == "2/3"
    assert nm["ΔH %"] == pytest.approx(150.0)  # median of +100 % and +200 %
    assert nm["Δlength %"] == pytest.approx(25.0)  # +50 % and 0 %
    assert nm["ΔF1"] == pytest.approx(0.0)  # -0.1 and +0.1
    assert med.loc["fixed n", "H"] == 4.0 and med.loc["fixed n", "models"] == "2/3"
    assert med.loc["SWFG+", "H"] == 2.0 and med.loc["SWFG+", "models"] == "2/3"  # b and c
    assert med.loc["SWFG+", "ΔH %"] == pytest.approx(-25.0)  # -50 % (b) and 0 % (c)


def test_table_writes_medians_then_every_model_in_every_format(tmp_path):
    csv = tmp_path / "summary.csv"
    summary().to_csv(csv, index=False)
    out = {f"ablation_{f}": str(tmp_path / f"ablation.{f}") for f in ("csv", "md", "tex", "html")}
    write_study_table("ablation", csv, out, P)
    t = pd.read_csv(out["ablation_csv"], comment="#", keep_default_na=False)
    assert list(t["Model"][:len(ROWS)]) == ["median"] * len(ROWS)
    assert list(t["Model"][len(ROWS):]) == ["a"] * 5 + ["b"] * 5 + ["c"] * 5
    med = t[t.Model == "median"].set_index("Variant")
    assert float(med.loc["no merge", "H"]) == 4.0 and float(med.loc["no merge", "ΔH %"]) == pytest.approx(150.0)
    assert t[(t.Variant == "no merge") & (t.Model == "c")]["H"].item() == "N.A."
    md = open(out["ablation_md"]).read()
    assert "MemoryError: boom" in md and cfg.NO_TABLE1 in md and "+150.0" in md
    assert "Ablation of SWFG&#x27;s steps" in open(out["ablation_html"]).read()
    table, fmt, caption = ablation_table(read_summary(csv), P)
    assert "ΔH %" in fmt and "median" in caption


def test_figure_draws_every_row(tmp_path):
    from swfg.figures import ablation_figure

    png = tmp_path / "ablation.png"
    ablation_figure(summary(), png, P)
    assert png.read_bytes()[:4] == b"\x89PNG" and png.stat().st_size > 20_000


# --------------------------------------------------------------------------------------------
# the variants of the study


def _config(names, meshsets=None, **ablation_cfg):
    return {"meshsets": meshsets or [{"type": "standins", "names": names}], "models": [],
            "methods": {"swfg": {"entry": "swfg.pipeline:extract", "label": "SWFG"},
                        "swfg_plus": {"entry": "swfg.pipeline:extract", "label": "SWFG+",
                                      "params": {"boundaries": {"straighten": True}}}},
            "ablation": {"method": "swfg", "compare": ["swfg_plus"], "models": [], **ablation_cfg}}


def test_fixed_n_is_the_paper_table1_count_per_stand_in_and_na_elsewhere(tmp_path):
    from swfg.paper import TABLE1_PATCHES

    vs = {v.name: v for v in cfg.ablation_variants(_config(["buckle", "gear"]))}
    assert set(vs) == set(cfg.ABLATION_STEPS)
    fixed = vs["fixed_n"]
    assert fixed.models == ("buckle", "gear")
    for m in fixed.models:
        p = cfg.method_params(_config(["buckle", "gear"]), "swfg", m, fixed.overrides_on(m))
        assert p["n_patches"] == TABLE1_PATCHES[m]
    # a folder mesh called "gear" is not the paper's gear: no fixed-n point, a reason in its row
    (tmp_path / "gear.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    folder = _config([], [{"type": "folder", "path": str(tmp_path)}])
    assert "fixed_n" not in {v.name for v in cfg.ablation_variants(folder)}
    rows = {r["variant"]: r for r in cfg.ablation_rows(folder)[1:-1]}
    assert rows["fixed_n"]["skipped"] == {"gear": cfg.NO_TABLE1} and rows["no_merge"]["skipped"] == {}
    assert [r["method"] for r in cfg.ablation_rows(folder)] == ["swfg"] * 8 + ["swfg_plus"]


def test_a_variant_equal_to_the_full_method_is_listed_as_its_run():
    c = _config(["buckle"])
    c["methods"]["swfg"]["params"] = {"patches": {"relabel": False}}  # as no_relabel
    rows = {r["variant"]: r for r in cfg.ablation_rows(c)}
    assert rows["no_relabel"]["same"] == ["buckle"] and rows["no_merge"]["same"] == []


@pytest.mark.parametrize("bad, message", [
    ({"models": ["nope"]}, "ablation.models: ['nope'] are not models of this run"),
    ({"compare": ["nope"]}, "ablation.compare: unknown method(s) ['nope']"),
    ({"method": "nope"}, "ablation.method: unknown method(s) ['nope']"),
])
def test_bad_ablation_config_is_refused_naming_the_key(bad, message):
    with pytest.raises(ValueError, match=re.escape(message)):
        cfg.ablation_variants(_config(["buckle"], **bad))


def _wire_json(V, F, config, overrides):
    """SWFG's wireframe JSON (as the workflow writes it) with the parameters the workflow
    resolves for a variant's overrides, and the final patch count."""
    p = cfg.method_params(config, "swfg", None, overrides)
    ext = methods.run("swfg.pipeline:extract", V, F, p, method="swfg")
    return json.loads(wfm.json_text(ext.wireframe)), int(ext.labels.max()) + 1


@pytest.fixture(scope="module")
def capsule():
    """A capsule at n = 8: every SWFG step acts here (alpha splits the round parts, Eq. 3 and
    Alg. 1 move faces, crest lines and their extensions reach the final wireframe)."""
    V, F = subdivided(trimesh.creation.capsule(height=0.6, radius=0.3, count=[16, 16]), 1)
    V = normalize(V)[0]
    c = _config(["buckle"])
    c["methods"]["swfg"]["params"] = {"n_patches": 8}
    return V, F, c, _wire_json(V, F, c, {})


def _stages(d):
    return {g: sum(c.get("stage") == g for c in d["curves"]) for g in ("boundary", "crest", "extension")}


@pytest.mark.parametrize("step, count", [
    ("no_relabel", "n_faces_relabelled"),
    ("no_smoothing", "n_faces_smoothed"),
    ("no_crest", "crest"),
    ("no_extension", "extension"),
])
def test_each_variant_switches_its_step_off(capsule, step, count):
    V, F, c, (full, _) = capsule
    off, _ = _wire_json(V, F, c, cfg.ABLATION_STEPS[step][1])
    measure = (lambda d: _stages(d)[count]) if count in ("crest", "extension") else (lambda d: d["stats"][count])
    assert measure(full) > 0, "the step does nothing on this shape: the test could not fail"
    assert measure(off) == 0
    if step == "no_crest":  # no crest line traced at all, so nothing to extend either
        assert off["stats"]["n_crest_lines"] == 0 and off["stats"]["n_extensions_tried"] == 0
    if step == "no_extension":
        assert off["stats"]["n_extensions_tried"] == 0 and off["stats"]["n_crest_lines"] > 0


def test_no_alpha_leaves_the_curved_patches_unsplit(capsule):
    V, F, c, (full, k_full) = capsule
    off, k_off = _wire_json(V, F, c, cfg.ABLATION_STEPS["no_alpha"][1])
    assert full["stats"]["n_patches_after_alpha"] > full["stats"]["n_patches_after_merge"]
    assert off["stats"]["n_patches_after_alpha"] == off["stats"]["n_patches_after_merge"]
    assert k_off < k_full


def test_no_merge_keeps_coplanar_patches_apart():
    V, F = box_mesh(3)
    V = normalize(V)[0]
    c = _config(["buckle"])
    c["methods"]["swfg"]["params"] = {"n_patches": 12}  # 12 proxies on a box's 6 sides
    full, k_full = _wire_json(V, F, c, {})
    off, k_off = _wire_json(V, F, c, cfg.ABLATION_STEPS["no_merge"][1])
    assert k_full == 6 and full["stats"]["n_patches_after_merge"] < full["stats"]["n_patches_vsa"]
    assert off["stats"]["n_patches_after_merge"] == off["stats"]["n_patches_vsa"]
    assert k_off >= 12 > k_full
    # the extra patch boundaries are in the wireframe: more boundary-stage curves
    assert _stages(off)["boundary"] > _stages(full)["boundary"]


def test_moved_faces_ignores_renumbering_and_counts_moves():
    from swfg.patches import moved_faces

    a = np.array([0, 0, 0, 1, 1, 2, 2, 2])
    assert moved_faces(a, np.array([5, 5, 5, 3, 3, 9, 9, 9])) == 0  # renumbered only
    assert moved_faces(a, np.array([0, 0, 1, 1, 1, 2, 2, 0])) == 2
    assert moved_faces(a, np.array([0, 0, 0, 0, 0, 2, 2, 2])) == 2  # patch 1 vanished into 0
