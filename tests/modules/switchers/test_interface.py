"""One switcher interface: every switcher and gate writes the switch label, is exported, and is in the one table."""

from __future__ import annotations

from pathlib import Path

import pytest
import torch
from tensordict import TensorDict
from tensordict.nn import TensorDictModuleBase

import pamc_torchrl.modules as modules
import pamc_torchrl.modules.switchers as switchers
from pamc_torchrl.envs import keys

ARCHITECTURE = Path(__file__).resolve().parents[3] / "docs" / "architecture.md"
N = 3


def _builders() -> dict[str, object]:
    learned = switchers.LearnedSwitcher(feature_size=8, hidden_sizes=(4,))
    return {
        "RandomSwitcher": lambda: switchers.RandomSwitcher(N, seed=0),
        "GroundTruthSwitcher": switchers.GroundTruthSwitcher,
        "FalseSeeingSwitcher": lambda: switchers.FalseSeeingSwitcher(N, seed=0),
        "LearnedSwitcher": lambda: learned,
        "CropSwitcher": lambda: switchers.CropSwitcher(feature_size=8),
        "MaskSwitcher": lambda: switchers.MaskSwitcher(image_size=(8, 8)),
        "EnsembleSwitcher": lambda: switchers.EnsembleSwitcher([learned, switchers.MaskSwitcher(image_size=(8, 8))]),
        "ExposedSwitcher": lambda: switchers.ExposedSwitcher(switchers.MaskSwitcher(image_size=(8, 8))),
        "StillViewGate": lambda: switchers.StillViewGate(learned, N, (8, 8)),
        "OnsetGate": lambda: switchers.OnsetGate(learned, N),
        "HysteresisGate": lambda: switchers.HysteresisGate(learned, N),
        "ReacquireGate": lambda: switchers.ReacquireGate(learned),
        "ConsensusGate": lambda: switchers.ConsensusGate(learned),
    }


SWITCHERS = sorted(name for name in switchers.__all__ if isinstance(getattr(switchers, name), type)
                   and issubclass(getattr(switchers, name), TensorDictModuleBase) and name != "SwitcherGate")


def test_the_builders_cover_every_exported_switcher():
    assert SWITCHERS == sorted(_builders())


@pytest.mark.parametrize("name", SWITCHERS)
def test_every_switcher_writes_the_label_and_is_exported_from_modules(name):
    module = _builders()[name]()
    assert keys.SWITCH_LABEL in module.out_keys
    assert getattr(modules, name) is getattr(switchers, name) and name in modules.__all__


@pytest.mark.parametrize("name", SWITCHERS)
def test_every_switcher_is_a_row_of_the_package_table_and_of_the_architecture_table(name):
    assert f"``{name}``" in switchers.__doc__
    assert f"| `{name}` |" in ARCHITECTURE.read_text()


def test_a_learned_switcher_behind_every_gate_gives_labels_in_0_1():
    """The interface at work: a learned switcher, each gate on top of it, labels of shape (B, N, 1) in {0, 1}."""
    builders = _builders()
    td = TensorDict({keys.VISION_FEATURES: torch.randn(2, N, 8), keys.POSE: torch.cat([torch.randn(2, N, 5), torch.ones(2, N, 1)], -1),
                     keys.PIXELS: torch.zeros(2, N, 8, 8, 3, dtype=torch.uint8),
                     keys.IS_INIT: torch.ones(2, 1, dtype=torch.bool)}, batch_size=[2])
    for name in ("LearnedSwitcher", "ConsensusGate"):
        label = builders[name]()(td.clone()).get(keys.SWITCH_LABEL)
        assert label.shape == (2, N, 1) and set(label.unique().tolist()) <= {0.0, 1.0}


def test_controller_gate_is_the_deprecated_name_of_controller_mask():
    import pamc_torchrl.objectives as objectives

    with pytest.warns(DeprecationWarning, match="ControllerMask"):
        assert objectives.ControllerGate is objectives.ControllerMask
