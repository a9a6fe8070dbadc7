"""The Table-1 writer (fixture metrics) and the committed docs/results.md."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest

from recipe_loading import load_recipe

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


def test_committed_results_have_every_row_and_both_maps():
    md = (REPO / "docs" / "results.md").read_text()
    for name in ROW_NAMES:
        assert f"(`{name}`)" in md, f"docs/results.md lacks the {name} row"
    for label in ("| Garden | Cam_1 |", "| Urban City | Cam_1 |", "| Average |"):
        assert md.count(label) == 2, label  # once in the Mean Error table, once in Success Rate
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
