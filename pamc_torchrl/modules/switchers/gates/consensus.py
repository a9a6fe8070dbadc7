"""ConsensusGate: a camera that says it sees, but points away from where the others see the target, is blind.

A learned switcher sometimes keeps calling a camera "seeing" for a long time while its vision controller
stares at a distractor; that camera then drifts tens of degrees from the person (on the rendered
``corridor`` validation worlds such camera-steps are 6 % of all and 27 deg off on average). When at least
``min_others`` *other* cameras of the world are labelled as seeing, their optical axes say where the
target is (:func:`~pamc_torchrl.modules.baselines.triangulate_poses`, from poses and labels only, as the
pose controller reads them). :class:`ConsensusGate` wraps any switcher and relabels as blind every camera
whose own axis is more than ``threshold_deg`` (mean of the pitch and yaw errors, as the Mean Error)
from that leave-one-out estimate (the farthest first, then the others judged again without it:
:func:`relabel_outliers`), so that the pose controller drives it back. Where fewer than
``min_others`` others see, nothing can outvote the camera and its label is kept.

It reads no ground truth: a deployable part of the policy, placed where the switcher is.
"""

from __future__ import annotations

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModuleBase

from pamc_torchrl.envs import keys
from pamc_torchrl.modules.baselines import triangulate_poses
from pamc_torchrl.modules.switchers.gates.base import SwitcherGate
from pamc_torchrl.world.geometry import angle_error_deg, direction_angles_deg

__all__ = ["ConsensusGate", "consensus_disagreement_deg", "relabel_outliers"]


def consensus_disagreement_deg(pose: torch.Tensor, seeing: torch.Tensor, min_others: int = 2) -> torch.Tensor:
    """How far each seeing camera's axis is from the target estimate of the other seeing cameras.

    Args:
        pose: ``(*batch, N, 6)`` poses.
        seeing: ``(*batch, N)`` bool labels.
        min_others: fewest other seeing cameras for an estimate.

    Returns:
        ``(*batch, N)`` mean of the absolute pitch and yaw errors (degrees) toward the leave-one-out
        estimate; NaN where the camera is not seeing or fewer than ``min_others`` others are.
    """
    n = pose.shape[-2]
    out = torch.full(seeing.shape, float("nan"), dtype=pose.dtype, device=pose.device)
    for i in range(n):
        others = seeing.clone()
        others[..., i] = False
        checkable = seeing[..., i] & (others.sum(-1) >= min_others)
        if not checkable.any():
            continue
        estimate = triangulate_poses(pose, others.to(pose.dtype))  # (*batch, 3)
        pitch, yaw = direction_angles_deg(pose[..., i, :3], estimate)
        error = angle_error_deg(pose[..., i, 3], pose[..., i, 4], pitch, yaw).abs().mean(-1)
        out[..., i] = torch.where(checkable, error, out[..., i])
    return out


def relabel_outliers(pose: torch.Tensor, seeing: torch.Tensor, threshold_deg: float, min_others: int = 2
                     ) -> torch.Tensor:
    """``seeing`` without its outliers, removed one at a time, the farthest first.

    One camera that is off pulls every leave-one-out estimate that includes it, so the cameras are not
    judged all at once: per world, the seeing camera with the largest
    :func:`consensus_disagreement_deg` is dropped while that is above ``threshold_deg``, and the others
    are judged again without it.

    Returns:
        ``(*batch, N)`` bool: the labels that stay "seeing".
    """
    seeing = seeing.clone()
    for _ in range(max(seeing.shape[-1] - min_others, 0)):
        disagreement = consensus_disagreement_deg(pose, seeing, min_others).nan_to_num(-1.0)
        worst, index = disagreement.max(-1, keepdim=True)
        drop = (worst > threshold_deg) & (torch.arange(seeing.shape[-1], device=seeing.device) == index)
        if not drop.any():
            break
        seeing &= ~drop
    return seeing


class ConsensusGate(SwitcherGate):
    """Switcher wrapper: a seeing camera far off the other seeing cameras' target estimate is relabelled blind.

    Args:
        switcher: the wrapped switcher (writes ``label_key``; a learned one also its probability,
            which is left as it is, so the switcher's own accuracy is still reported).
        threshold_deg: disagreement above which the label becomes 0.
        min_others: fewest other seeing cameras needed to outvote one.
        pose_key, label_key: keys read (and the label written).

    Attributes ``threshold`` and ``crop_zoom`` of the wrapped switcher are passed through
    (:class:`~pamc_torchrl.modules.switchers.gates.SwitcherGate`).

    Examples:
        >>> from pamc_torchrl.modules import GroundTruthSwitcher
        >>> from tensordict import TensorDict
        >>> gate = ConsensusGate(GroundTruthSwitcher(), threshold_deg=15.0)
        >>> # four cameras on a line along x, all labelled seeing; three look at (0, 5, 1.5), one away from it
        >>> pose = torch.tensor([[[-6., 0., 3., -10.9, 39.8, 1.], [-2., 0., 3., -15.6, 68.2, 1.],
        ...                       [2., 0., 3., -15.6, 111.8, 1.], [6., 0., 3., -10.9, 100.0, 1.]]])
        >>> td = TensorDict({keys.POSE: pose, keys.GT_VISIBLE: torch.ones(1, 4, 1, dtype=torch.bool)}, [1])
        >>> gate(td)[keys.SWITCH_LABEL].flatten().tolist()
        [1.0, 1.0, 1.0, 0.0]
    """

    def __init__(self, switcher: TensorDictModuleBase, threshold_deg: float = 15.0, min_others: int = 2,
                 pose_key=keys.POSE, label_key=keys.SWITCH_LABEL) -> None:
        super().__init__(switcher, label_key)
        if not float(threshold_deg) > 0.0:
            raise ValueError(f"threshold_deg={threshold_deg} must be > 0")
        if int(min_others) < 2:
            raise ValueError(f"min_others={min_others} must be >= 2 (with one other camera, two disagreeing "
                             "cameras cannot tell which of them is off)")
        self.threshold_deg = float(threshold_deg)
        self.min_others = int(min_others)
        self.pose_key = pose_key
        self.in_keys = list(dict.fromkeys([*switcher.in_keys, pose_key]))
        self.out_keys = list(switcher.out_keys)

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        tensordict = self.switcher(tensordict)
        label = tensordict.get(self.label_key)
        pose = tensordict.get(self.pose_key)
        seeing = label.reshape(pose.shape[:-1]) > 0.5
        kept = relabel_outliers(pose, seeing, self.threshold_deg, self.min_others)
        return tensordict.set(self.label_key, torch.where(kept.reshape(label.shape), label, torch.zeros_like(label)))

    def extra_repr(self) -> str:
        return f"threshold_deg={self.threshold_deg}, min_others={self.min_others}"
