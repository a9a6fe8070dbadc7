"""The public map API: garden and urban_city rebuilt by it, map files, kinds, checks, user modules."""

from __future__ import annotations

import dataclasses
import json
import pickle
import subprocess
import sys
from pathlib import Path

import pytest
import torch

from pamc_torchrl.envs import PoseTrackingEnv, keys
from pamc_torchrl.world import (
    SCENARIOS,
    Box,
    CameraMount,
    CameraRing,
    Cylinder,
    MapSpec,
    ObstacleKind,
    check_scenario,
    get_scenario,
    import_scenario_modules,
    load_map,
    register_obstacle_kind,
    register_scenario,
)
from pamc_torchrl.world.fixed_maps import GARDEN
from pamc_torchrl.world.looks import KIND, obstacle_kind
from pamc_torchrl.world.scenarios import Scenario, segments_blocked, sightlines_blocked

REPO = Path(__file__).resolve().parents[2]
REFERENCE = Path(__file__).parent / "data" / "fixed_map_layouts_9b7895a.pt"
WAREHOUSE = REPO / "examples" / "maps" / "warehouse.yaml"
PLAZA = REPO / "examples" / "maps" / "plaza.py"
GARDEN_MOVED_WAYPOINT = 13
"""The garden waypoint moved for the route clearance (see pamc_torchrl/world/fixed_maps.py)."""


def _layout(name: str, num_cameras: int):
    return get_scenario(name).sample(1, num_cameras, torch.Generator().manual_seed(0), torch.device("cpu"))


@pytest.mark.parametrize("key", sorted(torch.load(REFERENCE, weights_only=True)))
def test_built_in_maps_are_the_layouts_they_were_before_the_api(key):
    reference = torch.load(REFERENCE, weights_only=True)[key]
    name, num_cameras = key.split("/")
    layout = _layout(name, int(num_cameras)).to_dict()
    for field, value in reference.items():
        new = layout[field][0]
        if name == "garden" and field == "route_xy_m":
            keep = torch.arange(len(new)) != GARDEN_MOVED_WAYPOINT
            assert torch.equal(new[keep], value[keep])
            assert torch.equal(new[GARDEN_MOVED_WAYPOINT], torch.tensor([-0.5, 7.4]))
            assert torch.equal(value[GARDEN_MOVED_WAYPOINT], torch.tensor([-0.5, 7.0]))
            continue
        assert torch.equal(new, value), field
    # the fields added with the API keep the old behaviour on these maps
    assert (layout["box_texture_seed"] == -1).all() and (layout["cyl_texture_seed"] == -1).all()
    assert not layout["camera_aim_given"].any()


def test_garden_keeps_its_light_schedule():
    schedule = get_scenario("garden").light_schedule
    assert schedule is not None and schedule.dip == 0.65 and schedule.period_s == 30.0
    assert get_scenario("urban_city").light_schedule is None


@pytest.mark.parametrize("name", sorted(SCENARIOS))
def test_every_registered_scenario_keeps_its_route_clearance_and_mounts_clear(name):
    for num_cameras in (2, 4, 6):
        if SCENARIOS[name].num_cameras is None or num_cameras in SCENARIOS[name].num_cameras:
            assert check_scenario(name, num_cameras=num_cameras) == []


def test_the_example_maps_pass_the_checks():
    import_scenario_modules([str(PLAZA)])
    assert check_scenario("plaza", num_cameras=5) == []
    assert check_scenario(str(WAREHOUSE)) == []


def test_check_finds_a_route_through_an_obstacle_and_a_camera_inside_one():
    old_route = tuple((-0.5, 7.0) if p == (-0.5, 7.4) else p for p in GARDEN.route)
    problems = check_scenario(dataclasses.replace(GARDEN, name="garden_9b7895a", route=old_route).scenario())
    assert problems == ["garden_9b7895a: route segment 12 [4.0, 8.0] -> [-0.5, 7.0] passes 0.37 m from an obstacle "
                        "(route_clearance_m=0.5)"]
    boxed = MapSpec(name="boxed", bounds_m=(-5.0, 5.0, -5.0, 5.0), route=((-4.0, -4.0), (4.0, -4.0)),
                    cameras=(CameraMount(0.0, 0.0, 1.0), CameraMount(4.0, 4.0, 3.0)),
                    boxes=(Box(0.0, 0.0, (1.0, 1.0, 1.5)),))
    assert check_scenario(boxed.scenario()) == ["boxed: camera 0 at [0.0, 0.0, 1.0] is inside box 0 (block)"]


