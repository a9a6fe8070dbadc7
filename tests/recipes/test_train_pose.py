"""recipes/train_pose.py and recipes/evaluate.py: Hydra configs, a 2-iteration run that resumes, metrics.json."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import torch
from hydra import compose, initialize_config_dir
from recipe_loading import load_recipe

from pamc_torchrl.training import evaluate_config, load_pose_controller, read_csv_log, train_pose_config

REPO = Path(__file__).resolve().parents[2]
CONF = REPO / "recipes" / "conf"
NUM_ENVS, ROLLOUT_STEPS = 4, 5
FRAMES_PER_ITERATION = NUM_ENVS * ROLLOUT_STEPS


def _compose(config_name: str, overrides: list[str]):
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        return compose(config_name=config_name, overrides=overrides)


def test_train_pose_yaml_matches_its_schema_and_the_authors_settings():
    cfg = train_pose_config(_compose("train_pose", ["env.num_envs=64", "loss.gamma=0.95"]))
    assert cfg.env.num_envs == 64 and cfg.loss.gamma == 0.95
    defaults = train_pose_config(_compose("train_pose", []))
    assert defaults == train_pose_config(None)  # the yaml and the dataclass defaults agree
    # authors' gamma, entropy, rollout length and Bi-GRU size; lr 2e-3 and DAgger are the tuned recipe
    assert (defaults.loss.gamma, defaults.loss.entropy_coeff, defaults.collector.rollout_steps) == (0.9, 0.01, 20)
    assert (defaults.optim.lr, defaults.imitation.coeff) == (2e-3, 5.0)
    assert defaults.model.hidden_size == 128 and defaults.env.scenario == "random_room"
    with pytest.raises(Exception, match="not_a_field"):
        train_pose_config(_compose("train_pose", ["+env.not_a_field=1"]))


def test_evaluate_yaml_matches_its_schema():
    cfg = evaluate_config(_compose("evaluate", ["policy=triangulation", "scenario=urban_city", "num_cameras=6"]))
    assert (cfg.policy, cfg.scenario, cfg.num_cameras, cfg.env) == ("triangulation", "urban_city", 6, "pose")
    assert cfg.output_dir.endswith("triangulation_pose_urban_city_n6_s0")
    assert cfg.switcher.mode == "episode" and cfg.episodes >= 20


def test_evaluate_consensus_gate_is_for_ours_only():
    assert evaluate_config(_compose("evaluate", [])).consensus_deg is None
    cfg = evaluate_config(_compose("evaluate", ["policy=ours", "env=sapien", "consensus_deg=20"]))
    assert cfg.consensus_deg == 20.0
    with pytest.raises(ValueError, match="policy=ours only, got policy=sv"):
        evaluate_config(_compose("evaluate", ["policy=sv", "env=sapien", "consensus_deg=20"]))
    with pytest.raises(ValueError, match="consensus_deg"):
        evaluate_config(_compose("evaluate", ["policy=ours", "env=sapien", "consensus_deg=-1"]))


def test_evaluate_onset_gate_is_for_ours_only():
    assert evaluate_config(_compose("evaluate", ["policy=ours", "env=sapien"])).onset_steps is None
    assert evaluate_config(_compose("evaluate", ["policy=ours", "env=sapien", "onset_steps=2"])).onset_steps == 2
    with pytest.raises(ValueError, match="onset_steps=2 relabels .* policy=ours only, got policy=sv"):
        evaluate_config(_compose("evaluate", ["policy=sv", "env=sapien", "onset_steps=2"]))
    with pytest.raises(ValueError, match="onset_steps"):
        evaluate_config(_compose("evaluate", ["policy=ours", "env=sapien", "onset_steps=0"]))


def test_evaluate_still_view_gate_is_the_system_files_and_for_ours_only():
    from pamc_torchrl.training.system import StillViewGateSpec

    cfg = evaluate_config(_compose("evaluate", []))
    assert cfg.still_view is None and cfg.still_view_share is None and cfg.still_view_lags is None  # the file's
    shipped = StillViewGateSpec(max_changed_share=0.0, lags=(1, 2, 3, 4, 5, 6, 7, 8), delta=8.0)
    assert evaluate_config(_compose("evaluate", ["policy=ours", "env=sapien"])).system_spec().gates.still_view == shipped
    off = evaluate_config(_compose("evaluate", ["policy=ours", "env=sapien", "still_view=false"])).system_spec()
    assert off.gates.still_view is None and off.memory is not None  # only the gate is off
    with pytest.raises(ValueError, match="still_view=True relabels .* policy=ours only, got policy=gt_gate"):
        evaluate_config(_compose("evaluate", ["policy=gt_gate", "env=sapien", "still_view=true"]))
    with pytest.raises(ValueError, match="still_view_share"):
        evaluate_config(_compose("evaluate", ["policy=ours", "env=sapien", "still_view_share=1.5"]))
    with pytest.raises(ValueError, match="still_view_share=0.1 sets StillViewGate, which still_view=false turns off"):
        evaluate_config(_compose("evaluate", ["policy=ours", "env=sapien", "still_view=false", "still_view_share=0.1"]))
    lags = evaluate_config(_compose("evaluate", ["policy=ours", "env=sapien", "still_view_lags=[1,2,3]"]))
    assert lags.still_view_lags == [1, 2, 3]
    assert lags.system_spec().gates.still_view == StillViewGateSpec(0.0, (1, 2, 3), 8.0)
    for bad, match in (("[0]", r"still_view_lags\[0\]=0"), ("[]", "still_view_lags=\\[\\]")):
        with pytest.raises(ValueError, match=match):
            evaluate_config(_compose("evaluate", ["policy=ours", "env=sapien", f"still_view_lags={bad}"]))


def test_evaluate_switcher_overrides_keep_the_system_files_exposure():
    from pamc_torchrl.training.system import ExposureSpec

    system = REPO / "docs" / "runs" / "exposure" / "systems" / "gain120x8.yaml"
    exposure = ExposureSpec(target_mean=120, max_gain=8)
    assert evaluate_config(_compose("evaluate", ["policy=ours", "env=sapien", f"system={system}"])
                           ).system_spec().switcher.exposure == exposure
    for override in ("switcher_checkpoint=own", "vision_checkpoint=checkpoints/ablation_mv.pt"):
        spec = evaluate_config(_compose("evaluate", ["policy=ours", "env=sapien", f"system={system}", override])
                               ).system_spec()
        assert spec.switcher.file == "own" and spec.switcher.exposure == exposure


def test_evaluate_memory_start_at_aim_needs_the_memory():
    assert evaluate_config(_compose("evaluate", [])).memory_start_at_aim is None
    cfg = evaluate_config(_compose("evaluate", ["policy=ours", "env=sapien", "memory_start_at_aim=true"]))
    assert cfg.memory_start_at_aim is True and cfg.system_spec().memory.start_at_aim is True
    assert evaluate_config(_compose("evaluate", ["policy=triangulation", "pose_memory=true",
                                                 "memory_start_at_aim=false"])).memory_start_at_aim is False
    with pytest.raises(ValueError, match="memory_start_at_aim=True .* policy=triangulation runs without it"):
        evaluate_config(_compose("evaluate", ["policy=triangulation", "memory_start_at_aim=true"]))


def test_evaluate_memory_after_horizon_is_checked_and_vision_is_for_the_vision_policies():
    assert evaluate_config(_compose("evaluate", [])).memory_after_horizon is None
    assert evaluate_config(_compose("evaluate", ["policy=ours", "env=sapien", "memory_after_horizon=vision"])
                           ).memory_after_horizon == "vision"
    assert evaluate_config(_compose("evaluate", ["policy=triangulation", "pose_memory=true",
                                                 "memory_after_horizon=pose"])).memory_after_horizon == "pose"
    assert evaluate_config(_compose("evaluate", ["policy=triangulation", "pose_memory=true",
                                                 "memory_after_horizon=search"])).memory_after_horizon == "search"
    for overrides, match in ((["policy=ours", "env=sapien", "memory_after_horizon=sweep"], "memory_after_horizon"),
                             (["policy=triangulation", "pose_memory=true", "memory_after_horizon=vision"],
                              "policy=ours or gt_gate only, got policy=triangulation"),
                             (["policy=triangulation", "memory_after_horizon=pose"], "runs without it")):
        with pytest.raises(ValueError, match=match):
            evaluate_config(_compose("evaluate", overrides))


def test_evaluate_memory_motion_cue_pixels_overrides_the_files_and_is_for_the_rendered_systems():
    assert evaluate_config(_compose("evaluate", ["policy=ours", "env=sapien"])).system_spec().memory.motion_cue_pixels == 3
    cfg = evaluate_config(_compose("evaluate", ["policy=ours", "env=sapien", "memory_motion_cue_pixels=0"]))
    assert cfg.system_spec().memory.motion_cue_pixels == 0  # release 0.12's memory
    for overrides, match in ((["policy=ours", "env=sapien", "memory_motion_cue_pixels=-1"], "memory_motion_cue_pixels"),
                             (["policy=triangulation", "pose_memory=true", "memory_motion_cue_pixels=3"],
                              "policy=ours or gt_gate with the memory only, got policy=triangulation"),
                             (["policy=ours", "env=sapien", "pose_memory=false", "memory_motion_cue_pixels=3"],
                              "pose_memory=False")):
        with pytest.raises(ValueError, match=match):
            evaluate_config(_compose("evaluate", overrides))


def test_evaluate_switcher_threshold_is_checked_and_for_the_learned_switcher_only():
    from pamc_torchrl.validation import InvalidValueError

    assert evaluate_config(_compose("evaluate", ["policy=ours", "env=sapien", "switcher_threshold=0.4"])
                           ).switcher_threshold == 0.4
    with pytest.raises(ValueError, match="switcher_threshold"):
        evaluate_config(_compose("evaluate", ["policy=ours", "env=sapien", "switcher_threshold=1.0"]))
    cfg = evaluate_config(_compose("evaluate", ["policy=pose", "switcher_threshold=0.4"]))
    with pytest.raises(InvalidValueError, match="switcher_threshold=0.4 sets the learned switcher's threshold; policy=pose"):
        load_recipe("evaluate").evaluate(cfg)


def _tiny(tmp_path: Path, total_frames: int, resume: bool = False):
    return train_pose_config(_compose("train_pose", [
        f"output_dir={tmp_path / 'run'}", f"resume={str(resume).lower()}", "progress=false",
        f"env.num_envs={NUM_ENVS}", "env.num_cameras=3", "env.max_steps=8",
        "model.embed_size=8", "model.hidden_size=8", "model.head_size=8", "model.num_points=2",
        f"collector.rollout_steps={ROLLOUT_STEPS}", f"collector.total_frames={total_frames}",
        "imitation.coeff=0.5", "imitation.final_coeff=0.0", f"imitation.decay_frames={2 * FRAMES_PER_ITERATION}",
        "eval.every_iters=0", "eval.episodes=2", "eval.max_steps=4", "eval.num_cameras=3",
        "checkpoint.every_iters=1", f"checkpoint.export_path={tmp_path / 'export' / 'pose.pt'}",
    ]))


def test_two_iterations_write_a_checkpoint_that_resume_continues(tmp_path):
    recipe = load_recipe("train_pose")
    summary = recipe.train(_tiny(tmp_path, total_frames=2 * FRAMES_PER_ITERATION))
    assert (summary["iteration"], summary["frames"]) == (2, 2 * FRAMES_PER_ITERATION)
    run = tmp_path / "run"
    for name in ("checkpoint.pt", "metrics.csv", "summary.json", "references.json", "train_curve.png"):
        assert (run / name).is_file(), name
    log = read_csv_log(run / "metrics.csv")
    assert log["iteration"] == [1.0, 2.0]
    assert log["imitation_coeff"] == [0.5, 0.25]
    assert 0.0 <= log["eval_random_room_success_pose"][-1] <= 1.0
    saved = torch.load(run / "checkpoint.pt", weights_only=True)
    assert saved["state"]["iteration"] == 2 and saved["config"]["env"]["num_envs"] == NUM_ENVS
    weight = saved["model"]["module.policy_head.2.weight"].clone()

    resumed = recipe.train(_tiny(tmp_path, total_frames=3 * FRAMES_PER_ITERATION, resume=True))
    assert (resumed["iteration"], resumed["frames"]) == (3, 3 * FRAMES_PER_ITERATION)
    log = read_csv_log(run / "metrics.csv")
    assert log["iteration"] == [1.0, 2.0, 3.0] and log["imitation_coeff"][-1] == 0.0
    after = torch.load(run / "checkpoint.pt", weights_only=True)
    assert after["state"]["iteration"] == 3
    assert after["optimizer"]["state"][0]["step"] == 3  # Adam continued, not restarted
    assert not torch.equal(after["model"]["module.policy_head.2.weight"], weight)

    controller, data = load_pose_controller(tmp_path / "export" / "pose.pt")
    assert controller.config.hidden_size == 8 and data["summary"]["iteration"] == 3
    import yaml

    described = yaml.safe_load((tmp_path / "export" / "pose.yaml").read_text())
    from pamc_torchrl.training.schedule import git_commit, provenance

    # enough to rebuild it: this process's command line (pytest's, here) and the checked-out commit
    assert described["command"] == provenance()["command"] and described["commit"] == git_commit()


def test_resume_without_a_checkpoint_is_a_clear_error(tmp_path):
    from pamc_torchrl.training import CheckpointError

    with pytest.raises(CheckpointError, match="does not exist"):
        load_recipe("train_pose").train(_tiny(tmp_path, total_frames=FRAMES_PER_ITERATION, resume=True))


def test_false_seeing_labels_train_and_need_the_occlusion_mode(tmp_path):
    from pamc_torchrl.modules import FalseSeeingSwitcher, RandomSwitcher

    recipe = load_recipe("train_pose")
    cfg = _tiny(tmp_path, total_frames=FRAMES_PER_ITERATION)
    cfg.switcher.mode = "occlusion"
    assert isinstance(recipe.make_phase1_switcher(cfg), RandomSwitcher)
    cfg.switcher.false_seeing.enabled = True
    cfg.switcher.false_seeing.start_probability = 0.5
    switcher = recipe.make_phase1_switcher(cfg)
    assert isinstance(switcher, FalseSeeingSwitcher) and switcher.start_probability == 0.5
    summary = recipe.train(cfg)
    assert summary["iteration"] == 1
    with pytest.raises(ValueError, match="switcher.mode=occlusion"):
        train_pose_config(_compose("train_pose", ["switcher.false_seeing.enabled=true"]))
    with pytest.raises(ValueError, match="switcher.false_seeing.drift"):
        train_pose_config(_compose("train_pose", ["switcher.mode=occlusion", "switcher.false_seeing.drift=2"]))


@pytest.mark.parametrize("policy", ["oracle", "triangulation", "hold_still", "random", "pose"])
def test_evaluate_writes_metrics_json(tmp_path, policy):
    from pamc_torchrl.modules import PoseController
    from pamc_torchrl.training import export_pose_controller

    checkpoint = export_pose_controller(tmp_path / "pose.pt", PoseController(embed_size=8, hidden_size=8, head_size=8),
                                        config={}, summary={})
    cfg = evaluate_config(_compose("evaluate", [
        f"policy={policy}", "scenario=urban_city", "episodes=3", "max_steps=30", "num_cameras=3", "seed=5",
        f"checkpoint={checkpoint}", f"output_dir={tmp_path / 'eval'}",
    ]))
    result = load_recipe("evaluate").evaluate(cfg)
    saved = json.loads((tmp_path / "eval" / "metrics.json").read_text())
    assert saved["settings"]["policy"] == policy and saved["settings"]["episodes"] == 3
    assert len(saved["per_camera"]["mean_error_deg"]) == 3
    blind = saved["per_controller"]["pose"]
    assert saved["blind_cameras"] == blind
    share = blind["fraction_of_steps"] + saved["per_controller"]["vision"]["fraction_of_steps"]
    assert share == pytest.approx(1.0)
    assert saved["per_controller"]["vision"]["success_rate"] == 1.0  # the VirtualTracker side
    assert result["mean_error_deg"] == saved["mean_error_deg"]
    if policy == "oracle":
        assert blind["mean_error_deg"] < 4.0


def test_evaluate_pose_memory_acts_only_where_nobody_sees(tmp_path):
    """pose_memory=true with the occlusion labels on street changes the run; episode mode (someone always sees) not."""
    errors = {}
    for mode in ("occlusion", "episode"):
        for memory in ("false", "true"):
            cfg = evaluate_config(_compose("evaluate", [
                "policy=hold_still", "scenario=street", "episodes=4", "max_steps=150", "num_cameras=4", "seed=0",
                f"switcher.mode={mode}", "early_termination=false", f"pose_memory={memory}",
                f"output_dir={tmp_path / mode / memory}"]))
            errors[mode, memory] = load_recipe("evaluate").evaluate(cfg)["mean_error_deg"]
    assert errors["episode", "true"] == errors["episode", "false"]
    assert errors["occlusion", "true"] != errors["occlusion", "false"]


@pytest.mark.parametrize(("policy", "setting", "expected"), [
    ("ours", "null", True), ("gt_gate", "null", True), ("ours", "false", False), ("gt_gate", "false", False)])
def test_the_shipped_system_uses_the_pose_memory_of_its_file(policy, setting, expected):
    cfg = evaluate_config(_compose("evaluate", [f"policy={policy}", "env=sapien", f"pose_memory={setting}"]))
    assert (cfg.system_spec().memory is not None) is expected


def test_evaluate_pose_memory_needs_a_pose_side():
    from pamc_torchrl.validation import InvalidValueError

    cfg = evaluate_config(_compose("evaluate", ["policy=kcf", "env=sapien", "pose_memory=true"]))
    with pytest.raises(InvalidValueError, match="pose_memory=true wraps the pose side; policy=kcf"):
        load_recipe("evaluate").evaluate(cfg)


def test_evaluate_early_termination_off_keeps_lost_episodes_running(tmp_path):
    """random_room ends an episode once < 2 cameras track; early_termination=false runs it to max_steps."""
    steps = {}
    for flag in ("null", "false"):
        cfg = evaluate_config(_compose("evaluate", [
            "policy=random", "scenario=random_room", "episodes=6", "max_steps=60", "num_cameras=4", "seed=0",
            "switcher.min_blind=3", f"early_termination={flag}", f"output_dir={tmp_path / flag}"]))
        steps[flag] = load_recipe("evaluate").evaluate(cfg)["camera_steps"]
    assert steps["false"] == 6 * 60 * 4
    assert steps["null"] < steps["false"]  # three randomly turning cameras lose the target: episodes end


def test_two_worker_processes_train(tmp_path):
    """collector.backend=multiprocess: each batch holds both workers' worlds."""
    cfg = _tiny(tmp_path, total_frames=2 * 2 * FRAMES_PER_ITERATION)
    cfg.collector.backend, cfg.collector.num_workers = "multiprocess", 2
    summary = load_recipe("train_pose").train(cfg)
    assert (summary["iteration"], summary["frames"]) == (2, 2 * 2 * FRAMES_PER_ITERATION)


