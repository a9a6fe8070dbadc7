"""Bad command lines of the Hydra recipes: one line naming the override and what is allowed, exit 2,
no traceback (pamc_torchrl.training.cli.hydra_recipe)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from pamc_torchrl.training import evaluate_config, train_pose_config
from pamc_torchrl.training.cli import RecipeConfigError, check_overrides
from pamc_torchrl.training.vision_config import train_vision_config
from pamc_torchrl.validation import InputError

REPO = Path(__file__).resolve().parents[2]
CONF = REPO / "recipes" / "conf"


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        (["episodes=0"], r"^episodes=0 is not allowed: expected an integer >= 1 \(one parallel world per episode\) "
                         r"\(override 'episodes=0'\)$"),
        (["episodes=abc"], r"^episodes='abc' \(override 'episodes=abc'\): Value 'abc' of type 'str' could not be "
                           r"converted to Integer$"),
        (["seed=abc"], r"^seed='abc' \(override 'seed=abc'\): .*could not be converted to Integer$"),
        (["seed=-1"], r"^seed=-1 is not allowed: expected an integer in \[0, 18446744073709551615\] "
                      r"\(override 'seed=-1'\)$"),
        (["foo=1"], r"^foo is not a setting of this recipe \(override 'foo=1'\); settings in conf/evaluate.yaml: "
                    r"policy, env, scenario, episodes,"),
        (["switcher.foo=2"], r"^switcher.foo is not a setting of this recipe \(override 'switcher.foo=2'\); settings "
                             r"of switcher in conf/evaluate.yaml: mode, min_blind, max_blind, see_probability$"),
        (["+foo=1"], r"^foo is not a setting of this recipe \(override '\+foo=1'\)$"),
        (["episodes=[1,"], r"^cannot parse the override 'episodes=\[1,': .* \(write key=value, e.g. episodes=2\)$"),
        (["scenario=moon"], r"^scenario='moon' is not a known scenario; valid scenarios: \[.*'garden', .*'random_room', "
                            r".*'urban_city'.*\] \(override 'scenario=moon'\)$"),
        (["env=gym"], r"^env='gym' is not allowed: expected one of 'pose', 'sapien' \(override 'env=gym'\)$"),
        (["device=tpu"], r"^device='tpu' is not a torch device: expected 'cpu', 'cuda', 'cuda:<index>' or 'mps' "
                         r"\(override 'device=tpu'\)$"),
        (["early_termination=maybe"], r"^early_termination='maybe' \(override 'early_termination=maybe'\): Value "
                                      r"'maybe' is not a valid bool"),
        (["switcher.mode=x"], r"^switcher.mode='x' is not allowed: expected one of 'episode', 'step', 'occlusion' "
                              r"\(override 'switcher.mode=x'\)$"),
        (["num_cameras=1"], r"^num_cameras=1 is not allowed: expected an integer >= 2 \(override 'num_cameras=1'\)$"),
    ],
)
def test_evaluate_overrides(overrides, message):
    with pytest.raises(RecipeConfigError, match=message):
        check_overrides(CONF, "evaluate", overrides, evaluate_config)


@pytest.mark.parametrize(
    ("name", "schema", "override", "message"),
    [
        ("train_pose", train_pose_config, "optim.lr=0", r"^optim.lr=0.0 is not allowed: expected a number > 0 "
                                                        r"\(override 'optim.lr=0'\)$"),
        ("train_pose", train_pose_config, "loss.gamma=2", r"^loss.gamma=2.0 is not allowed: expected a number in "
                                                          r"\[0.0, 1.0\]"),
        ("train_pose", train_pose_config, "collector.backend=slurm", r"^collector.backend='slurm' is not allowed: "
                                                                     r"expected one of 'single', 'multiprocess', 'ray'"),
        ("train_pose", train_pose_config, "env.num_envs=0", r"^env.num_envs=0 is not allowed: expected an integer >= 1 "
                                                            r"\(override 'env.num_envs=0'\)$"),
        ("train_vision", train_vision_config, "env.resolution=[1]", r"^env.resolution=\[1\] is not allowed: expected "
                                                                    r"\[height, width\]"),
        ("train_vision", train_vision_config, "dagger.beta_start=3", r"^dagger.beta_start=3.0 is not allowed"),
        ("train_vision", train_vision_config, "env.shader=fancy", r"^env.shader='fancy' is not allowed: expected one "
                                                                  r"of 'minimal', 'default'"),
    ],
)
def test_training_overrides(name, schema, override, message):
    with pytest.raises(RecipeConfigError, match=message):
        check_overrides(CONF, name, [override], schema)


def test_valid_overrides_pass_through():
    cfg = check_overrides(CONF, "evaluate", ["episodes=3", "switcher.mode=step"], evaluate_config)
    assert cfg.episodes == 3 and cfg.switcher.mode == "step"


def test_ours_evaluates_the_system_files_switcher_unless_told_otherwise(tmp_path):
    from pamc_torchrl.training.config import EvaluateConfig
    from pamc_torchrl.training.system import SystemFileError

    spec = EvaluateConfig(policy="ours").system_spec()
    exposed = ", exposed to mean 120 (gain <= 8)"  # the system file's switcher.exposure, kept by every override
    assert spec.switcher.file == "checkpoints/switcher.pt" and spec.switcher_description() == spec.switcher.file + exposed
    assert EvaluateConfig(policy="ours", switcher_checkpoint="own").system_spec().switcher.file == "own"
    assert EvaluateConfig(policy="ours", switcher_checkpoint="x.pt").system_spec().switcher.file == "x.pt"
    threshold = EvaluateConfig(policy="ours", switcher_threshold=0.7).system_spec().switcher
    assert threshold.file == "checkpoints/switcher.pt" and threshold.threshold == 0.7
    # another vision controller: its own switcher (unless one is named), the file's gates and memory
    mine = EvaluateConfig(policy="ours", vision_checkpoint="mine.pt").system_spec()
    assert (mine.vision, mine.switcher.file, mine.switcher_description()) == ("mine.pt", "own", "mine.pt's own" + exposed)
    assert mine.gates == spec.gates and mine.memory == spec.memory
    assert EvaluateConfig(policy="ours", vision_checkpoint="checkpoints/vision_controller.pt").system_spec() == spec
    assert EvaluateConfig(policy="ours", checkpoint="p.pt").system_spec().pose == "p.pt"
    # the ablations: their own file, with its own switcher, no gates, no memory
    mv = EvaluateConfig(policy="mv").system_spec()
    assert (mv.vision, mv.switcher.file, mv.memory, mv.gates.still_view) == ("checkpoints/ablation_mv.pt", "own", None,
                                                                              None)
    with pytest.raises(SystemFileError, match="system file .*nowhere.yaml' does not exist"):
        EvaluateConfig(policy="ours", system=str(tmp_path / "nowhere.yaml")).system_spec()


def _run(recipe: str, *overrides: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(REPO / "recipes" / f"{recipe}.py"), *overrides], cwd=REPO,
                          capture_output=True, text=True, timeout=300)


@pytest.mark.parametrize(
    ("recipe", "override", "message"),
    [
        ("evaluate", "episodes=abc", "evaluate.py: error: episodes='abc' (override 'episodes=abc'): Value 'abc' of "
                                     "type 'str' could not be converted to Integer"),
        ("demo", "foo=1", "demo.py: error: foo is not a setting of this recipe (override 'foo=1'); settings in "
                          "conf/demo.yaml: system, scenario,"),
        ("make_table", "episodes=0", "make_table.py: error: episodes=0 is not allowed: expected an integer >= 1 "
                                     "(override 'episodes=0')"),
    ],
)
def test_command_line_errors_are_one_line(recipe, override, message):
    done = _run(recipe, override)
    assert done.returncode == 2, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(message), done.stderr
    assert "Traceback" not in done.stderr and "HYDRA_FULL_ERROR" not in done.stderr


def test_errors_while_running_are_one_line_too(tmp_path):
    # The policy is checked when the recipe starts, the checkpoint when it is loaded.
    done = _run("evaluate", "policy=nope")
    assert done.returncode == 2 and done.stderr.strip().splitlines() == [
        "evaluate.py: error: policy='nope' is not allowed: expected one of 'pose', 'oracle', 'hold_still', 'random', "
        "'triangulation', 'ours', 'sv', 'gt_gate', 'mv', 'sv_p', 'tld', 'csrt', 'kcf', 'mil' (override 'policy=nope')"]
    missing = tmp_path / "missing.pt"
    done = _run("evaluate", f"checkpoint={missing}", "episodes=1", "max_steps=2", f"output_dir={tmp_path}")
    assert done.returncode == 2 and done.stderr.strip().splitlines() == [
        f"evaluate.py: error: checkpoint {str(missing)!r} does not exist (or is not a file)"], done.stderr


def test_a_run_is_named_after_its_recipe(tmp_path):
    done = _run("evaluate", "episodes=1", "max_steps=2", f"output_dir={tmp_path}")
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "evaluate.log").is_file() and not (tmp_path / "cli.log").exists()


def test_hydra_flags_after_overrides_print_the_composed_config():
    """``train_vision.py schedule=full --cfg job``: the schedule's stages are in the printed config."""
    done = _run("train_vision", "schedule=full", "--cfg", "job")
    assert done.returncode == 0, done.stderr
    assert "name: full" in done.stdout and "dagger_recovery" in done.stdout


@pytest.mark.parametrize("recipe, schema", [("train_pose", train_pose_config), ("train_vision", train_vision_config)])
def test_training_recipes_refuse_to_choose_on_test_maps(recipe, schema):
    """The periodic evaluation picks best.pt: a held-out test map there is refused, the validation default is not."""
    with pytest.raises(InputError, match=r"^eval.scenarios=\['random_room', 'garden'\] is not allowed: garden is a "
                                         r"held-out test map; .* validation maps only"):
        check_overrides(CONF, recipe, ["eval.scenarios=[random_room,garden]"], schema)
    cfg = check_overrides(CONF, recipe, [], schema)
    assert cfg.eval.scenarios == ["random_room"] and cfg.eval.seed == 1_000_000
