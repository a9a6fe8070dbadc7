"""MaskSwitcher: the learned switcher that finds the person's pixels in the full view and counts them."""

from __future__ import annotations

import math

import pytest
import torch
from tensordict import TensorDict

from pamc_torchrl.envs import keys
from pamc_torchrl.modules.switchers import (
    FRACTION_LINE,
    EnsembleSwitcher,
    LearnedSwitcher,
    MaskSwitcher,
    switcher_from_config,
)
from pamc_torchrl.training.switcher_training import fit_switcher, score_switcher


def _views(batch: int = 2, cameras: int = 3, size: int = 16) -> torch.Tensor:
    g = torch.Generator().manual_seed(0)
    return torch.randint(0, 256, (batch, cameras, size, size, 3), generator=g, dtype=torch.uint8)


def test_writes_the_learned_switchers_outputs_and_cells_per_camera():
    switcher = MaskSwitcher(image_size=(16, 16)).eval()  # eval: batch norm by its running statistics
    td = switcher(TensorDict({keys.PIXELS: _views()}, batch_size=[2]))
    for key in (keys.SWITCH_LOGIT, keys.SWITCH_PROB, keys.SWITCH_LABEL):
        assert td[key].shape == (2, 3, 1)
    assert torch.equal(td[keys.SWITCH_LABEL], (td[keys.SWITCH_PROB] > 0.5).float())
    assert switcher.cell_logits(td[keys.PIXELS]).shape == (2, 3, 8, 8)
    # each camera is judged from its own view
    views = td[keys.PIXELS].clone()
    views[:, 1] = 0
    changed = switcher.logit(views)
    assert torch.equal(changed[:, [0, 2]], td[keys.SWITCH_LOGIT][:, [0, 2]])
    assert not torch.equal(changed[:, 1], td[keys.SWITCH_LOGIT][:, 1])


def test_the_count_logit_crosses_zero_at_the_labels_line():
    switcher = MaskSwitcher(image_size=(80, 80))
    line_pixels = FRACTION_LINE * 80 * 80  # 6.4
    cells = torch.full((3, 40, 40), -30.0)  # no person anywhere
    # expected pixel count: cell_area * sum(sigmoid): put the line's count, less and more, into one cell each
    for row, pixels in enumerate((line_pixels, line_pixels - 1, line_pixels + 1)):
        share = pixels / MaskSwitcher.cell ** 2
        cells[row, 0, :math.ceil(share)] = 30.0
        cells[row, 0, math.ceil(share) - 1] = math.log(share % 1 / (1 - share % 1)) if share % 1 else 30.0
    logits = switcher.count_logit(cells)[..., 0].detach()
    assert abs(float(logits[0])) < 1e-4 and logits[1] < 0 < logits[2]
    assert switcher.count_logit(torch.full((1, 40, 40), -30.0))[0, 0] < -5  # nothing: clearly hidden


def test_cell_targets_are_each_cells_share_of_person_pixels():
    mask = torch.zeros(1, 4, 4, dtype=torch.bool)
    mask[0, 0, 0] = mask[0, 0, 1] = mask[0, 1, 0] = True  # 3 of the top-left cell's 4 pixels
    mask[0, 3, 3] = True
    torch.testing.assert_close(MaskSwitcher.cell_targets(mask), torch.tensor([[[0.75, 0.0], [0.0, 0.25]]]))


def test_config_round_trip_and_ensemble_membership():
    switcher = MaskSwitcher(image_size=(16, 16), channels=(2, 4, 4), threshold=0.6).eval()
    rebuilt = switcher_from_config(switcher.config).eval()
    assert isinstance(rebuilt, MaskSwitcher) and rebuilt.config == switcher.config
    rebuilt.load_state_dict(switcher.state_dict())
    views, psi = _views(), torch.randn(2, 3, 6)
    torch.testing.assert_close(rebuilt.logit(views), switcher.logit(views))

    own = LearnedSwitcher(feature_size=6)
    ensemble = EnsembleSwitcher([own, switcher]).eval()
    assert ensemble.reads_pixels and ensemble.crop_zoom is None and set(ensemble.in_keys) == {keys.PIXELS,
                                                                                               keys.VISION_FEATURES}
    td = ensemble(TensorDict({keys.PIXELS: views, keys.VISION_FEATURES: psi}, batch_size=[2]))
    expected = (torch.sigmoid(own.logit(psi)) + torch.sigmoid(switcher.logit(views))) / 2
    torch.testing.assert_close(td[keys.SWITCH_PROB], expected)
    again = switcher_from_config(ensemble.config)
    assert isinstance(again.members[1], MaskSwitcher)
    with pytest.raises(ValueError, match="pass the views"):
        ensemble.prob(None, psi)