def test_workers_act_with_the_learners_new_weights():
    """What the recipes rely on after each update: ``update_policy_weights_`` reaches the workers."""
    from pamc_torchrl.envs import keys
    from pamc_torchrl.modules import PoseController
    from pamc_torchrl.modules.policy import make_phase1_policy
    from pamc_torchrl.evaluation import make_base_env
    from pamc_torchrl.training.collectors import CollectorBackend, TrackingEnvFactory, make_collector

    controller = PoseController(embed_size=8, hidden_size=8, head_size=8, num_points=2)
    spec_env = make_base_env("pose", "garden", num_envs=1, num_cameras=3, max_steps=8, seed=0)
    policy = make_phase1_policy(spec_env, controller, seed=0)
    env_fn = TrackingEnvFactory("pose", "garden", policy=policy, seed=0, num_threads=1, num_envs=2,
                                num_cameras=3, max_steps=8)
    collector = make_collector(env_fn, policy, frames_per_batch=2 * 2 * 3, total_frames=-1,
                               backend=CollectorBackend("multiprocess", 2))
    try:
        batches = iter(collector)
        assert torch.any(next(batches)[keys.POSE_STATE_VALUE] != 0)
        with torch.no_grad():
            for parameter in controller.parameters():
                parameter.zero_()  # the value head now says 0 everywhere
        collector.update_policy_weights_()
        assert torch.all(next(batches)[keys.POSE_STATE_VALUE] == 0), "the workers still act with the old weights"
    finally:
        collector.shutdown()


