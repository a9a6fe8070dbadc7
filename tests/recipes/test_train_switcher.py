"""recipes/train_switcher.py on tiny SAPIEN worlds: collect, fit, export, continue, evaluate with the file."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import pytest
import torch
import yaml
from tensordict import TensorDict

from pamc_torchrl.envs import keys
from pamc_torchrl.modules import LearnedSwitcher, PoseController, VisionController, VisionControllerConfig
from pamc_torchrl.modules.baselines import KEEP_STILL
from pamc_torchrl.modules.switchers import CropSwitcher, EnsembleSwitcher, MaskSwitcher
from pamc_torchrl.training import export_pose_controller
from pamc_torchrl.training.checkpoint import CheckpointError, export_vision_system, load_switcher, load_vision_system
from pamc_torchrl.training.phase2 import evaluate_system
from pamc_torchrl.training.system import SwitcherSpec, SystemFileError, SystemSpec
from pamc_torchrl.training.switcher_training import fit_switcher, load_switcher_data, train_switcher_config
from pamc_torchrl.validation import InvalidValueError
from recipe_loading import load_recipe
from weights import same_weights


def _evaluate_files(policy: str, vision, pose, scenario: str, *, switcher_checkpoint=None,
                                   switcher_threshold=None, **kwargs):
    """``evaluate_system`` of a system of these files: the switcher's file (or the vision file's own), no gates,
    no memory."""
    switcher = SwitcherSpec(file=str(switcher_checkpoint) if switcher_checkpoint is not None else "own",
                            threshold=switcher_threshold)
    return evaluate_system(policy, SystemSpec(vision=str(vision), pose=str(pose), switcher=switcher), scenario,
                           **kwargs)

pytestmark = pytest.mark.skipif(importlib.util.find_spec("sapien") is None, reason="needs sapien")


def _system(tmp_path: Path, seed: int = 0, own_bias: float | None = None, keep_still: bool = False
            ) -> tuple[Path, Path]:
    """A tiny vision system and pose controller; ``own_bias``: the own switcher's last bias (its confidence);
    ``keep_still``: the vision controller always keeps its camera still."""
    torch.manual_seed(seed)
    vision = VisionController(VisionControllerConfig(image_size=(32, 32), channels=(4, 4), kernel_sizes=(3, 3),
                                                     strides=(2, 1), pools=(2, 2), feature_size=16, hidden_size=16))
    if keep_still:
        with torch.no_grad():
            head = next(m.policy_head for m in vision.modules() if hasattr(m, "policy_head"))
            head.weight.zero_()
            head.bias.copy_(20.0 * (torch.arange(head.bias.numel()) == KEEP_STILL))
    own = LearnedSwitcher(feature_size=16)
    if own_bias is not None:
        with torch.no_grad():
            own.net[-1].weight.zero_()
            own.net[-1].bias.fill_(own_bias)
    vision_path = export_vision_system(tmp_path / f"vision_{seed}.pt", vision, own,
                                       config={"env": {"shader": "minimal"}}, summary={})
    pose_path = export_pose_controller(tmp_path / "pose.pt", PoseController(embed_size=8, hidden_size=8, head_size=8),
                                       config={}, summary={})
    return vision_path, pose_path


def _config(tmp_path: Path, vision: Path, pose: Path, epochs: int = 2, rounds: int = 1):
    return train_switcher_config({
        "vision_checkpoint": str(vision), "pose_checkpoint": str(pose), "output_dir": str(tmp_path / "run"),
        "export_path": str(tmp_path / "export" / "crop_switcher.pt"), "progress": False, "crop_feature_size": 8,
        "hidden_sizes": [8], "num_threads": 1,
        "collect": {"worlds": 3, "rounds": rounds, "num_envs": 2, "max_steps": 6, "every": 2, "num_cameras": 2,
                    "validation_scenarios": ["random_room"], "validation_worlds": 1},
        "fit": {"epochs": epochs, "batch_size": 8},
    })


def test_collects_fits_exports_and_continues(tmp_path):
    recipe = load_recipe("train_switcher")
    vision, pose = _system(tmp_path)
    summary = recipe.run(_config(tmp_path, vision, pose))
    run = tmp_path / "run"
    chunks = sorted((run / "data" / "train").glob("chunk_*.pt"))
    assert [c.name for c in chunks] == ["chunk_0000.pt", "chunk_0001.pt"]  # 3 worlds, 2 at a time
    data = load_switcher_data(chunks)
    # 3 worlds x 2 cameras x steps 0, 2, 4 of 6
    assert len(data["visible"]) == 3 * 2 * 3 and data["crop"].shape[1:] == (32, 32, 3)
    assert data["crop"].dtype == torch.uint8 and data["psi"].shape[1] == 16
    assert summary["budget"]["training_world_steps"] == 18 and 1 <= summary["best_epoch"] <= 2
    for name in ("history.json", "curve.png", "epoch_checkpoint.pt"):
        assert (run / name).is_file(), name
    assert len(json.loads((run / "history.json").read_text())) == 2

    switcher, file = load_switcher(tmp_path / "export" / "crop_switcher.pt", vision_checkpoint=vision)
    assert isinstance(switcher, CropSwitcher) and switcher.feature_size == 16 and switcher.crop_zoom == 2.0
    manifest = yaml.safe_load((tmp_path / "export" / "crop_switcher.yaml").read_text())
    assert {"command", "commit", "seed", "settings", "summary"} <= set(manifest)

    # started again with a second round: round 0's data is kept, the fitted switcher drives round 1's worlds,
    # and the fit continues from its epoch checkpoint (2 more epochs)
    stamps = [c.stat().st_mtime_ns for c in chunks]
    summary = recipe.run(_config(tmp_path, vision, pose, rounds=2))
    assert [c.stat().st_mtime_ns for c in chunks] == stamps
    assert len(list((run / "data" / "train_round1").glob("chunk_*.pt"))) == 2
    assert len(json.loads((run / "history.json").read_text())) == 4
    assert summary["budget"]["training_world_steps"] == 36

    # the evaluation renders the crop and uses the file's switcher
    metrics = _evaluate_files("ours", vision, pose, "random_room", episodes=1, seed=0, max_steps=4,
                                             num_cameras=2, return_rollout=True,
                                             switcher_checkpoint=tmp_path / "export" / "crop_switcher.pt")
    result, rollout = metrics
    assert rollout[keys.CROP].shape[-3:] == (32, 32, 3)
    expected = switcher.logit(rollout[keys.CROP][0, :1], rollout[keys.VISION_FEATURES][0, :1])
    torch.testing.assert_close(rollout[keys.SWITCH_LOGIT][0, :1], expected)

    # started again with combine_with_own: nothing is collected or fitted again, the export is an ensemble of
    # the vision file's own switcher and the crop switcher, and an evaluation with it renders the crop
    cfg = _config(tmp_path, vision, pose, rounds=2)
    cfg.combine_with_own, cfg.export_path = "mean", str(tmp_path / "export" / "ensemble.pt")
    summary = recipe.run(cfg)
    assert len(json.loads((run / "history.json").read_text())) == 4
    assert set(summary["exported_validation_camera_steps"]) == {"random_room"}
    ensemble, _ = load_switcher(tmp_path / "export" / "ensemble.pt", vision_checkpoint=vision)
    assert isinstance(ensemble, EnsembleSwitcher) and ensemble.reduce == "mean"
    assert same_weights(ensemble.members[1], switcher)  # the same fitted weights as the crop-only export
    _, own, _ = load_vision_system(vision)
    _, rollout = _evaluate_files("ours", vision, pose, "random_room", episodes=1, seed=0, max_steps=4,
                                                num_cameras=2, return_rollout=True,
                                                switcher_checkpoint=tmp_path / "export" / "ensemble.pt")
    crop, psi = rollout[keys.CROP][0, :1], rollout[keys.VISION_FEATURES][0, :1]
    expected = (torch.sigmoid(switcher.logit(crop, psi)) + torch.sigmoid(own.logit(psi))) / 2
    torch.testing.assert_close(rollout[keys.SWITCH_PROB][0, :1], expected)

    # started again with export_threshold: the same ensemble (nothing fitted again), saying "seeing" above it
    cfg.export_threshold, cfg.export_path = 0.7, str(tmp_path / "export" / "ensemble_t70.pt")
    summary = recipe.run(cfg)
    assert len(json.loads((run / "history.json").read_text())) == 4
    strict, _ = load_switcher(cfg.export_path, vision_checkpoint=vision)
    assert strict.threshold == 0.7 and ensemble.threshold == 0.5
    assert same_weights(strict, ensemble)
    assert "with threshold 0.7" in yaml.safe_load(Path(cfg.export_path).with_suffix(".yaml").read_text())["what"]
    steps = TensorDict({keys.CROP: rollout[keys.CROP][0], keys.VISION_FEATURES: rollout[keys.VISION_FEATURES][0]},
                       batch_size=rollout.shape[1:])
    out = strict(steps.clone())
    torch.testing.assert_close(out[keys.SWITCH_PROB], ensemble(steps.clone())[keys.SWITCH_PROB])
    assert torch.equal(out[keys.SWITCH_LABEL], (out[keys.SWITCH_PROB] > 0.7).float())

    # kept chunks of other worlds are refused, not silently learnt from
    cfg = _config(tmp_path, vision, pose)
    cfg.seed = 20_001
    with pytest.raises(ValueError, match=r"train/chunk_0000.pt was collected with seed=20000; this run asks for "
                                         r"seed=20001"):
        recipe.run(cfg)

    # another vision controller's psi is refused
    other, _ = _system(tmp_path, seed=1)
    with pytest.raises(CheckpointError, match="retrain it"):
        load_switcher(tmp_path / "export" / "crop_switcher.pt", vision_checkpoint=other)


def test_combine_with_joins_other_files_crop_switchers(tmp_path):
    # two crop switchers from files (one alone, one inside an ensemble file) join the own switcher and the
    # run's: the export is the mean of four, in the order own, the files' (as listed), the run's
    from pamc_torchrl.training.checkpoint import file_sha256, save_switcher

    recipe = load_recipe("train_switcher")
    vision, pose = _system(tmp_path)
    _, own, _ = load_vision_system(vision)
    sha = file_sha256(vision)
    files = []
    for seed, wrap in ((5, False), (6, True)):
        torch.manual_seed(seed)
        crop = CropSwitcher(feature_size=16, image_size=(32, 32), crop_feature_size=8, hidden_sizes=(8,))
        switcher = EnsembleSwitcher([own, crop]) if wrap else crop
        files.append(save_switcher(tmp_path / f"joined_{seed}.pt", switcher, vision_sha256=sha))
    cfg = _config(tmp_path, vision, pose, epochs=1)
    cfg.combine_with_own, cfg.combine_with = "mean", [str(f) for f in files]
    summary = recipe.run(cfg)
    ensemble, _ = load_switcher(cfg.export_path, vision_checkpoint=vision)
    assert [type(m).__name__ for m in ensemble.members] == ["LearnedSwitcher"] + ["CropSwitcher"] * 3
    alone, _ = load_switcher(files[0])
    wrapped, _ = load_switcher(files[1])
    for member, source in zip(ensemble.members, (own, alone, wrapped.members[1])):
        assert same_weights(member, source)
    assert [j["sha256"] for j in summary["combined_with"]] == [file_sha256(f) for f in files]
    manifest = yaml.safe_load(Path(cfg.export_path).with_suffix(".yaml").read_text())
    assert "the 2 learned switcher(s) of" in manifest["what"] and manifest["settings"]["combine_with"] == cfg.combine_with

    # own_member=false: the same run exported again without the own switcher (nothing collected or fitted again)
    cfg.own_member, cfg.export_path = False, str(tmp_path / "export" / "without_own.pt")
    recipe.run(cfg)
    without, _ = load_switcher(cfg.export_path, vision_checkpoint=vision)
    assert [type(m).__name__ for m in without.members] == ["CropSwitcher"] * 3
    for a, b in zip(without.members, ensemble.members[1:]):
        assert same_weights(a, b)
    manifest = yaml.safe_load(Path(cfg.export_path).with_suffix(".yaml").read_text())
    assert "own switcher" not in manifest["what"] and manifest["settings"]["own_member"] is False
    cfg.own_member = True

    # a file with no crop switcher is refused, naming it
    own_only = save_switcher(tmp_path / "own.pt", own, vision_sha256=sha)
    cfg.combine_with = [str(own_only)]
    with pytest.raises(ValueError, match="own.pt' holds a LearnedSwitcher with no CropSwitcher or MaskSwitcher"):
        recipe.run(cfg)
    # so is one whose crops are of another zoom than the run renders, before anything is collected
    wide = save_switcher(tmp_path / "wide.pt", CropSwitcher(feature_size=16, image_size=(32, 32), crop_zoom=3.0,
                                                            crop_feature_size=8, hidden_sizes=(8,)),
                         vision_sha256=sha)
    cfg.combine_with, cfg.output_dir = [str(wide)], str(tmp_path / "other_run")
    with pytest.raises(ValueError, match=r"wide.pt' reads crops at zoom \[3.0\], collect.crop_zoom=2.0"):
        recipe.run(cfg)
    assert not (tmp_path / "other_run" / "data").exists()


def test_dagger_rounds_driven_by_the_exported_ensemble(tmp_path):
    # the own switcher is sure the person is hidden (p = sigmoid(-6)); the crop switcher, barely trained, is
    # near 0.5. Driven by the ensemble (mean), round 1's labels are the ensemble's, not the crop switcher's.
    recipe = load_recipe("train_switcher")
    vision, pose = _system(tmp_path, own_bias=-6.0)
    cfg = _config(tmp_path, vision, pose, epochs=1, rounds=1)
    cfg.combine_with_own, cfg.collect.dagger_driver = "mean", "exported"
    recipe.run(cfg)  # round 0: the exported crop member is the switcher that will drive round 1
    ensemble, _ = load_switcher(tmp_path / "export" / "crop_switcher.pt", vision_checkpoint=vision)
    crop_switcher = ensemble.members[1]
    _, own, _ = load_vision_system(vision)
    cfg = _config(tmp_path, vision, pose, epochs=1, rounds=2)
    cfg.combine_with_own, cfg.collect.dagger_driver = "mean", "exported"
    recipe.run(cfg)
    data = load_switcher_data(sorted((tmp_path / "run" / "data" / "train_round1").glob("chunk_*.pt")))
    crop_prob = torch.sigmoid(crop_switcher.logit(data["crop"], data["psi"].float()))[..., 0]
    ensemble_prob = (crop_prob + torch.sigmoid(own.logit(data["psi"].float()))[..., 0]) / 2
    assert ((crop_prob > 0.5) != (ensemble_prob > 0.5)).any(), "the crop switcher alone would have driven otherwise"
    assert torch.equal(data["own_label"], ensemble_prob > 0.5)


@pytest.mark.parametrize("still_view", [False, True])
def test_the_driving_system_has_the_still_view_gate_when_asked(tmp_path, still_view):
    # the own switcher calls every camera seeing and the vision controller keeps it still: only the gate
    # (a still view is blind) can make a driving label "hidden"
    recipe = load_recipe("train_switcher")
    vision, pose = _system(tmp_path, own_bias=20.0, keep_still=True)
    cfg = _config(tmp_path, vision, pose, epochs=1)
    cfg.collect.still_view = still_view
    cfg.collect.every = 1  # keep every step: a relabelled camera turns away, so the kept steps must not skip it
    recipe.run(cfg)
    data = load_switcher_data(sorted((tmp_path / "run" / "data" / "train").glob("chunk_*.pt")))
    assert data["own_label"].all() != still_view


def test_an_evaluation_can_set_the_switchers_threshold(tmp_path):
    vision, pose = _system(tmp_path)  # an untrained own switcher: probabilities near 0.5
    kwargs = dict(episodes=1, seed=0, max_steps=3, num_cameras=2, return_rollout=True)
    for threshold, label in ((0.999, 0.0), (0.001, 1.0)):
        metrics, rollout = _evaluate_files("ours", vision, pose, "random_room",
                                                          switcher_threshold=threshold, **kwargs)
        assert rollout[keys.SWITCH_LABEL].eq(label).all(), threshold
        assert metrics["switcher_recall"] == label  # the switcher's own figures use the same threshold
    with pytest.raises(SystemFileError, match=r"switcher.threshold=1.0 is not allowed: expected a number in \(0, 1"):
        _evaluate_files("ours", vision, pose, "random_room", switcher_threshold=1.0, **kwargs)


def test_fit_refuses_one_class_data_and_missing_validation():
    switcher = CropSwitcher(feature_size=0, image_size=(8, 8), channels=(2,), kernel_sizes=(3,), strides=(1,),
                            pools=(2,), crop_feature_size=4, hidden_sizes=(4,))
    data = {"crop": torch.zeros(4, 8, 8, 3, dtype=torch.uint8), "psi": torch.zeros(4, 1),
            "visible": torch.ones(4, dtype=torch.bool)}
    with pytest.raises(ValueError, match="all visible"):
        fit_switcher(switcher, data, {"v": data}, epochs=1, batch_size=2, lr=1e-3, seed=0, checkpoint="/nonexistent/x")
    with pytest.raises(ValueError, match="validation"):
        fit_switcher(switcher, data, {}, epochs=1, batch_size=2, lr=1e-3, seed=0, checkpoint="/nonexistent/x")


@pytest.mark.parametrize("override, match", [
    ({"collect": {"validation_scenarios": ["garden"]}}, "held-out test map"),
    ({"collect": {"worlds": 0}}, "collect.worlds"),
    ({"seed": 999_990}, "validation seed"),
    ({"fit": {"lr": 0.0}}, "fit.lr"),
    ({"fit": {"sliver_weight": -1.0}}, "fit.sliver_weight"),
    ({"fit": {"false_seeing_weight": 0.0}}, "fit.false_seeing_weight"),
    ({"combine_with_own": "median"}, "combine_with_own='median'"),
    ({"combine_with": ["checkpoints/members/mask_switcher.pt"]}, "needs combine_with_own"),
    ({"combine_with_own": "mean", "combine_with": ["/nowhere/switcher.pt"]}, r"combine_with\[0\]='/nowhere"),
    ({"own_member": False, "combine_with_own": "mean"}, "own_member=false .* combine_with=\\[\\]"),
    ({"own_member": False}, "own_member=false .* combine_with_own=None"),
    ({"collect": {"dagger_driver": "crop"}}, "collect.dagger_driver='crop'"),
    ({"export_threshold": 1.0}, r"export_threshold=1.0: a probability in \(0, 1\)"),
    ({"model": "mask"}, "set collect.views=true"),
    ({"model": "pixels"}, "model='pixels'"),
    ({"model": "mask", "collect": {"views": True}, "init_checkpoint": "x.pt"}, "only model=crop"),
    ({"fit": {"subsample": 1.5}}, "fit.subsample=1.5"),
    ({"fit": {"mask_weight": -1.0}}, "fit.mask_weight"),
    ({"fit": {"count_weight": -1.0}}, "fit.count_weight"),
    ({"fit": {"count_weight": 1.0}}, "fit.count_weight=1.0 needs model=mask"),
])
def test_bad_settings_name_the_field(override, match):
    with pytest.raises((ValueError, InvalidValueError), match=match):
        train_switcher_config(override)


def test_balanced_weights_halve_the_classes_and_weigh_slivers():
    from pamc_torchrl.training.switcher_training import balanced_weights

    visible = torch.tensor([True, True, True, False, False, False, False, False])
    fraction = torch.tensor([0.5, 0.2, 0.01, 0.0, 0.0, 0.0, 0.0005, 0.0008])  # the last two: slivers
    plain = balanced_weights(visible, fraction)
    torch.testing.assert_close(plain, torch.tensor([8 / 6] * 3 + [8 / 10] * 5))  # as without the fraction
    torch.testing.assert_close(plain, balanced_weights(visible))
    weighted = balanced_weights(visible, fraction, sliver_weight=4.0)
    torch.testing.assert_close(weighted[visible].sum(), torch.tensor(4.0))
    torch.testing.assert_close(weighted[~visible].sum(), torch.tensor(4.0))
    torch.testing.assert_close(weighted[6] / weighted[3], torch.tensor(4.0))
    torch.testing.assert_close(weighted[:3], plain[:3])
    with pytest.raises(ValueError, match="mask fraction"):
        balanced_weights(visible, None, sliver_weight=2.0)


def test_refits_another_runs_data_from_a_switcher_file(tmp_path):
    recipe = load_recipe("train_switcher")
    vision, pose = _system(tmp_path)
    recipe.run(_config(tmp_path, vision, pose, epochs=1))
    first = tmp_path / "export" / "crop_switcher.pt"
    cfg = _config(tmp_path, vision, pose, epochs=1)
    cfg.output_dir, cfg.data_dir = str(tmp_path / "refit"), str(tmp_path / "run" / "data")
    cfg.init_checkpoint, cfg.export_path = str(first), str(tmp_path / "export" / "refit.pt")
    cfg.fit.sliver_weight, cfg.fit.false_seeing_weight = 3.0, 2.0
    stamps = {c: c.stat().st_mtime_ns for c in (tmp_path / "run" / "data").rglob("chunk_*.pt")}
    summary = recipe.run(cfg)
    assert {c: c.stat().st_mtime_ns for c in (tmp_path / "run" / "data").rglob("chunk_*.pt")} == stamps
    assert not (tmp_path / "refit" / "data").exists()  # nothing collected again
    figures = summary["validation_camera_steps"]["random_room"]
    assert {"specificity_fully_hidden", "sliver_seeing", "sliver_share"} <= set(figures)
    refit, _ = load_switcher(tmp_path / "export" / "refit.pt", vision_checkpoint=vision)
    start, _ = load_switcher(first)
    assert refit.config == start.config  # the file's architecture, trained further
    assert not same_weights(refit, start)

    cfg.fit.fraction_weight = 1.0
    with pytest.raises(ValueError, match="needs a fraction head"):
        recipe.run(cfg)  # the file to start from has none
    cfg.init_checkpoint, cfg.output_dir = None, str(tmp_path / "aux")
    cfg.export_path = str(tmp_path / "export" / "aux.pt")
    recipe.run(cfg)
    aux, _ = load_switcher(cfg.export_path, vision_checkpoint=vision)
    assert aux.fraction_head and aux.config["fraction_head"]
    cfg.fit.fraction_weight, cfg.init_checkpoint = 0.0, None

    cfg.init_checkpoint, cfg.output_dir = str(tmp_path / "export" / "ensemble_as_init.pt"), str(tmp_path / "r2")
    cfg_ens = _config(tmp_path, vision, pose, epochs=1)
    cfg_ens.combine_with_own, cfg_ens.export_path = "mean", cfg.init_checkpoint
    recipe.run(cfg_ens)
    with pytest.raises(ValueError, match="a CropSwitcher file is needed"):
        recipe.run(cfg)


def test_balanced_weights_weigh_the_driving_switchers_false_seeing():
    from pamc_torchrl.training.switcher_training import balanced_weights

    visible = torch.tensor([True, True, False, False, False, False])
    fraction = torch.tensor([0.5, 0.2, 0.0, 0.0, 0.0005, 0.0])
    driven = torch.tensor([True, False, True, False, True, False])  # step 2: fully hidden, called seeing
    w = balanced_weights(visible, fraction, driven, false_seeing_weight=5.0)
    torch.testing.assert_close(w[~visible].sum(), torch.tensor(3.0))
    torch.testing.assert_close(w[2] / w[3], torch.tensor(5.0))
    torch.testing.assert_close(w[4], w[3])  # a sliver called seeing is not a false-seeing step here
    with pytest.raises(ValueError, match="driving switcher's labels"):
        balanced_weights(visible, fraction, None, false_seeing_weight=2.0)


def test_fraction_weight_trains_the_fraction_head_and_needs_one(tmp_path):
    from pamc_torchrl.modules.switchers import fraction_target

    g = torch.Generator().manual_seed(0)
    n = 256
    fraction = torch.rand(n, generator=g) ** 3 * 0.01  # many slivers, some large
    crop = (fraction * 25_500).clamp(max=255).to(torch.uint8)[:, None, None, None].expand(n, 8, 8, 3).contiguous()
    data = {"crop": crop, "psi": torch.zeros(n, 1), "visible": fraction > 1e-3, "fraction": fraction.half()}
    small = dict(feature_size=0, image_size=(8, 8), channels=(2,), kernel_sizes=(3,), strides=(1,), pools=(2,),
                 crop_feature_size=8, hidden_sizes=(8,))
    with pytest.raises(ValueError, match="needs a switcher with a fraction head"):
        fit_switcher(CropSwitcher(**small), data, {"v": data}, epochs=1, batch_size=32, lr=1e-2, seed=0,
                     checkpoint=tmp_path / "a.pt", fraction_weight=1.0)

    def error(switcher):
        with torch.no_grad():
            return float((switcher.heads(data["crop"])[1][..., 0] - fraction_target(fraction)).square().mean())

    torch.manual_seed(0)
    switcher = CropSwitcher(fraction_head=True, **small)
    before = error(switcher)
    fit_switcher(switcher, data, {"v": data}, epochs=8, batch_size=32, lr=1e-2, seed=0,
                 checkpoint=tmp_path / "b.pt", fraction_weight=1.0)
    assert error(switcher) < 0.25 * before
    with pytest.raises((ValueError, InvalidValueError), match="fit.fraction_weight"):
        train_switcher_config({"fit": {"fraction_weight": -1.0}})


def test_mask_model_learns_from_kept_views_and_joins_the_exported_ensemble(tmp_path):
    """model=mask: the chunks keep each camera-step's view and the person's mask, a MaskSwitcher is fitted on
    them, and the exported ensemble (own switcher + mask switcher) reads the views in an evaluation."""
    recipe = load_recipe("train_switcher")
    vision, pose = _system(tmp_path)
    cfg = _config(tmp_path, vision, pose)
    cfg.model, cfg.collect.views, cfg.mask_channels, cfg.combine_with_own = "mask", True, [2, 4, 4], "mean"
    cfg.export_path = str(tmp_path / "export" / "mask_ensemble.pt")
    recipe.run(cfg)
    chunks = sorted((tmp_path / "run" / "data" / "train").glob("chunk_*.pt"))
    data = load_switcher_data(chunks, views=True)
    assert data["pixels"].shape == (18, 32, 32, 3) and data["pixels"].dtype == torch.uint8
    assert data["mask"].shape == (18, 32, 32) and data["mask"].dtype == torch.bool
    torch.testing.assert_close(data["mask"].float().mean((-1, -2)), data["fraction"].float(), atol=1e-3, rtol=0)
    ensemble, _ = load_switcher(cfg.export_path, vision_checkpoint=vision)
    assert isinstance(ensemble, EnsembleSwitcher) and isinstance(ensemble.members[1], MaskSwitcher)
    manifest = yaml.safe_load(Path(cfg.export_path).with_suffix(".yaml").read_text())
    assert "and the mask switcher" in manifest["what"]

    # a mask switcher file joins through combine_with too: the run exported again as min(file's, run's), no own
    from pamc_torchrl.training.checkpoint import file_sha256, save_switcher

    torch.manual_seed(7)
    other = save_switcher(tmp_path / "other_mask.pt", MaskSwitcher(image_size=(32, 32), channels=(2, 4, 4)),
                          vision_sha256=file_sha256(vision))
    joined_cfg = _config(tmp_path, vision, pose)
    joined_cfg.model, joined_cfg.collect.views, joined_cfg.mask_channels = "mask", True, [2, 4, 4]
    joined_cfg.combine_with_own, joined_cfg.combine_with, joined_cfg.own_member = "min", [str(other)], False
    joined_cfg.export_path = str(tmp_path / "export" / "mask_min.pt")
    recipe.run(joined_cfg)
    both, _ = load_switcher(joined_cfg.export_path, vision_checkpoint=vision)
    assert both.reduce == "min" and [type(m).__name__ for m in both.members] == ["MaskSwitcher"] * 2
    assert same_weights(both.members[0], load_switcher(other)[0])
    assert same_weights(both.members[1], ensemble.members[1])
    manifest = yaml.safe_load(Path(joined_cfg.export_path).with_suffix(".yaml").read_text())
    assert manifest["what"].startswith("ensemble (min of the 1 learned switcher(s) of ")

    _, own, _ = load_vision_system(vision)
    _, rollout = _evaluate_files("ours", vision, pose, "random_room", episodes=1, seed=0, max_steps=4,
                                                num_cameras=2, return_rollout=True, switcher_checkpoint=cfg.export_path)
    pixels, psi = rollout[keys.PIXELS][0, :1], rollout[keys.VISION_FEATURES][0, :1]
    expected = (torch.sigmoid(own.logit(psi)) + torch.sigmoid(ensemble.members[1].logit(pixels))) / 2
    torch.testing.assert_close(rollout[keys.SWITCH_PROB][0, :1], expected)

    # chunks collected without views are refused for a mask switcher, with the setting named
    plain = _config(tmp_path / "plain", vision, pose)
    recipe.run(plain)
    with pytest.raises(ValueError, match="collected without collect.views=true"):
        load_switcher_data(sorted((tmp_path / "plain" / "run" / "data" / "train").glob("chunk_*.pt")), views=True)
    plain.collect.views = True  # and kept chunks without views are not taken for chunks with them
    with pytest.raises(ValueError, match="this run asks for views=True"):
        recipe.run(plain)


def test_chunks_collected_with_channels_first_images_load_in_the_envs_layout(tmp_path):
    """A chunk written before the env's images became (H, W, 3) has no ``image_layout``: its crops and views are
    permuted on load, so old and new chunks of one run concatenate; an unknown layout is refused."""
    from pamc_torchrl.training.switcher_training import IMAGE_LAYOUT

    g = torch.Generator().manual_seed(0)
    crop = torch.randint(0, 256, (4, 8, 6, 3), generator=g, dtype=torch.uint8)  # (M, H, W, 3)
    pixels = torch.randint(0, 256, (4, 8, 6, 3), generator=g, dtype=torch.uint8)
    fields = {"psi": torch.zeros(4, 2).half(), "visible": torch.ones(4, dtype=torch.bool),
              "fraction": torch.zeros(4).half(), "own_label": torch.ones(4, dtype=torch.bool),
              "mask": torch.zeros(4, 8, 6, dtype=torch.bool)}
    old, new, other = tmp_path / "old.pt", tmp_path / "new.pt", tmp_path / "other.pt"
    torch.save({"seed": 0, **fields, "crop": crop.permute(0, 3, 1, 2).contiguous(),
                "pixels": pixels.permute(0, 3, 1, 2).contiguous()}, old)
    torch.save({"seed": 2, "image_layout": IMAGE_LAYOUT, **fields, "crop": crop, "pixels": pixels}, new)
    data = load_switcher_data([old, new], views=True)
    assert torch.equal(data["crop"], torch.cat([crop, crop])) and torch.equal(data["pixels"], torch.cat([pixels, pixels]))
    torch.save({"image_layout": "CHW", **fields, "crop": crop, "pixels": pixels}, other)
    with pytest.raises(ValueError, match="image_layout='CHW' is not known"):
        load_switcher_data([other])
