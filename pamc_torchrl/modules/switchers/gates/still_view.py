"""StillViewGate: a camera whose view has not changed is not watching a walking person.

The learned switcher judges one frame (and the vision controller's recurrent features). Its costly
mistakes on the validation maps are cameras left staring at the stall or wall the person walked behind,
called "seeing" for many steps (docs/runs/families/slivers/README.md). Those cameras are still, or swing
back and forth between two poses, so their image at ``t`` equals the image at ``t - 1`` or ``t - 2``;
a view with the walking person in it changes from step to step (its legs, its place, the camera
turning to follow it). On the first four validation worlds of market (courtyard), "no pixel changed since
one or two steps ago" holds on 84 % (80 %) of the fully hidden camera-steps labelled seeing and on 0.15 %
(0.02 %) of the visible ones; closed loop it lowers the validation maps' mean error from 2.91 to 2.70 deg
(docs/runs/families/temporal/README.md). A rig caught in a longer cycle (two steps driven by the vision side on
a distractor, two by the pose side back, and again) repeats its views 4 or 6 steps apart: the shipped gate compares
with each of the last 8 views, which lowers the validation mean further, 2.70 -> 2.66 deg
(docs/runs/families/long_occlusion/README.md).

:class:`StillViewGate` wraps any switcher and relabels as blind every camera whose view changed on at
most ``max_changed_share`` of its pixels (a pixel changes when one of its channels moves by more than
``delta`` of 255) against its view ``lag`` steps ago, for any ``lag`` in ``lags``; the pose controller
then drives it. It reads only the cameras' own images (``keys.PIXELS``): a deployable part of the policy,
placed where the switcher is. Its assumption is a moving target; a person who stands still in front of
a still camera is called hidden (the pose side then keeps the camera on the others' estimate).

The last ``max(lags)`` images of every camera are kept in the TensorDict (``history_key``, uint8
``(*batch, N, L, H, W, 3)``, the env's pixel layout, with ``steps_key`` counting the frames kept since the episode start), carried
from step to step by the primer of :meth:`StillViewGate.make_tensordict_primer` and cleared at episode
starts by ``"is_init"``. Leave both out of stored rollouts (:data:`~pamc_torchrl.evaluation.rollouts.IMAGE_KEYS`
does): they are images.
"""

from __future__ import annotations

from collections.abc import Sequence

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModuleBase
from torchrl.data import Composite, TensorSpec, Unbounded
from torchrl.envs.transforms import TensorDictPrimer

from pamc_torchrl.envs import keys
from pamc_torchrl.modules.motion_cue import changed_pixels
from pamc_torchrl.modules.switchers.gates.base import SwitcherGate

__all__ = ["STILL_VIEW_LAGS", "StillViewGate", "changed_share"]

STILL_VIEW_LAGS: tuple[int, ...] = (1, 2, 3, 4, 5, 6, 7, 8)
""":class:`StillViewGate`'s default ``lags``: a view is compared with each of the last 8 (a still camera, one swinging
between two poses, and the rig cycles of 4 and 6 steps that the first two lags leave; chosen from the offline count of
``docs/runs/families/long_occlusion/lag_repeats.py``, then validated). What the shipped system runs is in
``checkpoints/system.yaml`` (``gates.still_view``)."""

_RESET_KEY = "_reset"


def changed_share(view: torch.Tensor, before: torch.Tensor, delta: float) -> torch.Tensor:
    """Share of the pixels of ``view`` that differ from ``before`` by more than ``delta`` in some channel.

    Args:
        view, before: ``(*lead, H, W, 3)`` uint8 images (the env's pixel layout).
        delta: the change (of 255) below which a pixel counts as unchanged.

    Returns:
        ``(*lead,)`` float in ``[0, 1]``.
    """
    return changed_pixels(view, before, delta).float().mean((-2, -1))


