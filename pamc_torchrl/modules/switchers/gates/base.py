"""The base of the gates: modules placed after a switcher that rewrite some of its labels."""

from __future__ import annotations

from tensordict.nn import TensorDictModuleBase

from pamc_torchrl.envs import keys
from pamc_torchrl.modules.switchers.learned import SWITCH_PROB_THRESHOLD

__all__ = ["SwitcherGate"]

class SwitcherGate(TensorDictModuleBase):
    """Base of the modules placed after a switcher that rewrite some of its labels (all but
    :class:`~pamc_torchrl.modules.switchers.gates.HysteresisGate` only take "seeing" labels away).

    It holds the wrapped ``switcher`` and ``label_key`` (which the switcher must write) and passes the
    switcher's ``threshold`` and ``crop_zoom`` through, so that the evaluation code reads them as from
    the switcher itself. Subclasses: :class:`~pamc_torchrl.modules.switchers.gates.HysteresisGate`,
    :class:`~pamc_torchrl.modules.switchers.gates.ConsensusGate`,
    :class:`~pamc_torchrl.modules.switchers.gates.StillViewGate`, :class:`~pamc_torchrl.modules.switchers.gates.OnsetGate`.
    """

    def __init__(self, switcher: TensorDictModuleBase, label_key=keys.SWITCH_LABEL) -> None:
        super().__init__()
        if label_key not in switcher.out_keys:
            raise ValueError(f"{type(switcher).__name__} must write {label_key}; its out_keys are {switcher.out_keys}")
        self.switcher = switcher
        self.label_key = label_key

    @property
    def threshold(self) -> float:
        """The wrapped switcher's probability threshold."""
        return getattr(self.switcher, "threshold", SWITCH_PROB_THRESHOLD)

    @property
    def crop_zoom(self) -> float | None:
        """The wrapped switcher's crop zoom (``None``: it reads no crop)."""
        return getattr(self.switcher, "crop_zoom", None)