@pytest.mark.parametrize("kwargs, match", [
    (dict(image_size=(18, 16)), "multiples of 4"),
    (dict(channels=(4, 4)), "three widths"),
    (dict(threshold=1.0), "threshold"),
])
def test_bad_arguments_are_named(kwargs, match):
    with pytest.raises(ValueError, match=match):
        MaskSwitcher(**kwargs)


def test_views_of_another_size_are_refused():
    with pytest.raises(ValueError, match=r"built for \(16, 16, 3\)"):
        MaskSwitcher(image_size=(16, 16)).logit(_views(size=20))


def _squares(n: int, seed: int) -> dict[str, torch.Tensor]:
    """Grey noise views with a red blob of 0-16 pixels (the "person") and a red-free distractor of 12."""
    g = torch.Generator().manual_seed(seed)
    pixels = torch.randint(60, 120, (n, 3, 16, 16), generator=g, dtype=torch.uint8)
    mask = torch.zeros(n, 16, 16, dtype=torch.bool)
    size = torch.randint(0, 17, (n,), generator=g)
    for i in range(n):
        r, c = (int(v) for v in torch.randint(0, 12, (2,), generator=g))
        flat = torch.zeros(16, dtype=torch.bool)
        flat[:int(size[i])] = True
        mask[i, r:r + 4, c:c + 4] = flat.reshape(4, 4)
        d = int(torch.randint(0, 13, (1,), generator=g))
        pixels[i, 2, d:d + 3, 12:16] = 250  # a blue distractor, never the person
    pixels[:, 0][mask] = 250
    pixels[:, 1][mask] = 20
    fraction = mask.float().mean((-1, -2))
    pixels = pixels.permute(0, 2, 3, 1).contiguous()  # drawn channels-first above; the env's (H, W, 3)
    return {"pixels": pixels, "mask": mask, "visible": fraction > FRACTION_LINE, "fraction": fraction.half(),
            "crop": pixels, "psi": torch.zeros(n, 1)}


def test_fit_learns_to_count_the_persons_pixels(tmp_path):
    """On 16x16 views the label's line is 0.256 pixels: any visible red pixel. Blobs of 1 pixel and none must be
    told apart, past a distractor; the untrained switcher cannot."""
    train, held_out = _squares(512, 0), _squares(256, 1)
    torch.manual_seed(0)
    switcher = MaskSwitcher(image_size=(16, 16), channels=(4, 8, 8))
    before = score_switcher(switcher, held_out)
    fit_switcher(switcher, train, {"held_out": held_out}, epochs=6, batch_size=32, lr=1e-2, seed=0,
                 checkpoint=tmp_path / "fit.pt")
    after = score_switcher(switcher, held_out)
    assert min(before["recall"], before["specificity"]) < 0.5
    assert after["recall"] > 0.95 and after["specificity"] > 0.95, after


def _log_count_error(switcher: MaskSwitcher, data: dict[str, torch.Tensor]) -> float:
    """Median over the views of ``|log(1 + expected count) - log(1 + true count)|``."""
    with torch.no_grad():
        count = switcher.count(switcher.cell_logits(data["pixels"]))
    return float((torch.log1p(count) - torch.log1p(data["mask"].flatten(1).sum(1).float())).abs().median())


def test_count_weight_teaches_the_pixel_count_itself(tmp_path):
    """With no per-cell BCE the label alone only says on which side of the line the count lies; the count loss
    makes the count itself right (blobs of 0-16 pixels)."""
    train, held_out = _squares(512, 0), _squares(256, 1)
    errors = {}
    for count_weight in (0.0, 1.0):
        torch.manual_seed(0)
        switcher = MaskSwitcher(image_size=(16, 16), channels=(4, 8, 8))
        fit_switcher(switcher, train, {"held_out": held_out}, epochs=6, batch_size=32, lr=1e-2, seed=0,
                     checkpoint=tmp_path / f"fit_{count_weight}.pt", mask_weight=0.0, count_weight=count_weight)
        errors[count_weight] = _log_count_error(switcher, held_out)
    assert errors[1.0] < 0.25 and errors[1.0] < 0.5 * errors[0.0], errors


def test_count_weight_needs_a_mask_switcher(tmp_path):
    data = _squares(16, 0)
    with pytest.raises(ValueError, match="count_weight=1.0 needs a MaskSwitcher"):
        fit_switcher(LearnedSwitcher(feature_size=1), data, {"v": data}, epochs=1, batch_size=8, lr=1e-3, seed=0,
                     checkpoint=tmp_path / "fit.pt", count_weight=1.0)


def test_fit_refuses_data_without_views(tmp_path):
    data = _squares(16, 0)
    del data["mask"]
    with pytest.raises(ValueError, match="collect.views=true"):
        fit_switcher(MaskSwitcher(image_size=(16, 16)), data, {"v": data}, epochs=1, batch_size=8, lr=1e-3, seed=0,
                     checkpoint=tmp_path / "fit.pt")


