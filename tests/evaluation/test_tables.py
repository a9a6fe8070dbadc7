"""The Table-1 writer (fixture metrics) and the committed docs/results.md."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest

from recipe_loading import load_recipe

from pamc_torchrl.evaluation import tables
from pamc_torchrl.evaluation.tables import TableRow, results_markdown, table_values, write_results

REPO = Path(__file__).resolve().parents[2]
MAPS = ("garden", "urban_city")
ROW_NAMES = ("ours", "sv", "mv", "sv_p", "tld", "csrt", "kcf", "mil", "oracle", "gt_gate", "triangulation", "random")


def _metrics(errors: list[float], rates: list[float]) -> dict:
    return {"mean_error_deg": sum(errors) / len(errors), "success_rate": sum(rates) / len(rates),
            "per_camera": {"mean_error_deg": errors, "success_rate": rates}}


@pytest.fixture
def rows() -> list[TableRow]:
    return [
        TableRow("tld", "TLD", {"garden": _metrics([20.0, 30.0, 25.0, 25.0], [0.5, 0.7, 0.6, 0.6]),
                                "urban_city": _metrics([40.0, 20.0, 30.0, 30.0], [0.2, 0.4, 0.3, 0.3])}),
        TableRow("oracle", "Oracle", {"garden": _metrics([2.0, 4.0, 3.0, 3.0], [1.0, 0.9, 0.95, 0.95]),
                                      "urban_city": _metrics([1.0, 1.0, 1.0, 1.0], [1.0, 1.0, 1.0, 1.0])},
                 note="ground truth", reference=True),
        TableRow("ours", "Ours", unavailable="checkpoints/vision_controller.pt does not exist"),
    ]


def test_values_per_camera_mean_and_average(rows):
    v = table_values(rows[0], MAPS)
    assert v[("garden", "Cam_2")] == pytest.approx((30.0, 70.0))
    assert v[("garden", "Mean")] == pytest.approx((25.0, 60.0))
    assert v[("urban_city", "Mean")] == pytest.approx((30.0, 30.0))
    assert v[("Average", "")] == pytest.approx((27.5, 45.0))
    assert len(v) == 2 * 5 + 1


def test_markdown_layout(rows):
    md = results_markdown(rows, MAPS, title="T")
    lines = md.splitlines()
    me_header = lines.index("**Mean Error (degrees, lower is better)**")
    sr_header = lines.index("**Success Rate (%, higher is better)**")
    assert lines[me_header + 2] == "| Env | Cam id | TLD | Oracle |"
    table = lines[me_header + 4: me_header + 4 + 11]
    assert [line.split("|")[2].strip() for line in table] == (
        ["Cam_1", "Cam_2", "Cam_3", "Cam_4", "Mean"] * 2 + [""])
    assert table[0] == "| Garden | Cam_1 | **20.00** | 2.00 |"
    assert table[5].startswith("| Urban City | Cam_1 |")
    assert table[-1] == "| Average |  | **27.50** | 2.00 |"
    sr_table = lines[sr_header + 4: sr_header + 4 + 11]
    assert sr_table[4] == "|  | Mean | **60.00** | 95.00 |"
    assert "- **Ours** (`ours`): not available: checkpoints/vision_controller.pt does not exist" in lines
    assert "- **Oracle** (`oracle`): ground truth" in lines


def test_write_results_files(rows, tmp_path):
    paths = write_results(rows, tmp_path / "results", MAPS)
    assert paths["md"].read_text().startswith("# Results")
    with paths["csv"].open() as f:
        lines = list(csv.DictReader(f))
    tld_avg = [r for r in lines if r["method"] == "tld" and r["map"] == "average"]
    assert float(tld_avg[0]["mean_error_deg"]) == pytest.approx(27.5)
    assert float(tld_avg[0]["success_rate"]) == pytest.approx(0.45)
    assert [r["mean_error_deg"] for r in lines if r["method"] == "ours"] == [""]
    assert len(lines) == 2 * 11 + 1
    assert paths["png"].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_committed_results_have_every_row_and_every_configured_map():
    """docs/results.md is a full `make table` of the shipped config: every row, every test map in the two
    per-camera tables, every validation world in the two validation tables, and the release bars."""
    from omegaconf import OmegaConf

    def map_label(scenario: str) -> str:
        return tables.MAP_LABELS.get(scenario, scenario)

    cfg = OmegaConf.load(REPO / "recipes" / "conf" / "make_table.yaml")
    md = (REPO / "docs" / "results.md").read_text()
    for name in ROW_NAMES:
        assert f"(`{name}`)" in md, f"docs/results.md lacks the {name} row"
    test_part, validation_part = md.split(f"## {tables.VALIDATION_HEADING}")
    for scenario in cfg.maps:
        label = f"| {map_label(scenario)} | Cam_1 |"
        assert test_part.count(label) == 2, label  # once in the Mean Error table, once in Success Rate
    bars = validation_part.split("**Release bars")[1]
    for scenario in cfg.validation.scenarios:
        assert validation_part.split("## Per map")[0].count(f"| {map_label(scenario)} |") == 2, scenario
        assert f"| {map_label(scenario)} | validation |" in bars, scenario
    assert md.count("| Average |") == 4  # test and validation, Mean Error and Success Rate
    assert (REPO / "docs" / "results.csv").exists() and (REPO / "docs" / "results.png").exists()


def test_readme_block_is_replaced_between_the_markers(tmp_path):
    mt = load_recipe("make_table")
    readme = tmp_path / "README.md"
    readme.write_text(f"# x\n\nintro\n{mt.README_START}\nold table\n{mt.README_END}\n\nafter\n")
    results = ("# Results\n\nsettings\n\n![p](results.png)\n\n**Mean Error**\n\n| Env | Cam id | Ours | SV |\n"
               "|---|---|---:|---:|\n| Garden | Cam_1 | 1.0 | 2.0 |\n|  | Mean | 1.5 | 2.5 |\n| Average |  | 1.5 | 2.5 |\n")
    assert mt.update_readme(readme, results)
    summary = ("![p](docs/results.png)\n\n**Mean Error**\n\n| Map | Ours | SV |\n|---|---:|---:|\n| Garden | 1.5 | 2.5 |\n"
               "| Average | 1.5 | 2.5 |\n\nPer camera, with the settings and what every row is: "
               "[`docs/results.md`](docs/results.md).")
    assert readme.read_text() == f"# x\n\nintro\n{mt.README_START}\n{summary}\n{mt.README_END}\n\nafter\n"
    plain = tmp_path / "PLAIN.md"
    plain.write_text("no markers\n")
    assert not mt.update_readme(plain, "# R\n\nt\n") and plain.read_text() == "no markers\n"


def test_the_readme_shows_the_committed_table():
    mt = load_recipe("make_table")
    readme = (REPO / "README.md").read_text()
    block = readme.split(mt.README_START, 1)[1].split(mt.README_END, 1)[0].strip("\n")
    assert block == mt.readme_block((REPO / "docs" / "results.md").read_text())


def _system(err: float, rate: float, specificity: float | None = None) -> dict:
    m = _metrics([err] * 4, [rate] * 4)
    if specificity is not None:
        m["switcher"] = {"switcher_accuracy": 0.9, "switcher_recall": 0.95, "switcher_specificity": specificity,
                         "visible_fraction": 0.7}
    return m


@pytest.fixture
def split_rows() -> tuple[list[TableRow], list[TableRow]]:
    test = [TableRow("ours", "Ours", {"garden": _system(2.0, 0.99, 0.95), "atrium": _system(5.0, 0.9, 0.5)}),
            TableRow("sv", "SV", {"garden": _system(6.0, 0.8), "atrium": _system(4.0, 0.95)}),
            TableRow("gt_gate", "Ours (GT gate)", {"garden": _system(1.5, 1.0), "atrium": _system(2.0, 1.0)},
                     reference=True)]
    validation = [TableRow("ours", "Ours", {"hall": _system(3.0, 0.97, 0.92)}),
                  TableRow("sv", "SV", {"hall": _system(8.0, 0.7)})]
    return test, validation


def test_validation_is_reported_apart_with_the_switcher_and_the_release_bars(split_rows):
    test, validation = split_rows
    md = results_markdown(test, ["garden", "atrium"], validation_rows=validation, validation_maps=["hall"])
    lines = md.splitlines()
    test_at, val_at = lines.index(f"## {tables.TEST_HEADING}"), lines.index(f"## {tables.VALIDATION_HEADING}")
    assert test_at < val_at
    assert "| Hall | **3.00** | 8.00 |" in lines[val_at:]      # compact: one line per validation map
    assert not any(line.startswith("| Hall") for line in lines[:val_at])
    assert "| Garden | test | 0.900 | 0.950 | 0.950 | – | 0.700 |" in lines  # no gate figures: a dash
    assert "| Hall | validation | 0.900 | 0.950 | 0.920 | – | 0.700 |" in lines
    # garden passes every bar; atrium fails the error, success, GT-gate, SV and specificity bars;
    # hall has no GT-gate row, so its verdict is unknown even though every known bar passes
    assert "| Garden | test | yes | yes | yes | yes | yes | yes |" in lines
    assert "| Atrium | test | **no** | **no** | **no** | **no** | **no** | **no** |" in lines
    assert "| Hall | validation | yes | yes | – | yes | yes | – |" in lines


def test_the_csv_and_the_readme_keep_the_splits(split_rows, tmp_path):
    test, validation = split_rows
    paths = write_results(test, tmp_path / "r", ["garden", "atrium"], validation_rows=validation,
                          validation_maps=["hall"])
    with paths["csv"].open() as f:
        lines = list(csv.DictReader(f))
    assert {r["split"] for r in lines} == {"test", "validation"}
    hall = [r for r in lines if r["split"] == "validation" and r["method"] == "ours" and r["camera"] == "mean"]
    assert [(r["map"], float(r["mean_error_deg"])) for r in hall] == [("hall", 3.0), ("average", 3.0)]
    block = load_recipe("make_table").readme_block(paths["md"].read_text())
    assert f"### {tables.VALIDATION_HEADING}" in block and "| Hall | **3.00** | 8.00 |" in block
    assert "| Garden | **2.00** | 6.00 | 1.50 |" in block and "Cam_1" not in block


def test_make_table_refuses_a_test_map_as_validation():
    mt = load_recipe("make_table")
    with pytest.raises(ValueError, match=r"validation.scenarios=\['garden'\] is not allowed: garden is a held-out"):
        mt.make_table_config({"validation": {"scenarios": ["garden"]}})
    with pytest.raises(ValueError, match="validation.rows"):
        mt.make_table_config({"rows": [{"name": "ours", "label": "Ours"}], "validation": {"rows": ["nope"]}})
    with pytest.raises(ValueError, match="validation.epsiodes is not a setting"):
        mt.make_table_config({"validation": {"epsiodes": 3}})


def test_validation_jobs_run_on_after_a_loss_with_the_validation_seed():
    mt = load_recipe("make_table")
    cfg = mt.make_table_config({"rows": [{"name": "ours", "label": "Ours"}, {"name": "tld", "label": "TLD", "episodes": 4}],
                                "episodes": 10, "seed": 0, "validation": {"rows": ["ours"]}})
    val = mt.evaluation_command(cfg, mt.Job(cfg.rows[0], "hall", "validation"), Path("out"))
    assert {"early_termination=false", "seed=1000000", "episodes=10", "scenario=hall"} <= set(val)
    test = mt.evaluation_command(cfg, mt.Job(cfg.rows[1], "garden"), Path("out"))
    assert {"seed=0", "episodes=4", "scenario=garden"} <= set(test)
    assert not any(a.startswith("early_termination") for a in test)  # the test maps' own rule
    assert cfg.job_dir(mt.Job(cfg.rows[0], "hall", "validation")).parent.name == "validation"


def test_a_rows_own_settings_reach_its_command_and_its_resume_check():
    mt = load_recipe("make_table")
    cfg = mt.make_table_config({"rows": [{"name": "ours", "label": "Ours",
                                          "args": {"switcher_checkpoint": "checkpoints/crop_switcher.pt"}},
                                         {"name": "sv", "label": "SV"}], "validation": {"rows": ["ours"]}})
    assert "switcher_checkpoint=checkpoints/crop_switcher.pt" in mt.evaluation_command(
        cfg, mt.Job(cfg.rows[0], "garden"), Path("out"))
    assert not any(a.startswith("switcher_checkpoint") for a in mt.evaluation_command(
        cfg, mt.Job(cfg.rows[1], "garden"), Path("out")))
    assert cfg.job_settings(mt.Job(cfg.rows[0], "hall", "validation"))["switcher_checkpoint"] == \
        "checkpoints/crop_switcher.pt"  # an evaluation without it is not reused


def test_resume_reuses_an_evaluation_only_while_its_weights_are_unchanged(tmp_path):
    import json

    mt = load_recipe("make_table")
    weights = tmp_path / "vision.pt"
    weights.write_bytes(b"first weights")
    cfg = mt.make_table_config({"rows": [{"name": "ours", "label": "Ours", "requires": [str(weights)]}],
                                "runs_dir": str(tmp_path / "runs"), "validation": {"rows": ["ours"]}})
    job = mt.Job(cfg.rows[0], "garden")
    out = cfg.job_dir(job)
    out.mkdir(parents=True)
    (out / "metrics.json").write_text(json.dumps({"mean_error_deg": 1.0, "settings": cfg.job_settings(job)}))
    (out / mt.INPUTS_FILE).write_text(json.dumps(mt.input_digests(cfg.rows[0])))
    assert mt._reusable(out / "metrics.json", cfg, job)["mean_error_deg"] == 1.0
    weights.write_bytes(b"retrained weights")
    assert mt._reusable(out / "metrics.json", cfg, job) is None
    cfg.episodes += 1
    (out / mt.INPUTS_FILE).write_text(json.dumps(mt.input_digests(cfg.rows[0])))
    assert mt._reusable(out / "metrics.json", cfg, job) is None  # other settings


def test_the_hidden_steps_table_reads_the_sliver_figures_and_stays_out_of_the_readme(split_rows):
    test, validation = split_rows
    validation[0].metrics["hall"]["switcher"].update(switcher_specificity_fully_hidden=0.97,
                                                     switcher_sliver_seeing=0.4, sliver_share=0.25)
    md = results_markdown(test, ["garden", "atrium"], validation_rows=validation, validation_maps=["hall"])
    lines = md.splitlines()
    assert f"**{tables.HIDDEN_HEADING}**" in lines
    assert "| Hall | validation | 0.920 | 0.970 | 0.400 | 0.250 | – | – |" in lines  # no gate figures: dashes
    validation[0].metrics["hall"]["gate"] = {"gate_recall": 0.9, "gate_specificity": 0.93,
                                             "gate_specificity_fully_hidden": 0.99}
    md = results_markdown(test, ["garden", "atrium"], validation_rows=validation, validation_maps=["hall"])
    lines = md.splitlines()
    assert "| Hall | validation | 0.920 | 0.970 | 0.400 | 0.250 | 0.930 | 0.990 |" in lines
    assert "| Hall | validation | 0.900 | 0.950 | 0.920 | 0.930 | 0.700 |" in lines  # and in the switcher table
    assert not any(line.startswith("| Garden | test | 0.950 |") for line in lines)  # no sliver figures: left out
    block = load_recipe("make_table").readme_block(md)
    assert tables.HIDDEN_HEADING not in block and "| Hall | validation | 0.920 | 0.970" not in block
    assert f"**{tables.BARS_HEADING}**" in block  # the table after it is kept


def test_the_fresh_draw_block_takes_held_out_generators_only_and_reports_its_bars():
    mt = load_recipe("make_table")
    with pytest.raises(ValueError, match="hall is not held out"):
        mt.make_table_config({"fresh_draw": {"generators": ["wood", "hall"]}})
    with pytest.raises(ValueError, match="fresh_draw.wrlds is not a setting"):
        mt.make_table_config({"fresh_draw": {"wrlds": 3}})
    cfg = mt.make_table_config({"rows": [{"name": "ours", "label": "Ours"}], "validation": {"rows": ["ours"]},
                                "fresh_draw": {"generators": ["shop_floor", "wood"], "worlds": 4}})
    figures = {"worlds": 2, "mean_error_deg": 2.0, "success_rate": 0.99, "p90_world_error_deg": 3.0,
               "gate_recall": 0.95, "gate_specificity": 0.97, "gate_recall_<20%": 0.4, "gate_recall_20-50%": 0.8,
               "gate_recall_>50%": 0.99, "sv_mean_error_deg": 9.0, "sv_success_rate": 0.6,
               "gt_gate_mean_error_deg": 1.8, "pose_env_mean_error_deg": 1.5}
    summary = {"shop_floor": figures, "wood": {**figures, "mean_error_deg": 5.0, "gate_recall": 0.7},
               "all": {**figures, "worlds": 4, "mean_error_deg": 3.5}}
    md = mt.fresh_draw_markdown(summary, cfg, seed=3_000_123, commit="0123456789abcdef")
    assert "seed 3000123, derived from commit `0123456789`" in md
    assert "| shop_floor | 2 | 2.00 / 99.0 % | 9.00 / 60.0 % | 1.80 | 1.50 | 0.950 / 0.970 | 0.40 / 0.80 / 0.99 | 3.00 | none |" in md
    wood = next(line for line in md.splitlines() if line.startswith("| wood |"))
    assert wood.endswith("| mean_error, vs_gt_gate, vs_pose_env, gate_recall |")
    assert "| **all** | 4 | 3.50 / 99.0 %" in md and "![factor_curves](fresh_draw/factor_curves.png)" in md
    assert "Not available: boom" in mt.fresh_draw_markdown("boom", cfg, 1, "0123456789abcdef")