def test_register_scenario_replaces_only_when_asked():
    spec = MapSpec(name="dev_map", bounds_m=(-5.0, 5.0, -5.0, 5.0), route=((-4.0, -4.0), (4.0, 4.0)))
    spec.register(replace=True)
    with pytest.raises(ValueError, match="scenario 'dev_map' is already registered; pass replace=True"):
        spec.register()
    wider = dataclasses.replace(spec, bounds_m=(-6.0, 6.0, -5.0, 5.0))
    register_scenario(wider.scenario(), replace=True)
    assert get_scenario("dev_map").sample(1, 2, torch.Generator(), torch.device("cpu")).bounds_xy_m[0, 0] == -6.0


def test_map_file_loads_and_runs_with_its_mounts_aims_and_kinds():
    spec = load_map(WAREHOUSE)
    assert spec.name == "warehouse" and len(spec.cameras) == 4 and obstacle_kind("shelf").pattern == "stripes"
    env = PoseTrackingEnv(str(WAREHOUSE), num_envs=2, num_cameras=4, seed=0)
    td = env.reset()
    pose = td[keys.POSE]  # x, y, z, pitch, yaw, zoom
    assert torch.allclose(pose[:, 3, 3:5], torch.tensor([-20.0, -30.0]))  # the mount's given initial aim
    assert env.world.state.layout.box_kind[0, 0] == KIND["shelf"]
    assert env.world.state.layout.box_texture_seed[0].tolist() == [-1, 7, -1, -1]
    with pytest.raises(ValueError, match="num_cameras=3 is not allowed on map 'warehouse': it has mounts for 4 "
                                         "cameras"):
        PoseTrackingEnv(str(WAREHOUSE), num_envs=1, num_cameras=3)


def test_two_maps_with_the_same_ground_get_their_own_textures():
    a = MapSpec(name="tex_a", bounds_m=(-5.0, 5.0, -5.0, 5.0), route=((-4.0, -4.0), (4.0, 4.0)))
    b = dataclasses.replace(a, name="tex_b")
    assert a.layout(1, 2).texture_seed != b.layout(1, 2).texture_seed


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("name: x\nbounds_m: [0, 1, 0, 1]\n", r"lacks route \(required fields of MapSpec: name, bounds_m, route\)"),
        ("name: x\nbounds_m: [0, 10, 0, 10]\nroute: [[1, 1], [9, 9]]\nboxes:\n  - {x_m: 1, y_m: 1, "
         "half_size_m: [1, 1, 1], colour: [1, 0, 0]}\n", r"boxes\[0\]\.colour is not a field of Box; fields: x_m"),
        ("name: x\nbounds_m: [0, 10, 0, 10]\nroute: [[1, 1], [9, 9]]\nboxes:\n  - {x_m: 1, y_m: 1, "
         "half_size_m: [1, 1, 1], kind: kiosk_x}\n", r"boxes\[0\]\.kind='kiosk_x' is not a registered obstacle kind"),
        ("name: x\nbounds_m: [0, 10, 0, 10]\nroute: [[1, 1], [9, 9]]\ncylinders:\n  - {x_m: 1, y_m: 1, "
         "radius_m: 1, z_top_m: 2, color: [2, 0, 0]}\n", r"cylinders\[0\]\.color=\(2, 0, 0\) is not allowed: expected "
                                                        r"an RGB colour"),
        ("name: x\nbounds_m: [0, 10, 0, 10]\nroute: [[1, 1], [19, 9]]\n", r"route\[1\]=\[19, 9\] is outside bounds_m"),
        ("name: x\nbounds_m: [0, 10, 0, 10]\nroute: [[1, 1], [9, 9]]\ncameras: {ring: {height_m: -1}}\n",
         r"cameras\.height_m=-1 is not allowed: expected a number > 0"),
        ("name: x\nbounds_m: [0, 10, 0, 10]\nroute: [[1, 1], [9, 9]]\nground_kind: lava\n",
         r"ground_kind='lava' is not a registered ground kind"),
        ("name: [x\n", r"is not valid YAML"),
    ],
)
def test_map_file_errors_name_the_file_and_the_field(tmp_path, text, message):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(ValueError, match=message) as info:
        load_map(path)
    assert "\n" not in str(info.value)
    if "YAML" not in message:
        assert str(info.value).startswith(f"{path}: ")