def test_score_switcher_reads_what_each_switcher_reads():
    """A MaskSwitcher is scored on the views, a LearnedSwitcher on psi, an ensemble of both on both."""
    data = _squares(64, 2)
    data["psi"] = torch.randn(64, 6)
    mask_member, own = MaskSwitcher(image_size=(16, 16)).eval(), LearnedSwitcher(feature_size=6).eval()
    ensemble = EnsembleSwitcher([own, mask_member]).eval()
    with torch.no_grad():
        seeing = {"mask": mask_member.logit(data["pixels"])[:, 0] > 0, "own": own.logit(data["psi"])[:, 0] > 0,
                  "ensemble": (torch.sigmoid(own.logit(data["psi"])) + torch.sigmoid(mask_member.logit(data["pixels"])))[:, 0] > 1}
    for name, switcher in (("mask", mask_member), ("own", own), ("ensemble", ensemble)):
        visible = data["visible"]
        expected = float((seeing[name] & visible).sum() / visible.sum())
        assert score_switcher(switcher, data)["recall"] == pytest.approx(expected), name


def test_a_switcher_file_reading_views_of_another_size_than_the_vision_controllers_is_refused(tmp_path):
    # a MaskSwitcher reads no psi, so any vision controller's file may stand beside it, but only at its view size
    from pamc_torchrl.modules.vision import VisionController
    from pamc_torchrl.training.checkpoint import SwitcherMismatchError, file_sha256, load_switcher, save_switcher
    from pamc_torchrl.training.phase2 import export_vision_system

    vision_files = {}
    for size in (16, 32):
        vision_files[size] = tmp_path / f"vision{size}.pt"
        export_vision_system(vision_files[size], VisionController(image_size=(size, size), feature_size=8, hidden_size=8),
                             LearnedSwitcher(feature_size=8, hidden_sizes=(8,)), config={}, summary={})
    for name, switcher in {"mask": MaskSwitcher(image_size=(16, 16), channels=(2, 4, 4)),
                           "ensemble": EnsembleSwitcher([LearnedSwitcher(feature_size=8),
                                                         MaskSwitcher(image_size=(16, 16), channels=(2, 4, 4))])}.items():
        # the ensemble's psi member was trained beside the 32x32 vision file: only the view size is wrong
        path = save_switcher(tmp_path / f"{name}.pt", switcher, vision_sha256=file_sha256(vision_files[32]))
        if name == "mask":  # reads no psi: another vision file of its size is fine
            loaded, _ = load_switcher(path, vision_checkpoint=vision_files[16])
            assert isinstance(loaded, MaskSwitcher)
        with pytest.raises(SwitcherMismatchError, match=r"reads 16x16 views, but the vision controller .* sees 32x32"):
            load_switcher(path, vision_checkpoint=vision_files[32])


@pytest.mark.sapien
def test_the_shipped_mask_switchers_give_the_channels_first_outputs_on_rendered_frames():
    """The shipped switcher's members on the env's (H, W, 3) frames compute what they computed on the same frames
    as contiguous (3, H, W) images (the layout their weights were fitted and measured in), bit for bit."""
    pytest.importorskip("sapien")
    from pathlib import Path

    from pamc_torchrl.envs import SapienTrackingEnv
    from pamc_torchrl.modules import VirtualTracker
    from pamc_torchrl.modules.vision import PIXEL_CENTRE, PIXEL_SCALE
    from pamc_torchrl.training.checkpoint import load_switcher

    checkpoints = Path(__file__).resolve().parents[3] / "checkpoints"
    shipped, _ = load_switcher(checkpoints / "switcher.pt", vision_checkpoint=checkpoints / "vision_controller.pt")
    members = [m for m in shipped.members if isinstance(m, MaskSwitcher)]
    assert len(members) == 2
    env = SapienTrackingEnv("garden", num_cameras=2, resolution=members[0].image_size, seed=0, max_steps=10)
    frames = env.rollout(3, VirtualTracker.from_env(env))[keys.PIXELS][0]  # (3, 2, H, W, 3)
    env.close()
    chw = frames.permute(0, 1, 4, 2, 3).flatten(0, 1).contiguous()  # (6, 3, H, W)
    with torch.no_grad():
        for m in members:
            x = (chw.to(m.scale.dtype) * PIXEL_SCALE - PIXEL_CENTRE).contiguous(memory_format=torch.channels_last)
            half = m.stage_half(m.stage_full(x))
            quarter = torch.nn.functional.interpolate(m.stage_quarter(half), size=half.shape[-2:], mode="nearest")
            before = m.decode(torch.cat([half, quarter], dim=1))[:, 0].reshape(3, 2, *half.shape[-2:])
            assert torch.equal(m.cell_logits(frames), before)
        td = shipped(TensorDict({keys.PIXELS: frames}, batch_size=[3]))
        prob = torch.minimum(*(torch.sigmoid(m.logit(frames)) for m in members))
        assert torch.equal(td[keys.SWITCH_PROB], prob)