def test_false_seeing_settings_default_to_the_switchers_defaults():
    import inspect
    from dataclasses import asdict

    from pamc_torchrl.modules import FalseSeeingSwitcher
    from pamc_torchrl.training.config import FalseSeeingSettings

    defaults = {k: v for k, v in asdict(FalseSeeingSettings()).items() if k != "enabled"}
    signature = inspect.signature(FalseSeeingSwitcher).parameters
    assert defaults == {k: signature[k].default for k in defaults}


def test_evaluate_memory_zoom_is_minimum_range_overrides_the_files_and_needs_the_memory():
    cfg = evaluate_config(_compose("evaluate", ["policy=ours", "env=sapien", "memory_zoom_is_minimum_range=true"]))
    assert cfg.system_spec().memory.zoom_is_minimum_range is True
    cfg = evaluate_config(_compose("evaluate", ["policy=ours", "env=sapien", "memory_zoom_is_minimum_range=false"]))
    assert cfg.system_spec().memory.zoom_is_minimum_range is False
    for overrides, match in ((["policy=ours", "env=sapien", "memory_zoom_is_minimum_range=maybe"],
                              "memory_zoom_is_minimum_range"),
                             (["policy=triangulation", "memory_zoom_is_minimum_range=true"], "runs without it")):
        with pytest.raises(ValueError, match=match):
            evaluate_config(_compose("evaluate", overrides))


def test_evaluate_memory_track_prior_weight_overrides_the_files_and_needs_the_memory():
    cfg = evaluate_config(_compose("evaluate", ["policy=ours", "env=sapien", "memory_track_prior_weight=0.5"]))
    assert cfg.system_spec().memory.track_prior_weight == 0.5
    cfg = evaluate_config(_compose("evaluate", ["policy=triangulation", "pose_memory=true",
                                                "memory_track_prior_weight=0.5"]))
    assert cfg.memory_track_prior_weight == 0.5
    for overrides, match in ((["policy=ours", "env=sapien", "memory_track_prior_weight=-1"], "memory_track_prior_weight"),
                             (["policy=triangulation", "memory_track_prior_weight=0.5"], "runs without it")):
        with pytest.raises(ValueError, match=match):
            evaluate_config(_compose("evaluate", overrides))
