"""ExposedSwitcher: the switcher reads each view brightened toward a target mean luminance (auto gain)."""

from __future__ import annotations

from pathlib import Path

import pytest
import torch
from tensordict import TensorDict
from tensordict.nn import TensorDictModuleBase

from pamc_torchrl.envs import keys
from pamc_torchrl.modules import ExposedSwitcher
from pamc_torchrl.modules.switchers import auto_exposure


class _MeanProbe(TensorDictModuleBase):
    """A switcher that says "seeing" where its view's mean is above 100, and keeps the views it read."""

    def __init__(self) -> None:
        super().__init__()
        self.threshold, self.seen = 0.5, []
        self.in_keys, self.out_keys = [keys.PIXELS], [keys.SWITCH_PROB, keys.SWITCH_LABEL]

    def forward(self, td):
        pixels = td.get(keys.PIXELS)
        self.seen.append(pixels.clone())
        prob = (pixels.float().mean((-3, -2, -1)) > 100).float()[..., None]
        return td.set(keys.SWITCH_PROB, prob).set(keys.SWITCH_LABEL, prob)


def _views(*levels: int) -> torch.Tensor:
    """One world, a camera per level: flat views of that grey."""
    return torch.stack([torch.full((6, 5, 3), v, dtype=torch.uint8) for v in levels])[None]


def test_auto_exposure_brightens_dim_views_only_and_caps_the_gain():
    views = _views(20, 60, 200)
    out = auto_exposure(views, 120.0, 4.0)
    assert out.dtype == torch.uint8 and out.shape == views.shape
    assert out[0, :, 0, 0, 0].tolist() == [80, 120, 200]  # capped at 4x; brought to the target; never darkened
    textured = torch.randint(0, 60, (2, 8, 8, 3), dtype=torch.uint8)
    gained = auto_exposure(textured, 90.0, 10.0).float()
    assert gained.mean((-3, -2, -1)).sub(90.0).abs().max() < 2.0  # the mean reaches the target (clipping aside)
    assert torch.equal(auto_exposure(textured, 90.0, 1.0), textured)  # max_gain 1: nothing changes
    with pytest.raises(ValueError, match=r"images must be uint8 \(..., H, W, 3\), got torch.float32"):
        auto_exposure(textured.float(), 90.0, 2.0)


def test_the_wrapped_switcher_reads_exposed_views_and_the_tensordict_keeps_its_own():
    probe = _MeanProbe()
    switcher = ExposedSwitcher(probe, target_mean=150.0, max_gain=4.0)
    views = _views(30, 60, 180)
    td = switcher(TensorDict({keys.PIXELS: views}, batch_size=[1]))
    assert probe.seen[0][0, :, 0, 0, 0].tolist() == [120, 150, 180]
    assert torch.equal(td.get(keys.PIXELS), views)  # put back after the switcher ran
    assert td.get(keys.SWITCH_LABEL).flatten().tolist() == [1.0, 1.0, 1.0]  # the raw 30 and 60 views read as blind
    assert switcher.in_keys == probe.in_keys and switcher.out_keys == probe.out_keys
    switcher.threshold = 0.3
    assert probe.threshold == 0.3 == switcher.threshold and switcher.crop_zoom is None


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"target_mean": 0.0}, r"target_mean=0.0 must be a number in \(0, 255\]"),
    ({"target_mean": 300}, r"target_mean=300 must be a number in \(0, 255\]"),
    ({"max_gain": 0.5}, r"max_gain=0.5 must be a number >= 1"),
    ({"image_keys": [keys.CROP]}, r"_MeanProbe reads \[\('agents', 'pixels'\)\], none of the image keys"),
])
def test_bad_settings_are_refused(kwargs, match):
    with pytest.raises(ValueError, match=match):
        ExposedSwitcher(_MeanProbe(), **kwargs)


def test_the_shipped_switcher_on_a_darkened_render_reads_it_as_the_original():
    """A rendered view of the person darkened to a third reads as blind; exposed back to its own mean, the shipped
    switcher reads it as the original view (up to the darkening's rounding)."""
    from pamc_torchrl.envs import SapienTrackingEnv
    from pamc_torchrl.training.checkpoint import load_switcher

    env = SapienTrackingEnv("random_room", num_envs=1, num_cameras=4, resolution=(80, 80), seed=5, max_steps=10)
    try:
        views = env.reset().get(keys.PIXELS)
    finally:
        env.close()
    switcher, _ = load_switcher(Path(__file__).resolve().parents[3] / "checkpoints" / "switcher.pt")
    switcher.eval()

    def prob(module, pixels):
        with torch.no_grad():
            return module(TensorDict({keys.PIXELS: pixels}, batch_size=[1])).get(keys.SWITCH_PROB).flatten()

    camera = int(prob(switcher, views).argmax())  # the camera that sees the person best
    view = views[:, camera:camera + 1]
    dark = (view.float() / 3).round().to(torch.uint8)
    target = float(view.float().mean())
    exposed = ExposedSwitcher(switcher, target_mean=target, max_gain=4.0)
    assert (auto_exposure(dark, target, 4.0).float() - view.float()).abs().mean() < 2.0
    original, raw, read = prob(switcher, view), prob(switcher, dark), prob(exposed, dark)
    assert original > 0.5 > raw + 0.2  # the dim view alone is called blind
    assert (read - original).abs().max() < 0.1
