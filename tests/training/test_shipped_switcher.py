"""The shipped switcher is what its committed command writes, and so is its first member: release 0.8's mask
switcher (checkpoints/members/mask_switcher.pt; its release yaml is docs/runs/families/mask_alone/). An ensemble
holds what its command names: the vision file's own switcher (unless ``own_member=false``), the learned switchers
of the committed ``combine_with`` files (their weights, in order), and the run's switcher last. The earlier
releases' switcher files are not kept: their study folders name the commands that rebuild them."""

from __future__ import annotations

import shlex
from pathlib import Path

import yaml

from pamc_torchrl.modules.switchers import EnsembleSwitcher, MaskSwitcher
from pamc_torchrl.training.checkpoint import file_sha256, load_switcher
from recipe_loading import load_recipe
from weights import same_weights

REPO = Path(__file__).resolve().parents[2]
SHIPPED = REPO / "checkpoints/switcher.pt"
MEMBER = REPO / "checkpoints/members/mask_switcher.pt"  # release 0.8's switcher, the shipped ensemble's member 0
VISION = REPO / "checkpoints/vision_controller.pt"


def _overrides(command: str) -> dict[str, str]:
    words = shlex.split(command)
    assert words[:2] == ["python", "recipes/train_switcher.py"]
    return dict(arg.split("=", 1) for arg in words[2:])


def test_the_shipped_switcher_is_its_commands_min_of_two_mask_switchers():
    manifest = yaml.safe_load((REPO / "checkpoints/switcher.yaml").read_text())
    switcher, data = load_switcher(SHIPPED, vision_checkpoint=VISION)
    settings = data["config"]
    assert isinstance(switcher, EnsembleSwitcher) and switcher.reduce == settings["combine_with_own"] == "min"
    assert [type(m) for m in switcher.members] == [MaskSwitcher, MaskSwitcher] and not switcher.training
    # its camera-steps were collected with the families' controller driving: release 0.10's vision controller
    # starts from it (the vision yaml's start_sha256) and the mask switcher reads the views, not that file's features
    start = yaml.safe_load((REPO / "checkpoints/vision_controller.yaml").read_text())["release"]["start_sha256"]
    assert data["vision_sha256"] == start != file_sha256(VISION)
    # the yaml's command is the one that wrote the file: the count-loss mask switcher's run, exported as the min
    # of the committed mask switcher and its own, without the vision file's own switcher
    overrides = _overrides(manifest["command"])
    assert overrides["model"] == settings["model"] == "mask" and overrides["own_member"] == "false"
    assert not settings["own_member"] and overrides["combine_with"] == "[" + ",".join(settings["combine_with"]) + "]"
    assert float(overrides["fit.count_weight"]) == settings["fit"]["count_weight"] > 0
    assert int(overrides["seed"]) == settings["seed"] == manifest["seed"]
    # the export names where its member file lay then; the yaml says where that file is now, the same bytes
    moved = manifest["release"]["moved_files"]
    assert [moved.get(f, f) for f in settings["combine_with"]] == [str(MEMBER.relative_to(REPO))]
    assert [j["sha256"] for j in data["summary"]["combined_with"]] == [file_sha256(MEMBER)]
    assert [j["file"] for j in data["summary"]["combined_with"]] == settings["combine_with"]
    first, = load_recipe("train_switcher").learned_members(str(MEMBER), str(VISION))
    assert same_weights(switcher.members[0], first)
    assert not same_weights(switcher.members[1], first)
    for arg in ("model=mask", "collect.views=true", f"seed={settings['seed']}", "fit.count_weight=",
                "combine_with_own=min", "own_member=false"):
        assert arg in manifest["release"]["rebuild"], arg


def test_the_first_member_is_its_commands_mask_switcher():
    manifest = yaml.safe_load((REPO / "docs/runs/families/mask_alone/release_0_8.yaml").read_text())
    assert yaml.safe_load((REPO / "checkpoints/members/mask_switcher.yaml").read_text())["command"] == \
        manifest["command"]
    switcher, data = load_switcher(MEMBER, vision_checkpoint=VISION)
    settings = data["config"]
    assert isinstance(switcher, MaskSwitcher) and not switcher.training
    # its camera-steps were collected with the families' controller driving: release 0.10's vision controller
    # starts from it (the vision yaml's start_sha256) and the mask switcher reads the views, not that file's features
    start = yaml.safe_load((REPO / "checkpoints/vision_controller.yaml").read_text())["release"]["start_sha256"]
    assert data["vision_sha256"] == start != file_sha256(VISION)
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
