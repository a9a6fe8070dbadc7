"""Combinations of learned switchers: several members voting on "target visible".

:class:`EnsembleSwitcher` combines its members' probabilities (``mean``, ``min``, ``max``) and writes the outputs
of a learned switcher; :func:`switcher_from_config` rebuilds any learned switcher (an ensemble too) from a
checkpoint's ``switcher_config``.
"""

from __future__ import annotations

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModuleBase

from pamc_torchrl.envs import keys
from pamc_torchrl.modules.switchers.learned import (SWITCH_PROB_THRESHOLD, CropSwitcher, LearnedSwitcher,
                                                    MaskSwitcher, _write_outputs)

__all__ = ["ENSEMBLE_REDUCTIONS", "EnsembleSwitcher", "switcher_from_config"]

ENSEMBLE_REDUCTIONS: tuple[str, ...] = ("mean", "min", "max")
"""How :class:`EnsembleSwitcher` combines its members' probabilities."""


class EnsembleSwitcher(TensorDictModuleBase):
    """Learned switchers voting: their probabilities of "target visible", combined.

    Each member reads what it reads (psi for :class:`LearnedSwitcher`, the crop and psi for
    :class:`CropSwitcher`, the full view for :class:`MaskSwitcher`); ``reduce`` combines their probabilities (``"mean"``; ``"min"``: visible
    only when every member says so; ``"max"``: when any does), and the outputs are those of
    :class:`LearnedSwitcher` (the logit is that of the combined probability). Members trained on
    different inputs make different mistakes, which is what averaging removes.

    Args:
        members: the switchers (at least two; :class:`LearnedSwitcher`, :class:`CropSwitcher` or
            :class:`MaskSwitcher`).
        reduce: one of :data:`ENSEMBLE_REDUCTIONS`.
        threshold: combined probability above which the label is 1.
        out_keys: ``[logit, prob, label]``.

    Examples:
        >>> from tensordict import TensorDict
        >>> switcher = EnsembleSwitcher([LearnedSwitcher(feature_size=8), CropSwitcher(feature_size=8, image_size=(32, 32))])
        >>> td = TensorDict({keys.VISION_FEATURES: torch.zeros(2, 4, 8),
        ...                  keys.CROP: torch.zeros(2, 4, 32, 32, 3, dtype=torch.uint8)}, batch_size=[2])
        >>> switcher(td)[keys.SWITCH_LABEL].shape, switcher.crop_zoom
        (torch.Size([2, 4, 1]), 2.0)
    """

    def __init__(self, members, reduce: str = "mean", threshold: float = SWITCH_PROB_THRESHOLD,
                 out_keys=(keys.SWITCH_LOGIT, keys.SWITCH_PROB, keys.SWITCH_LABEL)) -> None:
        super().__init__()
        members = list(members)
        if len(members) < 2 or not all(isinstance(m, (LearnedSwitcher, CropSwitcher, MaskSwitcher)) for m in members):
            raise ValueError(f"members={[type(m).__name__ for m in members]}: an ensemble needs two or more "
                             "LearnedSwitcher / CropSwitcher / MaskSwitcher modules")
        if reduce not in ENSEMBLE_REDUCTIONS:
            raise ValueError(f"reduce={reduce!r}; valid: {ENSEMBLE_REDUCTIONS}")
        if not 0.0 < threshold < 1.0:
            raise ValueError(f"threshold={threshold} must be in (0, 1)")
        zooms = {m.crop_zoom for m in members if isinstance(m, CropSwitcher)}
        if len(zooms) > 1:
            raise ValueError(f"the crop members read crops of different zooms {sorted(zooms)}; the env renders one")
        self.members = torch.nn.ModuleList(members)
        self.reduce = reduce
        self.threshold = float(threshold)
        self.crop_zoom: float | None = zooms.pop() if zooms else None
        self.feature_size = max(m.feature_size for m in members)
        self.reads_pixels = any(isinstance(m, MaskSwitcher) for m in members)
        self.in_keys = sorted({k for m in members for k in m.in_keys}, key=str)
        self.out_keys = list(out_keys)

    @property
    def config(self) -> dict:
        """The architecture, as stored in checkpoints (:func:`switcher_from_config`)."""
        return {"kind": "ensemble", "members": [m.config for m in self.members], "reduce": self.reduce,
                "threshold": self.threshold}

    def prob(self, crop: torch.Tensor | None, features: torch.Tensor | None,
             pixels: torch.Tensor | None = None) -> torch.Tensor:
        """The combined ``(*lead, N, 1)`` probability from the crops, psi and the full views (each may be
        ``None`` when no member reads it)."""
        probs = []
        for m in self.members:
            if isinstance(m, CropSwitcher):
                logit = m.logit(crop, features if m.feature_size else None)
            elif isinstance(m, MaskSwitcher):
                if pixels is None:
                    raise ValueError("this ensemble has a MaskSwitcher member: pass the views (pixels)")
                logit = m.logit(pixels)
            else:
                logit = m.logit(features)
            probs.append(torch.sigmoid(logit))
        stacked = torch.stack(probs)
        return {"mean": stacked.mean(0), "min": stacked.amin(0), "max": stacked.amax(0)}[self.reduce]

    def logit(self, crop: torch.Tensor | None, features: torch.Tensor | None = None,
              pixels: torch.Tensor | None = None) -> torch.Tensor:
        """The combined probability's logit (``CropSwitcher.logit``'s signature, and the views)."""
        eps = torch.finfo(torch.float32).eps
        return torch.logit(self.prob(crop, features, pixels).clamp(eps, 1 - eps))

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        crop = tensordict.get(keys.CROP) if self.crop_zoom is not None else None
        features = tensordict.get(keys.VISION_FEATURES) if self.feature_size else None
        pixels = tensordict.get(keys.PIXELS) if self.reads_pixels else None
        return _write_outputs(tensordict, self.logit(crop, features, pixels), self.out_keys, self.threshold)

    def extra_repr(self) -> str:
        return f"reduce={self.reduce!r}, threshold={self.threshold}"


def switcher_from_config(config: dict) -> "LearnedSwitcher | CropSwitcher | MaskSwitcher | EnsembleSwitcher":
    """The learned switcher a checkpoint's ``switcher_config`` describes (``kind``: ``"crop"``, ``"mask"``,
    ``"ensemble"``; none: psi only)."""
    config = dict(config)
    kind = config.pop("kind", "features")
    classes = {"features": LearnedSwitcher, "crop": CropSwitcher, "mask": MaskSwitcher, "ensemble": EnsembleSwitcher}
    if kind not in classes:
        raise ValueError(f"switcher_config kind={kind!r} is not known; valid: {sorted(classes)}")
    if kind == "ensemble":
        config["members"] = [switcher_from_config(c) for c in config.get("members", ())]
    return classes[kind](**config)
