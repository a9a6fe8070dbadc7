"""World factors, the body's visible share and perturbations, on worlds built by hand."""

from __future__ import annotations

import pytest
import torch

from pamc_torchrl.validation import InvalidValueError
from pamc_torchrl.world import Box, CameraMount, MapSpec, Person, get_scenario
from pamc_torchrl.world.factors import (BODY_SHARE_BINS, FACTORS, PERTURBATIONS, body_share_bin, body_visible_share,
                                        perturb_layout, world_factors)
from pamc_torchrl.world.rig import RigConfig

RIG = RigConfig()


def one_world(*boxes: Box, camera_height_m: float = 3.0):
    spec = MapSpec(name="factors_test", bounds_m=(-10.0, 10.0, -10.0, 10.0), route=((0.0, 0.0), (1.0, 0.0)),
                   cameras=(CameraMount(-8.0, 0.0, camera_height_m), CameraMount(8.0, 0.0, camera_height_m)),
                   boxes=boxes, ground_color=(0.3, 0.3, 0.3), person=Person(shirt_color=(0.3, 0.3, 0.32),
                                                                            trousers_color=(0.9, 0.1, 0.1)))
    return spec.layout(1, 2)


def aim(layout, target):
    """Both cameras aimed at the person's middle, zoom 1."""
    cams = layout.camera_position_m[0]
    d = target[None] - cams[:, :2]
    yaw = torch.rad2deg(torch.atan2(d[:, 1], d[:, 0]))
    pitch = torch.rad2deg(torch.atan2(0.85 - cams[:, 2], d.norm(dim=-1)))
    return torch.cat([cams, pitch[:, None], yaw[:, None], torch.ones(2, 1)], -1)[None]


def test_body_share_sees_what_a_low_wall_hides():
    target = torch.tensor([0.0, 0.0])
    open_layout = one_world()
    share = body_visible_share(open_layout, aim(open_layout, target), target[None], fov_h_deg=RIG.fov_h_deg,
                               fov_v_deg=RIG.fov_v_deg)
    assert share.tolist() == [[1.0, 1.0]]
    # a 1 m wall in front of camera 0 only, seen from 1.2 m: the lower body is hidden, the upper body shows
    low = one_world(Box(-1.0, 0.0, (0.1, 2.0, 0.5)), camera_height_m=1.2)
    share = body_visible_share(low, aim(low, target), target[None], fov_h_deg=RIG.fov_h_deg, fov_v_deg=RIG.fov_v_deg)
    assert 0.2 <= share[0, 0] <= 0.7 and share[0, 1] == 1.0
    assert body_share_bin(share).tolist() == [[1 if share[0, 0] < 0.5 else 2, len(BODY_SHARE_BINS) - 1]]
    # a wall taller than the person hides all of it
    tall = one_world(Box(-1.0, 0.0, (0.1, 2.0, 1.5)), camera_height_m=1.2)
    share = body_visible_share(tall, aim(tall, target), target[None], fov_h_deg=RIG.fov_h_deg, fov_v_deg=RIG.fov_v_deg)
    assert share[0, 0] == 0.0


def test_factors_of_a_hand_built_world():
    layout = one_world(Box(0.0, 5.0, (1.0, 1.0, 0.6)), Box(4.0, 5.0, (1.0, 1.0, 0.6)),
                       Box(0.0, 0.0, (12.0, 12.0, 0.1), z_bottom_m=2.8), camera_height_m=2.5)
    f = world_factors(layout)
    assert set(f) == set(FACTORS) and all(v.shape == (1,) for v in f.values())
    assert f["camera_height_m"].item() == pytest.approx(2.5)
    assert f["overhead_cover"].item() == 1.0 and f["ceiling_height_m"].item() == pytest.approx(2.8)
    assert f["mid_occluder_share"].item() == 1.0 and f["occluder_top_m"].item() == pytest.approx(1.2)
    assert f["repetition"].item() == pytest.approx(2 / 3)  # the two blocks are twins, the ceiling is not
    assert f["clothing_contrast"].item() == pytest.approx(0.0067, abs=1e-3)  # the shirt is the floor's grey
    assert f["ground_cover"].item() == pytest.approx(8 / 400, abs=0.01)
    assert f["interior_mount_share"].item() == 1.0  # 2 m inside the bounds


@pytest.mark.parametrize("factor,value", [("camera_height_scale", 0.5), ("light_scale", 0.3),
                                          ("sun_elevation_deg", 10.0), ("clothing_contrast", 0.0),
                                          ("person_height_m", 1.4)])
def test_a_perturbation_changes_its_factor_only(factor, value):
    layout = get_scenario("hall").sample(4, 4, torch.Generator().manual_seed(0), torch.device("cpu"))
    before, after = world_factors(layout), world_factors(perturb_layout(layout, factor, value))
    moved = {k for k in FACTORS if not torch.allclose(before[k], after[k])}
    expected = {"camera_height_scale": {"camera_height_m", "camera_height_spread_m"},
                "light_scale": {"sun", "ambient"}, "sun_elevation_deg": {"sun_elevation_deg"},
                "clothing_contrast": {"clothing_contrast"}, "person_height_m": {"person_height_m"}}[factor]
    assert moved == expected
    if factor == "sun_elevation_deg":
        assert torch.allclose(after["sun_elevation_deg"], torch.tensor(10.0))
    if factor == "clothing_contrast":
        assert torch.allclose(after["clothing_contrast"], torch.tensor(0.0), atol=1e-6)
    assert torch.equal(layout.camera_position_m, get_scenario("hall").sample(
        4, 4, torch.Generator().manual_seed(0), torch.device("cpu")).camera_position_m)  # the input is not changed


def test_bad_perturbations_are_refused_naming_the_factor():
    layout = one_world()
    with pytest.raises(InvalidValueError, match="factor"):
        perturb_layout(layout, "fog", 1.0)
    with pytest.raises(InvalidValueError, match="light_scale=-1"):
        perturb_layout(layout, "light_scale", -1.0)
    with pytest.raises(InvalidValueError, match="sun_elevation_deg=120"):
        perturb_layout(layout, "sun_elevation_deg", 120.0)
    assert set(PERTURBATIONS) == {"camera_height_scale", "light_scale", "sun_elevation_deg", "clothing_contrast",
                                  "person_height_m"}
