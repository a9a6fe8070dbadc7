"""The A2C part's settings (``a2c``: critic warm-up, decaying regulariser) are checked with one-line errors, their
decay follows its rule, and the schedules a2c_warmup and more_dagger compose and validate stage by stage."""

from __future__ import annotations

from pathlib import Path

import pytest

from pamc_torchrl.training.cli import check_overrides
from pamc_torchrl.training.config import to_dict
from pamc_torchrl.training.schedule import parse_stages, stage_settings
from pamc_torchrl.training.vision_config import A2CSettings, train_vision_config
from pamc_torchrl.validation import InputError
from pamc_torchrl.world.maps import get_scenario

CONF = Path(__file__).resolve().parents[2] / "recipes" / "conf"
TEST_MAPS = ("garden", "urban_city")


@pytest.mark.parametrize("field, value, message", [
    ("critic_warmup_frames", -1, r"^a2c.critic_warmup_frames=-1 is not allowed: expected an integer >= 0$"),
    ("critic_warmup_lr", 0.0, r"^a2c.critic_warmup_lr=0.0 is not allowed: expected a number > 0$"),
    ("regularizer", "l2", r"^a2c.regularizer='l2' is not allowed: expected one of 'none', 'kl', 'imitation'$"),
    ("regularizer_coeff", -0.5, r"^a2c.regularizer_coeff=-0.5 is not allowed: expected a number >= 0.0$"),
    ("regularizer_decay", "cosine",
     r"^a2c.regularizer_decay='cosine' is not allowed: expected one of 'linear', 'exponential', 'constant'$"),
    ("regularizer_decay_frames", 0, r"^a2c.regularizer_decay_frames=0 is not allowed: expected an integer >= 1$"),
])
def test_bad_a2c_settings_name_the_field_the_value_and_what_is_allowed(field, value, message):
    with pytest.raises(InputError, match=message):
        train_vision_config({"a2c": {field: value}})


def test_a_critic_warmup_needs_an_a2c_part():
    with pytest.raises(InputError, match=r"^a2c.critic_warmup_frames=100 is not allowed with no A2C part: "
                                         r"collector.total_frames=500 must exceed dagger.frames=500"):
        train_vision_config({"a2c": {"critic_warmup_frames": 100}, "dagger": {"frames": 500},
                             "collector": {"total_frames": 500}})
    cfg = train_vision_config({"a2c": {"critic_warmup_frames": 100}, "collector": {"total_frames": 100}})
    assert cfg.a2c.critic_warmup_frames == 100  # a stage that is all warm-up


@pytest.mark.parametrize("decay, weights", [
    ("linear", [0.5, 0.375, 0.25, 0.0, 0.0]),
    ("exponential", [0.5, 0.5 * 0.5 ** 0.25, 0.5 * 0.5 ** 0.5, 0.25, 0.125]),
    ("constant", [0.5, 0.5, 0.5, 0.5, 0.5]),
])
def test_the_regularizer_weight_follows_its_decay(decay, weights):
    settings = A2CSettings(regularizer="kl", regularizer_coeff=0.5, regularizer_decay=decay,
                           regularizer_decay_frames=400)
    got = [settings.regularizer_weight(f) for f in (0, 100, 200, 400, 800)]
    assert got == pytest.approx(weights)
    assert settings.regularizer_weight(-80) == pytest.approx(0.5)  # before the joint updates: the start value
    settings.regularizer = "none"
    assert settings.regularizer_weight(0) == 0.0


def _stages(schedule: str) -> list:
    """Each stage's validated settings, as ``recipes/train_vision.py schedule=...`` would run them."""
    cfg = check_overrides(CONF, "train_vision", [f"schedule={schedule}",
                                                 "init_checkpoint=checkpoints/vision_controller.pt"],
                          train_vision_config)
    base = to_dict(cfg)
    out, init = [], cfg.init_checkpoint
    for index, stage in enumerate(parse_stages(base["schedule"]["stages"])):
        settings = stage_settings(base, stage, stage_dir=Path("runs/x/stages") / f"{index:02d}_{stage.name}",
                                  seed_offset=index, init_checkpoint=init)
        out.append(train_vision_config(settings))
        init = settings["checkpoint"]["export_path"]
    return out


def test_the_a2c_warmup_schedule_is_a_critic_warmup_then_the_papers_a2c_with_a_decaying_kl():
    warmup, joint = _stages("a2c_warmup")
    assert warmup.init_checkpoint == "checkpoints/vision_controller.pt"
    assert joint.init_checkpoint.endswith("00_critic_warmup/final.pt")
    # stage 0: all warm-up, no DAgger, no regulariser
    assert warmup.dagger.frames == 0 and warmup.a2c.critic_warmup_frames == warmup.collector.total_frames > 0
    assert warmup.a2c.regularizer == "none"
    # stage 1: the paper's A2C settings, the switcher's BCE beside it, KL to the start decaying to 0 within it
    assert joint.dagger.frames == 0 and joint.a2c.critic_warmup_frames == 0
    assert (joint.loss.gamma, joint.collector.rollout_steps, joint.loss.entropy_coeff, joint.optim.max_grad_norm) \
        == (0.95, 20, 0.001, 50.0)
    assert joint.switcher_loss.coeff > 0
    assert joint.a2c.regularizer == "kl" and joint.a2c.regularizer_decay == "linear"
    assert joint.a2c.regularizer_decay_frames < joint.collector.total_frames
    for stage in (warmup, joint):  # episodes run on after a loss; choices on validation maps only
        assert stage.env.early_termination is False
        assert stage.eval.seed == 1_000_000
        assert not set(stage.eval.scenarios) & set(TEST_MAPS)
        assert stage.env.scenario not in TEST_MAPS and get_scenario(stage.env.scenario).name == stage.env.scenario


def test_more_dagger_spends_the_same_world_steps_on_the_same_data():
    a2c = _stages("a2c_warmup")
    (dagger,) = _stages("more_dagger")
    assert dagger.collector.total_frames == dagger.dagger.frames == sum(s.collector.total_frames for s in a2c)
    assert dagger.dagger.beta_start == dagger.dagger.beta_end == 0.0  # the learner drives, as in the A2C stage
    for stage in a2c:
        assert (stage.env.scenario, stage.env.early_termination, stage.env.aim_kick_probability) == \
            (dagger.env.scenario, dagger.env.early_termination, dagger.env.aim_kick_probability)
        assert (stage.eval.scenarios, stage.eval.every_iters) == (dagger.eval.scenarios, dagger.eval.every_iters)
        assert stage.switcher_loss.coeff == dagger.switcher_loss.coeff
