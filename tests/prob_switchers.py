"""Stand-in switchers for the gate tests: they write a given or drawn probability and its thresholded label."""

from __future__ import annotations

import torch
from tensordict.nn import TensorDictModuleBase

from pamc_torchrl.envs import keys


class ProbSwitcher(TensorDictModuleBase):
    """A switcher whose probability is given in the batch (``SWITCH_PROB``), thresholded at ``threshold``."""

    def __init__(self, threshold: float = 0.5) -> None:
        super().__init__()
        self.threshold = threshold
        self.in_keys, self.out_keys = [keys.SWITCH_PROB], [keys.SWITCH_PROB, keys.SWITCH_LABEL]

    def forward(self, td):
        return td.set(keys.SWITCH_LABEL, (td.get(keys.SWITCH_PROB) > self.threshold).float())


class DrawnProbSwitcher(TensorDictModuleBase):
    """A switcher whose probabilities are fixed draws ``u ** power`` (``u`` uniform), one per call (the same stream
    for every instance with the same seed); ``power > 1`` makes low probabilities common."""

    def __init__(self, num_cameras: int, seed: int, power: float = 1.0) -> None:
        super().__init__()
        self.threshold, self.num_cameras, self.power = 0.5, num_cameras, power
        self.generator = torch.Generator().manual_seed(seed)
        self.in_keys, self.out_keys = [keys.POSE], [keys.SWITCH_PROB, keys.SWITCH_LABEL]

    def forward(self, td):
        prob = torch.rand(*td.batch_size, self.num_cameras, 1, generator=self.generator) ** self.power
        return td.set(keys.SWITCH_PROB, prob).set(keys.SWITCH_LABEL, (prob > self.threshold).float())