class StillViewGate(SwitcherGate):
    """Switcher wrapper: a camera labelled seeing whose view is the same as one of its last few is blind.

    Args:
        switcher: the wrapped switcher (writes ``label_key``; its probability is left as it is, so the
            switcher's own accuracy is still reported).
        num_cameras: cameras per world ``N`` (the primer's shape).
        image_size: ``(H, W)`` of ``pixels_key``.
        max_changed_share: the view counts as still when at most this share of its pixels changed
            (0: none; 0.001: fewer than the 0.1 % of the image that the visibility label counts as a person).
        delta: a pixel changed when one of its channels moved by more than this (of 255).
        lags: the steps back the view is compared with (``(1, 2)``: a still camera and one swinging
            between two poses; the default, :data:`STILL_VIEW_LAGS`: the last 8).
        pixels_key, label_key, init_key: inputs (images ``(*batch, N, H, W, 3)``, labels ``(*batch, N, 1)``,
            the root episode-start flag ``(*batch, 1)``); the label is written.
        history_key, steps_key: where the last images and their count are kept.

    Attributes ``threshold`` and ``crop_zoom`` of the wrapped switcher are passed through
    (:class:`~pamc_torchrl.modules.switchers.gates.SwitcherGate`).

    Examples:
        >>> from tensordict import TensorDict
        >>> from pamc_torchrl.modules import GroundTruthSwitcher
        >>> gate = StillViewGate(GroundTruthSwitcher(), num_cameras=2, image_size=(4, 4))
        >>> view = torch.zeros(1, 2, 4, 4, 3, dtype=torch.uint8)
        >>> td = TensorDict({keys.PIXELS: view, keys.GT_VISIBLE: torch.ones(1, 2, 1, dtype=torch.bool)}, [1])
        >>> gate(td)[keys.SWITCH_LABEL].flatten().tolist()  # first step: nothing to compare with
        [1.0, 1.0]
        >>> moved = view.clone()
        >>> moved[0, 1, :2] = 200  # camera 1's view changed, camera 0's did not
        >>> kept = {key: td[key] for key in (keys.VIEW_HISTORY, keys.VIEW_HISTORY_STEPS)}  # as the primer carries them
        >>> td = TensorDict({keys.PIXELS: moved, keys.GT_VISIBLE: torch.ones(1, 2, 1, dtype=torch.bool), **kept}, [1])
        >>> gate(td)[keys.SWITCH_LABEL].flatten().tolist()
        [0.0, 1.0]
    """

    def __init__(self, switcher: TensorDictModuleBase, num_cameras: int, image_size: Sequence[int], *,
                 max_changed_share: float = 0.0, delta: float = 8.0, lags: Sequence[int] = STILL_VIEW_LAGS,
                 pixels_key=keys.PIXELS, label_key=keys.SWITCH_LABEL, init_key=keys.IS_INIT,
                 history_key=keys.VIEW_HISTORY, steps_key=keys.VIEW_HISTORY_STEPS) -> None:
        super().__init__(switcher, label_key)
        if int(num_cameras) < 1 or int(num_cameras) != num_cameras:
            raise ValueError(f"num_cameras={num_cameras!r} must be an integer >= 1")
        image_size = tuple(int(s) for s in image_size)
        if len(image_size) != 2 or min(image_size) < 1:
            raise ValueError(f"image_size={image_size!r} must be (height, width), both >= 1")
        if not 0.0 <= float(max_changed_share) < 1.0:
            raise ValueError(f"max_changed_share={max_changed_share!r} must be in [0, 1)")
        if not 0.0 <= float(delta) < 255.0:
            raise ValueError(f"delta={delta!r} must be in [0, 255)")
        lags = tuple(sorted({int(lag) for lag in lags}))
        if not lags or lags[0] < 1:
            raise ValueError(f"lags={lags!r} must be one or more step counts >= 1")
        self.num_cameras, self.image_size = int(num_cameras), image_size
        self.max_changed_share, self.delta, self.lags = float(max_changed_share), float(delta), lags
        self.pixels_key, self.init_key = pixels_key, init_key
        self.history_key, self.steps_key = history_key, steps_key
        self.in_keys = list(dict.fromkeys([*switcher.in_keys, pixels_key, init_key, history_key, steps_key]))
        self.out_keys = list(dict.fromkeys([*switcher.out_keys, history_key, steps_key]))

    def still(self, view: torch.Tensor, history: torch.Tensor, steps: torch.Tensor) -> torch.Tensor:
        """``(*batch, N)`` bool: the view is the same as ``lag`` steps ago for some lag with a kept frame.

        ``view`` ``(*batch, N, H, W, 3)``, ``history`` ``(*batch, N, L, H, W, 3)`` (newest first),
        ``steps`` ``(*batch, N, 1)`` frames kept.
        """
        still = torch.zeros(view.shape[:-3], dtype=torch.bool, device=view.device)
        for lag in self.lags:
            same = changed_share(view, history[..., lag - 1, :, :, :], self.delta) <= self.max_changed_share
            still |= same & (steps[..., 0] >= lag)
        return still

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        tensordict = self.switcher(tensordict)
        view = tensordict.get(self.pixels_key)
        batch_n = view.shape[:-3]
        depth = self.lags[-1]
        history = tensordict.get(self.history_key, None)
        if history is None:
            history = torch.zeros(*batch_n, depth, *view.shape[-3:], dtype=view.dtype, device=view.device)
        steps = tensordict.get(self.steps_key, None)
        if steps is None:
            steps = torch.zeros(*batch_n, 1, device=view.device)
        is_init = tensordict.get(self.init_key, None)
        if is_init is not None:  # (*batch, 1) -> (*batch, 1, 1): a new episode keeps no frame
            steps = torch.where(is_init.reshape(*batch_n[:-1], 1, 1).bool(), torch.zeros_like(steps), steps)
        label = tensordict.get(self.label_key)
        still = self.still(view, history, steps).reshape(label.shape)
        tensordict.set(self.label_key, torch.where(still, torch.zeros_like(label), label))
        history = torch.cat([view.unsqueeze(-4), history[..., :-1, :, :, :]], dim=-4)
        tensordict.set(self.history_key, history)
        return tensordict.set(self.steps_key, (steps + 1).clamp(max=depth))

    def make_tensordict_primer(self) -> TensorDictPrimer:
        """The primer that registers the kept images in the env's specs and carries them across steps."""
        n, (h, w) = self.num_cameras, self.image_size
        leaves: dict[str, TensorSpec] = {
            self.history_key[-1]: Unbounded(shape=(n, self.lags[-1], h, w, 3), dtype=torch.uint8),
            self.steps_key[-1]: Unbounded(shape=(n, 1)),
        }
        if self.history_key[:-1] != self.steps_key[:-1] or len(self.history_key) != 2:
            raise ValueError(f"history_key={self.history_key} and steps_key={self.steps_key} must be two leaves "
                             "of one camera group")
        return TensorDictPrimer({self.history_key[0]: Composite(leaves, shape=(n,))}, expand_specs=True,
                                reset_key=_RESET_KEY)

    def extra_repr(self) -> str:
        return (f"num_cameras={self.num_cameras}, image_size={self.image_size}, "
                f"max_changed_share={self.max_changed_share}, delta={self.delta}, lags={self.lags}")
