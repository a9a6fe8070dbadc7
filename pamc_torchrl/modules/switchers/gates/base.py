"""The base of the gates: modules placed after a switcher that rewrite some of its labels."""

from __future__ import annotations

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModuleBase
from tensordict.utils import NestedKey
from torchrl.data import Composite, Unbounded
from torchrl.envs.transforms import TensorDictPrimer

from pamc_torchrl.envs import keys
from pamc_torchrl.modules.switchers.labels import _ROOT_RESET_KEY
from pamc_torchrl.modules.switchers.learned import SWITCH_PROB_THRESHOLD

__all__ = ["SwitcherGate"]

class SwitcherGate(TensorDictModuleBase):
    """Base of the modules that wrap a switcher: the gates, placed after it, that rewrite some of its labels (all but
    :class:`~pamc_torchrl.modules.switchers.gates.HysteresisGate` and
    :class:`~pamc_torchrl.modules.switchers.gates.ReacquireGate` only take "seeing" labels away), and
    :class:`~pamc_torchrl.modules.switchers.ExposedSwitcher`, which changes the images it reads.

    It holds the wrapped ``switcher`` and ``label_key`` (which the switcher must write) and passes the
    switcher's ``threshold`` and ``crop_zoom`` through, so that the evaluation code reads them as from
    the switcher itself. Subclasses: :class:`~pamc_torchrl.modules.switchers.gates.HysteresisGate`,
    :class:`~pamc_torchrl.modules.switchers.gates.ReacquireGate`,
    :class:`~pamc_torchrl.modules.switchers.gates.ConsensusGate`,
    :class:`~pamc_torchrl.modules.switchers.gates.StillViewGate`, :class:`~pamc_torchrl.modules.switchers.gates.OnsetGate`,
    :class:`~pamc_torchrl.modules.switchers.ExposedSwitcher`.
    """

    def __init__(self, switcher: TensorDictModuleBase, label_key=keys.SWITCH_LABEL) -> None:
        super().__init__()
        if label_key not in switcher.out_keys:
            raise ValueError(f"{type(switcher).__name__} must write {label_key}; its out_keys are {switcher.out_keys}")
        self.switcher = switcher
        self.label_key = label_key

    @staticmethod
    def require_prob(switcher: TensorDictModuleBase, prob_key: NestedKey) -> None:
        """Refuses a switcher that does not write its probability ``prob_key`` (the gates that read it)."""
        if prob_key not in switcher.out_keys:
            raise ValueError(f"{type(switcher).__name__} must write its probability {prob_key} (a learned switcher "
                             f"or an ensemble); its out_keys are {switcher.out_keys}")

    @property
    def threshold(self) -> float:
        """The wrapped switcher's probability threshold."""
        return getattr(self.switcher, "threshold", SWITCH_PROB_THRESHOLD)

    @property
    def crop_zoom(self) -> float | None:
        """The wrapped switcher's crop zoom (``None``: it reads no crop)."""
        return getattr(self.switcher, "crop_zoom", None)

    @staticmethod
    def camera_state(tensordict: TensorDictBase, key: NestedKey, like: torch.Tensor,
                     init_key: NestedKey = keys.IS_INIT) -> torch.Tensor:
        """A gate's per-camera state at ``key`` (``like``'s ``(*batch, N, 1)`` shape, float), zeros where absent or
        where the world's episode starts (``init_key``, ``(*batch, 1)``)."""
        state = tensordict.get(key, None)
        if state is None:
            state = torch.zeros(like.shape, dtype=torch.float32, device=like.device)
        is_init = tensordict.get(init_key, None)
        if is_init is not None:  # (*batch, 1) -> (*batch, 1, 1)
            state = torch.where(is_init.reshape(*like.shape[:-2], 1, 1).bool(), torch.zeros_like(state), state)
        return state

    @staticmethod
    def camera_state_primer(key: NestedKey, num_cameras: int) -> TensorDictPrimer:
        """The primer that registers a ``(N, 1)`` per-camera state at ``key`` (a leaf of a camera group) in the env's
        specs and carries it across steps."""
        leaves = {key[-1]: Unbounded(shape=(num_cameras, 1))}
        return TensorDictPrimer({key[0]: Composite(leaves, shape=(num_cameras,))}, expand_specs=True,
                                reset_key=_ROOT_RESET_KEY)
