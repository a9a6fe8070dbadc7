"""The shipped switcher is what its committed command writes, and so are the previous releases kept in docs/runs:
session 24's mask switcher (docs/runs/families/mask_alone/, the shipped ensemble's first member) and the ensemble of
sessions 19-23 (docs/runs/families/four_members/). An ensemble holds what its command names: the vision file's own
switcher (unless ``own_member=false``), the learned switchers of the committed ``combine_with`` files (their
weights, in order), and the run's switcher last."""

from __future__ import annotations

import shlex
import subprocess
import sys
from pathlib import Path

import yaml

from pamc_torchrl.modules.switcher import EnsembleSwitcher, MaskSwitcher
from pamc_torchrl.training.checkpoint import file_sha256, load_switcher, load_vision_system
from recipe_loading import load_recipe
from weights import same_weights

REPO = Path(__file__).resolve().parents[2]
SHIPPED = REPO / "checkpoints/switcher.pt"
MASK_ALONE = REPO / "docs/runs/families/mask_alone/mask_switcher.pt"  # the release of session 24
ENSEMBLE = REPO / "docs/runs/families/four_members/switcher_ensemble.pt"  # the release of sessions 19-23


def _overrides(command: str) -> dict[str, str]:
    words = shlex.split(command)
    assert words[:2] == ["python", "recipes/train_switcher.py"]
    return dict(arg.split("=", 1) for arg in words[2:])


def test_the_shipped_switcher_is_its_commands_min_of_two_mask_switchers():
    manifest = yaml.safe_load((REPO / "checkpoints/switcher.yaml").read_text())
    switcher, data = load_switcher(SHIPPED, vision_checkpoint=REPO / "checkpoints/vision_controller.pt")
    settings = data["config"]
    assert isinstance(switcher, EnsembleSwitcher) and switcher.reduce == settings["combine_with_own"] == "min"
    assert [type(m) for m in switcher.members] == [MaskSwitcher, MaskSwitcher] and not switcher.training
    assert data["vision_sha256"] == file_sha256(REPO / "checkpoints/vision_controller.pt")
    # the yaml's command is the one that wrote the file: the count-loss mask switcher's run, exported as the min
    # of session 24's committed mask switcher and its own, without the vision file's own switcher
    overrides = _overrides(manifest["command"])
    assert overrides["model"] == settings["model"] == "mask" and overrides["own_member"] == "false"
    assert not settings["own_member"] and overrides["combine_with"] == "[" + ",".join(settings["combine_with"]) + "]"
    assert settings["combine_with"] == [str(MASK_ALONE.relative_to(REPO))]
    assert float(overrides["fit.count_weight"]) == settings["fit"]["count_weight"] > 0
    assert int(overrides["seed"]) == settings["seed"] == manifest["seed"]
    first, = load_recipe("train_switcher").learned_members(str(MASK_ALONE), str(REPO / "checkpoints/vision_controller.pt"))
    assert same_weights(switcher.members[0], first)
    assert [j["sha256"] for j in data["summary"]["combined_with"]] == [file_sha256(MASK_ALONE)]
    for arg in ("model=mask", "collect.views=true", f"seed={settings['seed']}", "fit.count_weight=",
                "combine_with_own=min", "own_member=false"):
        assert arg in manifest["release"]["rebuild"], arg


def test_the_session24_release_is_its_commands_mask_switcher():
    manifest = yaml.safe_load((REPO / "docs/runs/families/mask_alone/session24_release.yaml").read_text())
    switcher, data = load_switcher(MASK_ALONE, vision_checkpoint=REPO / "checkpoints/vision_controller.pt")
    settings = data["config"]
    assert isinstance(switcher, MaskSwitcher) and not switcher.training
    assert data["vision_sha256"] == file_sha256(REPO / "checkpoints/vision_controller.pt")
    # the yaml's command is the one that wrote the file (its overrides are the file's settings), and its
    # from-scratch rebuild names the same model, seed and fit
    overrides = _overrides(manifest["command"])
    assert overrides["model"] == settings["model"] == "mask" and settings["combine_with_own"] is None
    assert int(overrides["seed"]) == settings["seed"] == manifest["seed"]
    for field in ("epochs", "batch_size", "lr", "subsample"):
        assert float(overrides[f"fit.{field}"]) == float(settings["fit"][field]), field
    rebuild = manifest["release"]["rebuild"]
    for arg in ("model=mask", "collect.views=true", "collect.still_view=true", f"seed={settings['seed']}",
                f"fit.epochs={settings['fit']['epochs']}", f"fit.subsample={settings['fit']['subsample']}"):
        assert arg in rebuild, arg
    assert manifest["summary"]["best_epoch"] == data["summary"]["best_epoch"]


def test_the_session19_release_is_its_commands_ensemble_of_committed_members():
    manifest = yaml.safe_load((REPO / "docs/runs/families/four_members/session19_release.yaml").read_text())
    switcher, data = load_switcher(ENSEMBLE, vision_checkpoint=REPO / "checkpoints/vision_controller.pt")
    settings = data["config"]
    assert isinstance(switcher, EnsembleSwitcher) and switcher.reduce == settings["combine_with_own"] == "mean"
    # the yaml's command is the one that wrote the file (its overrides are the file's settings)
    overrides = _overrides(manifest["command"])
    assert overrides["combine_with"] == "[" + ",".join(settings["combine_with"]) + "]"
    assert int(overrides["seed"]) == settings["seed"] == manifest["seed"]

    _, own, _ = load_vision_system(REPO / "checkpoints/vision_controller.pt", head="own")
    learned_members = load_recipe("train_switcher").learned_members
    expected = [own] * settings.get("own_member", True) + [m for f in settings["combine_with"]
                        for m in learned_members(str(REPO / f), str(REPO / "checkpoints/vision_controller.pt"))]
    assert len(switcher.members) == len(expected) + 1  # the run's own crop switcher last
    for i, (member, source) in enumerate(zip(switcher.members, expected)):
        assert same_weights(member, source), f"member {i} is not the committed file's"
    # the committed member files are byte for byte those the export read
    for joined in data["summary"]["combined_with"]:
        assert file_sha256(REPO / joined["file"]) == joined["sha256"], joined["file"]


def test_the_session18_release_is_the_first_three_members(tmp_path):
    # docs/runs/families/room/three_members.py rebuilds session 18's release (the mean of three) from committed
    # files: the same members as session 19's four-member file's first three
    out = tmp_path / "three.pt"
    subprocess.run([sys.executable, "docs/runs/families/room/three_members.py", str(out)], cwd=REPO, check=True,
                   capture_output=True)
    three, _ = load_switcher(out)
    four, _ = load_switcher(ENSEMBLE)
    assert len(three.members) == 3
    for i, (a, b) in enumerate(zip(three.members, four.members)):
        assert same_weights(a, b), f"member {i}"
