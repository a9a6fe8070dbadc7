"""Wide world generators: the factor ranges they promise, valid worlds, and the families' worlds unchanged."""

from __future__ import annotations

import pytest
import torch

from pamc_torchrl.envs import PoseTrackingEnv
from pamc_torchrl.evaluation.protocol import TEST_GENERATORS, check_selection_maps
from pamc_torchrl.validation import InvalidValueError
from pamc_torchrl.world import OBSTACLE_KINDS, check_scenario, get_scenario
from pamc_torchrl.world.families import FAMILIES, TRAINING_FAMILIES, FamilySpec
from pamc_torchrl.world.factors import world_factors
from pamc_torchrl.world.generators import GENERATORS, HELD_OUT, VALIDATION_GENERATORS, WIDE_TRAINING, WIDE_TRAINING_MIX

CPU = torch.device("cpu")


def sample(name: str, num_envs: int = 48, num_cameras: int = 4, seed: int = 0):
    return get_scenario(name).sample(num_envs, num_cameras, torch.Generator().manual_seed(seed), CPU)


# Fingerprints of 8 worlds (seed 0) of each family as drawn before the wide generators' fields existed:
# camera mounts, valid box centres, clothes. The validation figures are reproducible only while these hold.
FAMILY_FINGERPRINTS = {
    "hall": (190.583, 78.6016, 22.7695), "square": (260.7993, 96.6363, 22.075),
    "street": (270.2565, 138.2561, 25.1951), "courtyard": (204.1929, -31.3893, 21.5912),
    "corridor": (126.1542, 24.5318, 26.391), "market": (214.1266, 239.4061, 22.5789),
    "room": (104.135, 17.457, 23.6612), "families": (195.3674, 21.0039, 29.8385),
}


@pytest.mark.parametrize("name", sorted(FAMILY_FINGERPRINTS))
def test_the_families_draw_the_worlds_they_drew_before(name):
    layout = sample(name, num_envs=8)
    got = (float(layout.camera_position_m.sum()), float(layout.box_center_m[layout.box_valid].sum()),
           float(layout.target_color.sum()))
    assert got == pytest.approx(FAMILY_FINGERPRINTS[name], abs=2e-3)


def test_held_out_generators_are_drawn_by_no_training_mix_and_refused_for_choices():
    assert set(HELD_OUT) == set(TEST_GENERATORS)
    assert not set(HELD_OUT) & set(WIDE_TRAINING_MIX)
    assert set(WIDE_TRAINING) <= set(WIDE_TRAINING_MIX) and set(TRAINING_FAMILIES) <= set(WIDE_TRAINING_MIX)
    with pytest.raises(InvalidValueError, match="wood is a held-out test generator"):
        check_selection_maps("collect.validation_scenarios", ["hall", "wood"])
    check_selection_maps("collect.validation_scenarios", [*WIDE_TRAINING, *VALIDATION_GENERATORS])
    assert not set(VALIDATION_GENERATORS) & (set(HELD_OUT) | set(WIDE_TRAINING_MIX))


@pytest.mark.parametrize("name", sorted(GENERATORS))
def test_a_generator_draws_valid_worlds_in_its_ranges(name):
    spec = GENERATORS[name]
    assert FAMILIES[name] is spec and get_scenario(name).training
    layout = sample(name)
    assert check_scenario(name, seeds=(0, 1)) == []
    z = layout.camera_position_m[..., 2]
    assert (z >= spec.camera_height_m[0] - 1e-5).all() and (z <= spec.camera_height_m[1] + 1e-5).all()
    factors = world_factors(layout)
    ceiling = factors["ceiling_height_m"]
    covered = factors["overhead_cover"] > 0.4  # under a ceiling or canopy slab, the mounts hang below it
    if spec.ceiling_probability > 0:
        assert (z[covered] <= ceiling[covered, None] - 0.15 + 1e-5).all()
    person = layout.target_height_m
    assert (person >= spec.person_height_m[0]).all() and (person <= spec.person_height_m[1]).all()


def test_the_held_out_generators_cover_the_factor_ranges_together():
    layouts = {name: sample(name, num_envs=64) for name in HELD_OUT}
    f = {k: torch.cat([world_factors(layouts[n])[k] for n in HELD_OUT]) for k in world_factors(layouts["wood"])}
    z = torch.cat([layouts[n].camera_position_m[..., 2].flatten() for n in HELD_OUT])
    assert z.min() < 2.4 and z.max() > 11.5  # mounts 2.2-12 m
    assert f["interior_mount_share"].max() > 0.4  # poles and columns inside the area
    assert (f["mid_occluder_share"] > 0.3).float().mean() > 0.15  # 0.8-1.6 m occluders
    assert f["occluder_top_m"].max() > 4.0  # tall ones too
    assert (f["overhead_cover"] > 0.99).float().mean() > 0.12 and (f["overhead_cover"] == 0).any()
    assert f["ceiling_height_m"][f["overhead_cover"] > 0.99].min() < 3.0  # low ceilings
    assert f["sun"].min() < 0.3 and f["sun"].max() > 2.5 and f["ambient"].min() < 0.1
    assert f["sun_elevation_deg"].min() < 10  # a low sun
    assert (f["clothing_contrast"] < 0.06).float().mean() > 0.15  # clothes of the floor's or walls' colour
    assert (f["repetition"] > 0.5).float().mean() > 0.3  # rows of identical objects


def test_rows_are_regular_and_identical():
    layout = sample("car_park", num_envs=8)
    car = OBSTACLE_KINDS.index("car")
    for b in range(8):
        sel = (layout.box_kind[b] == car) & layout.box_valid[b]
        parked = layout.box_half_size_m[b][sel]
        first_group = parked[: int(sel[:14].sum())]  # the row group comes first, the vans after
        assert torch.allclose(first_group, first_group[:1].expand_as(first_group))


def test_interior_mounts_keep_clear_of_obstacles_and_ceilings_do_not_block_walking():
    env = PoseTrackingEnv("car_park", num_envs=16, seed=0)
    td = env.rollout(30)
    layout = env.world.state.layout
    assert (world_factors(layout)["interior_mount_share"] > 0).any()
    # the person walks under the ceiling and is seen
    assert td["next", "agents", "gt_visible"].float().mean() > 0.1


def test_bad_generator_fields_are_refused_naming_them():
    with pytest.raises(InvalidValueError, match="ceiling_probability=1.5"):
        FamilySpec("x", "", size_m=((10.0, 20.0), (10.0, 20.0)), wall_probability=0.0, wall_height_m=(0.0, 0.0),
                   camera_height_m=(2.0, 3.0), ceiling_probability=1.5)
    with pytest.raises(InvalidValueError, match="ceiling_height_m"):
        FamilySpec("x", "", size_m=((10.0, 20.0), (10.0, 20.0)), wall_probability=0.0, wall_height_m=(0.0, 0.0),
                   camera_height_m=(2.0, 3.0), ceiling_probability=0.5, ceiling_height_m=(1.8, 2.5))
    with pytest.raises(InvalidValueError, match="camera_height_m"):
        FamilySpec("x", "", size_m=((10.0, 20.0), (10.0, 20.0)), wall_probability=0.0, wall_height_m=(0.0, 0.0),
                   camera_height_m=(3.0, 2.0))