def test_a_kind_registered_twice_with_another_look_is_refused():
    register_obstacle_kind(ObstacleKind("test_stall", pattern="dots"), replace=True)
    with pytest.raises(ValueError, match="obstacle kind 'test_stall' is already registered"):
        register_obstacle_kind(ObstacleKind("test_stall", pattern="plain"))


def test_a_users_map_reaches_a_fresh_worker_process(tmp_path):
    # What a collector or Ray worker gets: the pickled env factory, in a process without the map.
    from pamc_torchrl.modules import HoldStill
    from pamc_torchrl.training.collectors import TrackingEnvFactory

    import_scenario_modules([str(PLAZA)])
    factory = TrackingEnvFactory("pose", "plaza", policy=HoldStill(), seed=0, scenario_modules=[str(PLAZA)],
                                 num_envs=2, num_cameras=5, max_steps=10)
    (tmp_path / "factory.pkl").write_bytes(pickle.dumps(factory))
    child = ("import pickle, sys; factory = pickle.load(open(sys.argv[1], 'rb')); env = factory(0); "
             "print(env.base_env.scenario.name, tuple(env.rollout(3).shape))")
    done = subprocess.run([sys.executable, "-c", child, str(tmp_path / "factory.pkl")], cwd=tmp_path,
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["plaza", "(2,", "3)"]


def test_recipes_evaluate_a_users_map_without_a_wrapper(tmp_path):
    evaluate = [sys.executable, str(REPO / "recipes" / "evaluate.py")]
    done = subprocess.run([*evaluate, "episodes=2", "max_steps=5", f"scenario_modules=[{PLAZA}]", "scenario=plaza", "num_cameras=3",
                           f"output_dir={tmp_path / 'plaza'}"], cwd=REPO, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert '"scenario": "plaza"' in (tmp_path / "plaza" / "metrics.json").read_text()
    # the shipped full system on a map file, rendered by SAPIEN
    done = subprocess.run([*evaluate, "env=sapien", "policy=ours", "episodes=1", "max_steps=3", f"scenario={WAREHOUSE}",
                           f"output_dir={tmp_path / 'warehouse'}"], cwd=REPO, capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 0, done.stderr
    assert '"scenario": "' + str(WAREHOUSE) in (tmp_path / "warehouse" / "metrics.json").read_text()
    # make table hands the modules on to each evaluation it starts
    table = subprocess.run([sys.executable, str(REPO / "recipes" / "make_table.py"), f"scenario_modules=[{PLAZA}]",
                            f"maps=[plaza,{WAREHOUSE}]", "only=[triangulation]", "episodes=1", "max_steps=5", "workers=1",
                            "validation.rows=[triangulation]", "validation.scenarios=[courtyard]", "validation.episodes=1",
                            f"output={tmp_path / 'table'}", f"runs_dir={tmp_path / 'runs'}", f"python={sys.executable}"],
                           cwd=REPO, capture_output=True, text=True, timeout=300)
    assert table.returncode == 0, table.stdout[-2000:] + table.stderr[-2000:]
    table_md = (tmp_path / "table.md").read_text()
    assert "plaza" in table_md and "warehouse" in table_md
    test_part, validation_part = table_md.split("## Validation worlds", 1)  # reported apart from the test maps
    assert "| Courtyard |" in validation_part and "Courtyard" not in test_part.split("## Test maps", 1)[1]
    validation = json.loads((tmp_path / "runs" / "validation" / "triangulation_courtyard" / "metrics.json").read_text())
    assert validation["settings"]["seed"] == 1_000_000 and validation["settings"]["early_termination"] is False


def test_a_map_written_to_a_file_reads_back_the_same(tmp_path):
    import yaml

    import_scenario_modules([str(PLAZA)])  # plaza uses the 'kiosk' kind, which travels with the file
    from pamc_torchrl.world.scenarios import SCENARIOS as registry

    plaza = next(s for s in registry.values() if s.name == "plaza")
    spec = load_map(WAREHOUSE)
    for original in (spec, plaza.sample.__self__):
        path = tmp_path / f"{original.name}.yaml"
        path.write_text(yaml.safe_dump(original.to_dict(), sort_keys=False))
        assert load_map(path) == original


_OPEN_ROUTE = ((-6.0, -3.0), (6.0, -3.0), (6.0, 3.0), (-6.0, 3.0))


@pytest.mark.parametrize("obstacles", ["cylinders", "boxes", "none"])
def test_maps_without_boxes_or_cylinders_are_checked_and_run(obstacles):
    """Zero box or cylinder slots (issue 41): the checks and the sight lines used to raise in ``amax``."""
    pole = Cylinder(0.0, -3.0, 0.3, 2.0)  # on route segment 0
    crate = Box(0.0, 3.0, (0.4, 0.4, 0.5))  # on route segment 2
    kwargs = {"cylinders": {"cylinders": (pole,)}, "boxes": {"boxes": (crate,)}, "none": {}}[obstacles]
    spec = MapSpec(name=f"no_slots_{obstacles}", bounds_m=(-8.0, 8.0, -5.0, 5.0), route=_OPEN_ROUTE, **kwargs)
    expected = {
        "cylinders": ["no_slots_cylinders: route segment 0 [-6.0, -3.0] -> [6.0, -3.0] passes 0.00 m from an "
                      "obstacle (route_clearance_m=0.5)"],
        "boxes": ["no_slots_boxes: route segment 2 [6.0, 3.0] -> [-6.0, 3.0] passes 0.00 m from an obstacle "
                  "(route_clearance_m=0.5)"],
        "none": [],
    }[obstacles]
    assert check_scenario(spec.scenario()) == expected
    assert check_scenario(dataclasses.replace(spec, route=((-6.0, 0.0), (6.0, 0.0))).scenario()) == []
    assert PoseTrackingEnv(spec.scenario(), num_envs=2).rollout(3).shape == (2, 3)
    # A sight line across the map is blocked exactly where an obstacle stands between.
    layout = spec.layout(1, 2)
    cameras = torch.tensor([[[0.0, -4.5, 1.0], [0.0, 4.5, 1.0]]])
    body = torch.tensor([[[0.0, 0.0, 0.3], [0.0, 0.0, 0.7]]])
    blocked = sightlines_blocked(layout, cameras, body)
    assert blocked.tolist() == [[[obstacles == "cylinders"] * 2, [obstacles == "boxes"] * 2]]
    assert segments_blocked(layout, cameras, body.expand(1, 2, 3)).tolist() == [[obstacles == "cylinders",
                                                                                obstacles == "boxes"]]


def test_random_waypoints_on_a_map_without_obstacles():
    """A scenario with random waypoints (``K = 0``) and no obstacle slots samples free points."""
    spec = MapSpec(name="no_slots_waypoints", bounds_m=(-8.0, 8.0, -5.0, 5.0), route=_OPEN_ROUTE)

    def sample(num_envs, num_cameras, gen, device):
        layout = spec.layout(num_envs, num_cameras, device)
        layout.route_xy_m = torch.zeros(num_envs, 0, 2, device=device)
        return layout

    scenario = Scenario("no_slots_waypoints", True, sample)
    assert check_scenario(scenario) == []
    assert PoseTrackingEnv(scenario, num_envs=2).rollout(4).shape == (2, 4)
