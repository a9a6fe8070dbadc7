"""OnsetGate: a camera counts as seeing only once its switcher has said so for a few steps in a row.

The switcher's "seeing" mistakes on hidden camera-steps are mostly short: on the square validation worlds
72 % of the hidden camera-steps labelled seeing sit in runs of one step, and a sliver of a far person flickers
across the label's line from frame to frame (docs/runs/families/onset/README.md). A person who comes
into view stays there. :class:`OnsetGate` wraps a switcher and keeps a camera blind until its label has said
"seeing" on ``steps`` consecutive steps; a "blind" label is passed on at once. The cost is a delay of
``steps - 1`` steps each time a camera finds the person, during which the pose side keeps driving it.
On the validation protocol ``steps=2`` lifted courtyard's gate specificity over 0.90 but lost corridor (3.08 ->
4.98 deg), so the shipped system runs without it (``recipes/evaluate.py onset_steps=2`` turns it on).

The run length of every camera is kept in the TensorDict (``run_key``, float ``(*batch, N, 1)``), carried
from step to step by :meth:`OnsetGate.make_tensordict_primer` and cleared at episode starts by
``"is_init"``.
"""

from __future__ import annotations

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModuleBase
from torchrl.envs.transforms import TensorDictPrimer

from pamc_torchrl.envs import keys
from pamc_torchrl.modules.switchers.gates.base import SwitcherGate

__all__ = ["OnsetGate"]


class OnsetGate(SwitcherGate):
    """Switcher wrapper: "seeing" only from the ``steps``-th consecutive step the wrapped switcher says so.

    Args:
        switcher: the wrapped switcher (or gate) that writes ``label_key``; its probability is left as
            it is, so the switcher's own accuracy is still reported.
        num_cameras: cameras per world ``N`` (the primer's shape).
        steps: consecutive "seeing" labels needed (1: the gate changes nothing).
        label_key, init_key: the label ``(*batch, N, 1)`` (read and written) and the root episode-start
            flag ``(*batch, 1)``.
        run_key: where each camera's run of "seeing" labels is counted.

    Examples:
        >>> from tensordict import TensorDict
        >>> from pamc_torchrl.modules import GroundTruthSwitcher
        >>> gate = OnsetGate(GroundTruthSwitcher(), num_cameras=2, steps=2)
        >>> td = TensorDict({keys.GT_VISIBLE: torch.tensor([[[True], [False]]])}, [1])
        >>> gate(td)[keys.SWITCH_LABEL].flatten().tolist()  # camera 0's first "seeing": not yet
        [0.0, 0.0]
        >>> td = TensorDict({keys.GT_VISIBLE: torch.tensor([[[True], [True]]]), keys.SEEING_RUN: td[keys.SEEING_RUN]}, [1])
        >>> gate(td)[keys.SWITCH_LABEL].flatten().tolist()  # its second in a row: seeing
        [1.0, 0.0]
    """

    def __init__(self, switcher: TensorDictModuleBase, num_cameras: int, steps: int = 2, *,
                 label_key=keys.SWITCH_LABEL, init_key=keys.IS_INIT, run_key=keys.SEEING_RUN) -> None:
        super().__init__(switcher, label_key)
        for name, value in (("num_cameras", num_cameras), ("steps", steps)):
            if isinstance(value, bool) or int(value) != value or int(value) < 1:
                raise ValueError(f"{name}={value!r} must be an integer >= 1")
        if len(run_key) != 2:
            raise ValueError(f"run_key={run_key} must be a leaf of a camera group, e.g. {keys.SEEING_RUN}")
        self.num_cameras, self.steps = int(num_cameras), int(steps)
        self.init_key, self.run_key = init_key, run_key
        self.in_keys = list(dict.fromkeys([*switcher.in_keys, init_key, run_key]))
        self.out_keys = list(dict.fromkeys([*switcher.out_keys, run_key]))

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        tensordict = self.switcher(tensordict)
        label = tensordict.get(self.label_key)
        run = self.camera_state(tensordict, self.run_key, label, self.init_key)  # a new episode has no run yet
        seeing = label > 0.5
        run = torch.where(seeing, (run + 1).clamp(max=self.steps), torch.zeros_like(run))
        tensordict.set(self.label_key, torch.where(run >= self.steps, label, torch.zeros_like(label)))
        return tensordict.set(self.run_key, run)

    def make_tensordict_primer(self) -> TensorDictPrimer:
        """The primer that registers the run counts in the env's specs and carries them across steps."""
        return self.camera_state_primer(self.run_key, self.num_cameras)

    def extra_repr(self) -> str:
        return f"num_cameras={self.num_cameras}, steps={self.steps}"
