"""ReacquireGate: a world whose person is lost accepts weaker evidence that a camera sees them again.

The costly failures of the shipped system are lost worlds, not single misses. On release 0.11's fresh draws the 22
worlds above 10 deg carry most of the mean (without them 2.68 deg instead of 6.02,
``docs/runs/search_sweep/records/fresh_r011``): in them the person is in some camera's view on only 5-45 % of the
camera-steps, and the gate passes up many of those chances (hit rates 0.01-0.75 on views with more than half of the
body in them). Once no camera sees, the pose side holds the last estimate (``LastSeenMemory``); the world is
recovered only when the switcher says "seeing" on a camera the person walks into, often far and small. One
threshold for both cases spends specificity where tracking is going well (a lower threshold everywhere: office's
specificity 0.87, ``docs/runs/search_sweep``) and recall where the world is lost.

:class:`ReacquireGate` lowers the threshold only in a lost world: where the pose side's memory says no camera has
been seeing for at least ``after_unseen_steps`` steps, a camera is seeing where the switcher's probability is above
``lost_threshold``; elsewhere the switcher's labels are left as they are. It reads the memory's state of the last step
(``keys.TARGET_MEMORY``'s ``unseen_steps`` and ``valid``: the labels after every gate, as the pose side read them),
so it needs :class:`~pamc_torchrl.modules.memory.LastSeenMemory` in the policy. Like
:class:`~pamc_torchrl.modules.switchers.gates.HysteresisGate` it adds "seeing" labels, so it runs before the gates
that take them away: :class:`~pamc_torchrl.modules.switchers.gates.StillViewGate` after it still calls blind a
camera whose view has not changed, which is what a held camera sees of a mannequin.
"""

from __future__ import annotations

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModuleBase

from pamc_torchrl.envs import keys
from pamc_torchrl.modules.memory import MEMORY_FIELDS
from pamc_torchrl.modules.switchers.gates.base import SwitcherGate

__all__ = ["ReacquireGate"]

_UNSEEN, _VALID = MEMORY_FIELDS.index("unseen_steps"), MEMORY_FIELDS.index("valid")


class ReacquireGate(SwitcherGate):
    """Switcher wrapper: in a world unseen for ``after_unseen_steps`` steps, a camera is seeing above ``lost_threshold``.

    Args:
        switcher: the wrapped learned switcher (or ensemble, or a gate around one) that writes ``prob_key`` and
            ``label_key``; its probability is left as it is.
        lost_threshold: the probability above which a camera of a lost world is seeing, in ``(0, 1)`` (the
            wrapped switcher's own ``threshold`` is passed through as this gate's ``threshold``, as for every gate).
        after_unseen_steps: a world is lost once the memory has counted this many steps without a seeing camera (an
            integer >= 1; the memory takes over from its own ``min_unseen_steps``, 3).
        label_key, prob_key, init_key: the label ``(*batch, N, 1)`` (read and written), the switcher's probability
            ``(*batch, N, 1)`` and the root episode-start flag ``(*batch, 1)``.
        memory_key: the per-world state of :class:`~pamc_torchrl.modules.memory.LastSeenMemory` ``(*batch, 9)``; a
            world without it (the first step, no memory in the policy) is not lost.

    Examples:
        >>> from tensordict import TensorDict
        >>> class Prob(TensorDictModuleBase):  # a switcher that reads its probability from the batch
        ...     in_keys, out_keys = [keys.SWITCH_PROB], [keys.SWITCH_PROB, keys.SWITCH_LABEL]
        ...     def forward(self, td):
        ...         return td.set(keys.SWITCH_LABEL, (td.get(keys.SWITCH_PROB) > 0.5).float())
        >>> gate = ReacquireGate(Prob(), lost_threshold=0.2, after_unseen_steps=3)
        >>> memory = torch.zeros(2, 9)
        >>> memory[:, 6], memory[:, 7] = torch.tensor([5.0, 1.0]), 1.0  # world 0 unseen for 5 steps, world 1 for 1
        >>> td = TensorDict({keys.SWITCH_PROB: torch.full((2, 1, 1), 0.3), keys.TARGET_MEMORY: memory}, [2])
        >>> gate(td)[keys.SWITCH_LABEL].flatten().tolist()  # 0.3 is above 0.2 in the lost world only
        [1.0, 0.0]
    """

    def __init__(self, switcher: TensorDictModuleBase, lost_threshold: float = 0.2, after_unseen_steps: int = 3, *,
                 label_key=keys.SWITCH_LABEL, prob_key=keys.SWITCH_PROB, init_key=keys.IS_INIT,
                 memory_key=keys.TARGET_MEMORY) -> None:
        super().__init__(switcher, label_key)
        if (isinstance(lost_threshold, bool) or not isinstance(lost_threshold, (int, float))
                or not 0.0 < lost_threshold < 1.0):
            raise ValueError(f"lost_threshold={lost_threshold!r} must be a probability in (0, 1)")
        if (isinstance(after_unseen_steps, bool) or not isinstance(after_unseen_steps, int)
                or after_unseen_steps < 1):
            raise ValueError(f"after_unseen_steps={after_unseen_steps!r} must be an integer >= 1")
        self.require_prob(switcher, prob_key)
        self.lost_threshold, self.after_unseen_steps = float(lost_threshold), int(after_unseen_steps)
        self.prob_key, self.init_key, self.memory_key = prob_key, init_key, memory_key
        self.in_keys = list(dict.fromkeys([*switcher.in_keys, init_key, memory_key]))
        self.out_keys = list(switcher.out_keys)

    def lost(self, tensordict: TensorDictBase, batch: torch.Size) -> torch.Tensor:
        """``(*batch, 1)`` bool: the worlds unseen for ``after_unseen_steps`` steps at the last step (not at an
        episode start, not without a memory state)."""
        memory = tensordict.get(self.memory_key, None)
        if memory is None:
            return torch.zeros(*batch, 1, dtype=torch.bool)
        lost = (memory[..., _VALID:_VALID + 1] > 0.5) & (memory[..., _UNSEEN:_UNSEEN + 1] >= self.after_unseen_steps)
        is_init = tensordict.get(self.init_key, None)
        if is_init is not None:
            lost = lost & ~is_init.reshape(lost.shape).bool()
        return lost

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        tensordict = self.switcher(tensordict)
        label = tensordict.get(self.label_key)
        lost = self.lost(tensordict, label.shape[:-2]).to(label.device).unsqueeze(-1)  # (*batch, 1, 1)
        weak = (tensordict.get(self.prob_key) > self.lost_threshold).to(label.dtype)
        return tensordict.set(self.label_key, torch.where(lost, torch.maximum(label, weak), label))

    def extra_repr(self) -> str:
        return f"lost_threshold={self.lost_threshold}, after_unseen_steps={self.after_unseen_steps}"
