"""HysteresisGate: a camera that saw at the last step keeps seeing down to a lower probability.

The shipped gate's misses are views with part of the person in them: a person who walks on behind a parked car
or a partition, seen from a low mount, drops below the switcher's threshold while the camera is still on them
(the failure finder's car_park: recall 0.63 at specificity 0.998; the fresh draws: recall 0.47 where less than a
fifth of the body is in view). A lower threshold everywhere buys that recall with specificity on person-like
distractors (mannequins), which a camera *finds* rather than follows. :class:`HysteresisGate` lowers the threshold
only for a camera whose gate said "seeing" at the last step (hysteresis, as in edge and track thresholding): a
camera becomes seeing at the switcher's own threshold and stays seeing while the probability is above
``keep_threshold``. A blind camera's label is the switcher's.

It is the one gate that can add "seeing" labels, so it runs first, on the switcher's own probability
(``prob_key``), and the other gates (still view, onset, consensus) act on its labels. Each camera's last label is
kept in the TensorDict (``state_key``, float ``(*batch, N, 1)``), carried from step to step by
:meth:`HysteresisGate.make_tensordict_primer` and cleared at episode starts by ``"is_init"``.
"""

from __future__ import annotations

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModuleBase
from torchrl.envs.transforms import TensorDictPrimer

from pamc_torchrl.envs import keys
from pamc_torchrl.modules.switchers.gates.base import SwitcherGate

__all__ = ["HysteresisGate"]


class HysteresisGate(SwitcherGate):
    """Switcher wrapper: a camera seeing at the last step stays seeing while its probability is above ``keep_threshold``.

    Args:
        switcher: the wrapped learned switcher (or ensemble) that writes ``prob_key`` and ``label_key``; its
            probability is left as it is, so the switcher's own accuracy is still reported.
        num_cameras: cameras per world ``N`` (the primer's shape).
        keep_threshold: the probability above which a camera that was seeing stays seeing, in ``(0, 1)``; below the
            switcher's threshold it adds "seeing" labels, above it it takes them away.
        label_key, prob_key, init_key: the label ``(*batch, N, 1)`` (read and written), the switcher's probability
            ``(*batch, N, 1)`` and the root episode-start flag ``(*batch, 1)``.
        state_key: where each camera's last label is kept.

    Examples:
        >>> from tensordict import TensorDict
        >>> class Prob(TensorDictModuleBase):  # a switcher that reads its probability from the batch
        ...     in_keys, out_keys = [keys.SWITCH_PROB], [keys.SWITCH_PROB, keys.SWITCH_LABEL]
        ...     def forward(self, td):
        ...         return td.set(keys.SWITCH_LABEL, (td.get(keys.SWITCH_PROB) > 0.5).float())
        >>> gate = HysteresisGate(Prob(), num_cameras=2, keep_threshold=0.2)
        >>> td = gate(TensorDict({keys.SWITCH_PROB: torch.tensor([[[0.6], [0.3]]])}, [1]))
        >>> td[keys.SWITCH_LABEL].flatten().tolist()  # camera 1 was not seeing: 0.3 is below 0.5
        [1.0, 0.0]
        >>> td = gate(td.set(keys.SWITCH_PROB, torch.tensor([[[0.3], [0.3]]])))
        >>> td[keys.SWITCH_LABEL].flatten().tolist()  # camera 0 was seeing: 0.3 is above 0.2
        [1.0, 0.0]
    """

    def __init__(self, switcher: TensorDictModuleBase, num_cameras: int, keep_threshold: float = 0.3, *,
                 label_key=keys.SWITCH_LABEL, prob_key=keys.SWITCH_PROB, init_key=keys.IS_INIT,
                 state_key=keys.LAST_SEEING) -> None:
        super().__init__(switcher, label_key)
        if isinstance(num_cameras, bool) or int(num_cameras) != num_cameras or int(num_cameras) < 1:
            raise ValueError(f"num_cameras={num_cameras!r} must be an integer >= 1")
        if isinstance(keep_threshold, bool) or not 0.0 < float(keep_threshold) < 1.0:
            raise ValueError(f"keep_threshold={keep_threshold!r} must be a probability in (0, 1)")
        self.require_prob(switcher, prob_key)
        if len(state_key) != 2:
            raise ValueError(f"state_key={state_key} must be a leaf of a camera group, e.g. {keys.LAST_SEEING}")
        self.num_cameras, self.keep_threshold = int(num_cameras), float(keep_threshold)
        self.prob_key, self.init_key, self.state_key = prob_key, init_key, state_key
        self.in_keys = list(dict.fromkeys([*switcher.in_keys, init_key, state_key]))
        self.out_keys = list(dict.fromkeys([*switcher.out_keys, state_key]))

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        tensordict = self.switcher(tensordict)
        label = tensordict.get(self.label_key)
        last = self.camera_state(tensordict, self.state_key, label, self.init_key)  # a new episode has seen nothing
        kept = (tensordict.get(self.prob_key) > self.keep_threshold).to(label.dtype)
        label = torch.where(last > 0.5, kept, label)
        tensordict.set(self.label_key, label)
        return tensordict.set(self.state_key, label.to(torch.float32))

    def make_tensordict_primer(self) -> TensorDictPrimer:
        """The primer that registers the last labels in the env's specs and carries them across steps."""
        return self.camera_state_primer(self.state_key, self.num_cameras)

    def extra_repr(self) -> str:
        return f"num_cameras={self.num_cameras}, keep_threshold={self.keep_threshold}"
