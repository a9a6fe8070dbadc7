"""``TrackingWorld(compile=True)``: the torch.compile'd geometry gives the eager results."""

import pytest
import torch

from pamc_torchrl.envs import PoseTrackingEnv
from pamc_torchrl.modules import VirtualTracker
from pamc_torchrl.world import TrackingWorld
from pamc_torchrl.world import simulation
from pamc_torchrl.world.simulation import compiled_or_eager, measure_kernel


def _rollout_measurements(compile: bool, scenario: str, steps: int = 6):
    world = TrackingWorld(scenario, num_envs=64, num_cameras=4, compile=compile)
    gen = torch.Generator().manual_seed(3)
    world.reset(gen)
    out = []
    for _ in range(steps):
        m = world.measure()
        out.append(m)
        # Varied actions so the cameras turn and zoom; partial resets exercise the eager subset path.
        action = torch.randint(0, 11, (64, 4), generator=gen)
        world.step(action, gen)
        world.measure(world.reset(gen, torch.arange(64) % 5 == 0))
    return out


@pytest.mark.parametrize("scenario", ["random_room", "urban_city"])
def test_compiled_measure_matches_eager(scenario):
    eager, compiled = _rollout_measurements(False, scenario), _rollout_measurements(True, scenario)
    for e, c in zip(eager, compiled):
        # Fused kernels may round differently in the last bit; decisions must agree.
        torch.testing.assert_close(c.error_deg, e.error_deg, atol=1e-3, rtol=1e-5)
        torch.testing.assert_close(c.distance_m, e.distance_m, atol=1e-4, rtol=1e-5)
        torch.testing.assert_close(c.visible_fraction, e.visible_fraction, atol=1e-6, rtol=1e-4)
        assert torch.equal(c.in_view, e.in_view)
        assert torch.equal(c.visible, e.visible)


def test_env_compile_geometry_gives_the_same_rollout():
    def run(flag: bool):
        env = PoseTrackingEnv("garden", num_envs=8, num_cameras=3, seed=5, compile_geometry=flag)
        assert env.world.compiled is flag
        return env.rollout(10, VirtualTracker.from_env(env), break_when_any_done=False)

    eager, compiled = run(False), run(True)
    assert torch.equal(compiled["agents", "action"], eager["agents", "action"])
    torch.testing.assert_close(compiled["next", "agents", "reward"], eager["next", "agents", "reward"],
                               atol=1e-5, rtol=1e-5)


def test_compile_failure_falls_back_to_eager(monkeypatch):
    def broken_compile(fn, **kwargs):
        def fails(*args, **kw):
            raise RuntimeError("no C++ compiler found\nmore detail")
        return fails

    monkeypatch.setattr(simulation.torch, "compile", broken_compile)
    kernel = compiled_or_eager(measure_kernel)
    world = TrackingWorld("garden", num_envs=4, num_cameras=2)
    world.reset(torch.Generator().manual_seed(0))
    world._measure_kernel = kernel
    with pytest.warns(RuntimeWarning, match="no C\\+\\+ compiler found"):
        m = world.measure()
    world._measure_kernel = measure_kernel
    torch.testing.assert_close(m.error_deg, world.measure().error_deg, rtol=0, atol=0)
