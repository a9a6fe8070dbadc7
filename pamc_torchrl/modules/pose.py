"""PoseController: the paper's pose-based controller, a bidirectional GRU across the cameras.

Every camera of a group contributes one token: its switcher label ``g`` and its pose. The
Bi-GRU runs over the tokens in **group order** (``camera_0 .. camera_{N-1}``), so each camera's
output feature ``rho_i`` mixes the poses and labels of all cameras; per camera an action head
proposes ``a_i^p`` (11 logits) and a value head estimates the camera's return.

Camera order. The Bi-GRU is not permutation invariant: it reads the cameras as a sequence.
``random_room`` and the fixed maps mount the cameras in counter-clockwise order around the
room (``world/scenarios.py``), with a random starting camera on ``random_room``, so the model
is trained on every cyclic shift of a counter-clockwise ring and works for any such order and
any ``N`` (the GRU is unrolled over however many cameras there are). A network whose cameras
are listed in another order (clockwise, shuffled) should be re-ordered counter-clockwise before
it is fed to the model. Because it reads the positions, the model can also tell which cameras
are neighbours, so moderate deviations from a perfect ring are fine.

Readouts. Besides ``rho_i``, each camera's heads read points in the room as the camera itself
sees them: bearing and elevation relative to its optical axis, and distance
(:func:`egocentric_readout`). The points are placed by the network: ``K`` free points from
``rho_i``, and (``ray_readout``) a target estimate built from the rays of the seeing cameras,
each of which estimates from its ``rho_j`` how far along its own optical axis the target is
(the estimate is the confidence-weighted mean of those points), and (``triangulation_readout``)
the least-squares point closest to the seeing cameras' optical axes
(:func:`~pamc_torchrl.modules.baselines.triangulate_poses`, the classical baseline's estimate),
which the heads can trust or correct. This is fixed geometry on the cameras' own poses and
labels, with no privileged input; it spares the heads from learning rotations and lets the
network say "the target is there" once, for every camera.

Pose features (``POSE_FEATURE_NAMES``). Positions are taken relative to the centre of the
camera set and divided by the set's radius (mean horizontal distance of the cameras from the
centre), which makes the features independent of the room's size: the triangulation the model
has to learn is scale invariant. The height above the ground, divided by the same radius, is
kept as well, because with a single seeing camera only the ground plane fixes the target's
depth along its ray. Angles enter as sines and cosines (no wrap-around), zoom as ``log(zoom)``.
Each camera's own features go to its heads; the Bi-GRU gets every feature except the zoom
(``PoseControllerConfig.share_zoom``): the seeing cameras' zoom measures the target's distance in
metres, a cue that misleads on maps of another size.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass

import torch
from tensordict.nn import (
    ProbabilisticTensorDictModule,
    ProbabilisticTensorDictSequential,
    TensorDictModule,
)
from torch import nn

from pamc_torchrl.envs import keys
from pamc_torchrl.modules.baselines import triangulate_poses
from pamc_torchrl.world.rig import NUM_ACTIONS

__all__ = [
    "POSE_FEATURE_NAMES",
    "PoseControllerConfig",
    "PoseNet",
    "PoseController",
    "make_pose_actor",
    "pose_features",
    "egocentric_readout",
    "camera_set_frame",
    "to_set_frame",
]

#: Per-camera input features of the pose controller, in order.
POSE_FEATURE_NAMES: tuple[str, ...] = (
    "label", "x_rel", "y_rel", "z_rel", "height_rel",
    "sin_pitch", "cos_pitch", "sin_yaw", "cos_yaw", "log_zoom",
)

MIN_SET_RADIUS_M = 0.5
"""Floor of the camera set's radius, so that co-located cameras do not divide by zero."""

EGOCENTRIC_POINT_FEATURES: tuple[str, ...] = ("sin_bearing", "cos_bearing", "bearing_rad", "elevation_error_rad",
                                              "log_distance")
"""Per readout point, seen from the camera: direction, angles relative to the optical axis, distance."""

ZOOMED_POINT_FEATURES: tuple[str, ...] = ("bearing_zoomed", "elevation_error_zoomed")
"""With ``zoomed_readout``: the two angles times the camera's zoom (and :data:`ZOOMED_ANGLE_SCALE`).
Every turn moves the camera by a fixed angle divided by its zoom, so "is the point more than half
a turn off-axis?" is one threshold on these features at every zoom, which the action head would
otherwise have to learn as a product of two inputs."""

ZOOMED_ANGLE_SCALE = 4.0
"""Per radian: one unit is about 14 deg at zoom 1 (the rig's yaw turn is 15 deg)."""

_DISTANCE_EPS = 1e-3
"""Floor of distances in set-radius units (a point on the camera itself has no direction)."""

_LEAN_HEAD_FEATURES: tuple[str, ...] = ("label", "sin_pitch", "cos_pitch", "log_zoom")
"""Own features the lean action head reads besides the readouts (nothing that depends on the room's size)."""

_UNIT_DEPTH_LOGIT = math.log(math.e - 1.0)
"""``softplus`` of this is 1: the ray readout starts one set radius in front of each camera."""

_BLIND_CONFIDENCE = -1e4
"""Confidence logit of blind cameras in the ray readout (their weight is ~0 when any camera sees)."""

_POLICY_INIT_GAIN = 0.01
"""Scale of the action head's initial weights: near-uniform initial policy (as in CleanRL's A2C/PPO)."""


def camera_set_frame(pose: torch.Tensor, min_radius_m: float = MIN_SET_RADIUS_M) -> tuple[torch.Tensor, torch.Tensor]:
    """Centre ``(*batch, 1, 3)`` and radius ``(*batch, 1, 1)`` of each camera group (see :func:`pose_features`)."""
    position = pose[..., 0:3]
    centre = position.mean(dim=-2, keepdim=True)
    radius = (position[..., :2] - centre[..., :2]).norm(dim=-1, keepdim=True).mean(dim=-2, keepdim=True)
    return centre, radius.clamp_min(min_radius_m)


def to_set_frame(points_m: torch.Tensor, pose: torch.Tensor) -> torch.Tensor:
    """World points ``(*batch, 3)`` in the normalised frame of the readouts (``x_rel, y_rel, height_rel``).

    Args:
        points_m: one point per camera group, in metres.
        pose: ``(*batch, N, 6)`` the group's poses.
    """
    centre, radius = camera_set_frame(pose)
    centre, radius = centre[..., 0, :], radius[..., 0, :]
    return torch.cat([(points_m[..., :2] - centre[..., :2]) / radius, points_m[..., 2:3] / radius], dim=-1)


def pose_features(pose: torch.Tensor, label: torch.Tensor, min_radius_m: float = MIN_SET_RADIUS_M) -> torch.Tensor:
    """Normalised per-camera features of a camera group.

    Args:
        pose: ``(*batch, N, 6)`` poses ``x_m, y_m, z_m, pitch_deg, yaw_deg, zoom``
            (:data:`~pamc_torchrl.world.simulation.POSE_FIELDS`).
        label: ``(*batch, N, 1)`` or ``(*batch, N)`` switcher labels (1 = the camera sees the target).
        min_radius_m: floor of the set radius.

    Returns:
        ``(*batch, N, len(POSE_FEATURE_NAMES))`` float features.

    Examples:
        >>> pose = torch.tensor([[[5.0, 0, 3, 0, 180, 1], [-5.0, 0, 3, 0, 0, 1]]])
        >>> pose_features(pose, torch.ones(1, 2, 1))[0, 0, :5]
        tensor([1.0000, 1.0000, 0.0000, 0.0000, 0.6000])
    """
    position = pose[..., 0:3]
    centre, radius = camera_set_frame(pose, min_radius_m)
    rel = (position - centre) / radius
    height = position[..., 2:3] / radius
    pitch = torch.deg2rad(pose[..., 3:4])
    yaw = torch.deg2rad(pose[..., 4:5])
    label = label.reshape(*pose.shape[:-1], 1).to(pose.dtype)
    return torch.cat(
        [label, rel, height, pitch.sin(), pitch.cos(), yaw.sin(), yaw.cos(), pose[..., 5:6].log()], dim=-1
    )


def egocentric_readout(points: torch.Tensor, features: torch.Tensor, zoomed: bool = False) -> torch.Tensor:
    """Where each camera sees a set of points, relative to its optical axis.

    Args:
        points: ``(*batch, N, K, 3)`` points per camera in the normalised frame of
            :func:`pose_features` (``x_rel, y_rel, height_rel``).
        features: ``(*batch, N, len(POSE_FEATURE_NAMES))`` the cameras' own features.
        zoomed: also return :data:`ZOOMED_POINT_FEATURES` for every point.

    Returns:
        ``(*batch, N, K * F)``: for every point its bearing (sine, cosine and angle, 0 = on the
        optical axis, positive = to the left), its elevation minus the camera's pitch, and the
        log of its horizontal distance (:data:`EGOCENTRIC_POINT_FEATURES`), then with ``zoomed``
        the two angles scaled by the zoom.
    """
    f = dict(zip(POSE_FEATURE_NAMES, features.unbind(-1)))
    camera = torch.stack([f["x_rel"], f["y_rel"], f["height_rel"]], dim=-1)[..., None, :]
    d = points - camera
    cos_yaw, sin_yaw = f["cos_yaw"][..., None], f["sin_yaw"][..., None]
    forward = cos_yaw * d[..., 0] + sin_yaw * d[..., 1]
    left = -sin_yaw * d[..., 0] + cos_yaw * d[..., 1]
    horizontal = torch.sqrt(forward**2 + left**2 + _DISTANCE_EPS**2)
    bearing = torch.atan2(left, forward)
    pitch = torch.atan2(f["sin_pitch"], f["cos_pitch"])[..., None]
    elevation_error = torch.atan2(d[..., 2], horizontal) - pitch
    columns = [left / horizontal, forward / horizontal, bearing, elevation_error, horizontal.log()]
    if zoomed:
        zoom = f["log_zoom"].exp()[..., None] * ZOOMED_ANGLE_SCALE
        columns += [bearing * zoom, elevation_error * zoom]
    return torch.stack(columns, dim=-1).flatten(-2)


@dataclass
class PoseControllerConfig:
    """Architecture of :class:`PoseNet` (stored in checkpoints to rebuild the model).

    Attributes:
        num_actions: size of the action head (the rig's 11 actions).
        embed_size: width of the per-camera input embedding fed to the GRU.
        hidden_size: GRU hidden size per direction (authors: 128).
        head_size: hidden width of the action and value heads.
        num_points: points of the egocentric readout (0: the heads read ``rho_i`` only).
        share_zoom: feed every camera's zoom to the Bi-GRU. Off by default: a seeing camera's
            zoom is a depth cue in metres (the reward asks for zoom ~ distance), which does not
            transfer from the small training rooms to the larger test maps once positions are
            scaled by the set radius; each camera's own zoom always reaches its own heads.
        ray_readout: the network also estimates, for every seeing camera, how far along its
            optical axis the target is; the label-weighted mean of those points is read out
            egocentrically by every camera (see the module docstring).
        lean_policy_head: the action head reads only the readouts and the camera's own label,
            pitch and zoom (scale-free inputs), not ``rho_i`` and the position features; the value
            head always reads everything.
        triangulation_readout: every camera also reads the least-squares intersection of the
            seeing cameras' optical axes (see the module docstring).
        zoomed_readout: the readouts also hold the angles times the zoom
            (:data:`ZOOMED_POINT_FEATURES`). Checkpoints saved before these two fields existed
            were trained without them.
        zoom_range_readout: the triangulation readout also reads each seeing camera's zoom as
            the distance the reward's zoom rule implies, with a firmer aim-height plane
            (:func:`~pamc_torchrl.modules.baselines.triangulate_poses`); checkpoints saved before
            this field existed read the rays-only estimate.
    """

    num_actions: int = NUM_ACTIONS
    embed_size: int = 128
    hidden_size: int = 128
    head_size: int = 128
    num_points: int = 8
    share_zoom: bool = False
    ray_readout: bool = True
    lean_policy_head: bool = True
    triangulation_readout: bool = True
    zoomed_readout: bool = True
    zoom_range_readout: bool = True

    def __post_init__(self) -> None:
        for name in ("num_actions", "embed_size", "hidden_size", "head_size"):
            if int(getattr(self, name)) < 1:
                raise ValueError(f"{name}={getattr(self, name)} must be >= 1")
        if int(self.num_points) < 0:
            raise ValueError(f"num_points={self.num_points} must be >= 0")


class PoseNet(nn.Module):
    """Plain ``nn.Module``: (poses, labels) of a camera group -> per-camera logits and value.

    Args:
        config: architecture.

    Examples:
        >>> net = PoseNet(PoseControllerConfig())
        >>> logits, value = net(torch.zeros(8, 5, 6) + 1, torch.ones(8, 5, 1))
        >>> logits.shape, value.shape
        (torch.Size([8, 5, 11]), torch.Size([8, 5, 1]))
    """

    def __init__(self, config: PoseControllerConfig | None = None) -> None:
        super().__init__()
        self.config = config or PoseControllerConfig()
        c = self.config
        self.register_buffer("_gru_feature_index", torch.tensor(
            [i for i, name in enumerate(POSE_FEATURE_NAMES) if c.share_zoom or name != "log_zoom"]), persistent=False)
        num_features = len(self._gru_feature_index)
        self.embed = nn.Sequential(nn.Linear(num_features, c.embed_size), nn.ReLU(),
                                   nn.Linear(c.embed_size, c.embed_size), nn.ReLU())
        self.gru = nn.GRU(c.embed_size, c.hidden_size, batch_first=True, bidirectional=True)
        self.points = nn.Linear(2 * c.hidden_size, 3 * c.num_points) if c.num_points else None
        self.ray = nn.Linear(2 * c.hidden_size, 2) if c.ray_readout else None
        point_features = len(EGOCENTRIC_POINT_FEATURES) + (len(ZOOMED_POINT_FEATURES) if c.zoomed_readout else 0)
        readouts = (c.num_points + int(c.ray_readout) + int(c.triangulation_readout)) * point_features
        joint = len(POSE_FEATURE_NAMES) + c.embed_size + 2 * c.hidden_size + readouts
        if c.lean_policy_head and not readouts:
            raise ValueError("lean_policy_head needs a readout (num_points > 0 or ray_readout)")
        self.register_buffer("_lean_feature_index", torch.tensor(
            [POSE_FEATURE_NAMES.index(n) for n in _LEAN_HEAD_FEATURES]), persistent=False)
        policy_in = len(_LEAN_HEAD_FEATURES) + readouts if c.lean_policy_head else joint
        self.policy_head = nn.Sequential(nn.Linear(policy_in, c.head_size), nn.ReLU(),
                                         nn.Linear(c.head_size, c.num_actions))
        self.value_head = nn.Sequential(nn.Linear(joint, c.head_size), nn.ReLU(), nn.Linear(c.head_size, 1))
        with torch.no_grad():
            self.policy_head[-1].weight.mul_(_POLICY_INIT_GAIN)
            self.policy_head[-1].bias.zero_()

    def _ray_target(self, rho: torch.Tensor, features: torch.Tensor) -> torch.Tensor:
        """``(L, 3)`` target estimate: label-weighted mean of points along the cameras' optical axes."""
        f = dict(zip(POSE_FEATURE_NAMES, features.unbind(-1)))
        depth_raw, confidence = self.ray(rho).unbind(-1)
        depth = nn.functional.softplus(depth_raw + _UNIT_DEPTH_LOGIT)
        axis = torch.stack([f["cos_pitch"] * f["cos_yaw"], f["cos_pitch"] * f["sin_yaw"], f["sin_pitch"]], dim=-1)
        origin = torch.stack([f["x_rel"], f["y_rel"], f["height_rel"]], dim=-1)
        points = origin + depth[..., None] * axis
        sees = f["label"] > 0.5
        # blind cameras' axes carry no information; a group with no seeing camera averages all
        weight = torch.softmax(confidence.masked_fill(~sees, _BLIND_CONFIDENCE), dim=-1)
        return (weight[..., None] * points).sum(-2)

    def target_estimate(self, pose: torch.Tensor, label: torch.Tensor) -> torch.Tensor:
        """``(*batch, 3)`` the ray readout's target estimate, in the frame of :func:`to_set_frame`."""
        if self.ray is None:
            raise RuntimeError("this PoseNet has no ray readout (ray_readout=False)")
        features = pose_features(pose, label)
        lead, n = features.shape[:-2], features.shape[-2]
        features = features.reshape(-1, n, features.shape[-1])
        rho, _ = self.gru(self.embed(features.index_select(-1, self._gru_feature_index)))
        return self._ray_target(rho, features).reshape(*lead, 3)

    def triangulated_target(self, pose: torch.Tensor, label: torch.Tensor) -> torch.Tensor:
        """``(*batch, 3)`` :func:`~pamc_torchrl.modules.baselines.triangulate_poses` in the frame of :func:`to_set_frame`.

        Uses the seeing cameras' zoom as a range when ``config.zoom_range_readout`` (with the
        default reward's zoom rule and rig's zoom limits).
        """
        with torch.no_grad():
            target_m = triangulate_poses(pose, label, use_zoom=self.config.zoom_range_readout)
            return to_set_frame(target_m, pose)

    def forward(self, pose: torch.Tensor, label: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Logits ``(*batch, N, num_actions)`` and values ``(*batch, N, 1)``."""
        features = pose_features(pose, label)
        lead, n = features.shape[:-2], features.shape[-2]
        features = features.reshape(-1, n, features.shape[-1])
        pose = pose.reshape(-1, n, pose.shape[-1])
        zoomed = self.config.zoomed_readout
        x = self.embed(features.index_select(-1, self._gru_feature_index))
        rho, _ = self.gru(x)
        readouts = []
        if self.points is not None:
            points = self.points(rho).reshape(*rho.shape[:-1], -1, 3)
            readouts.append(egocentric_readout(points, features, zoomed))
        if self.ray is not None:
            target = self._ray_target(rho, features)
            readouts.append(egocentric_readout(target[:, None, None, :].expand(-1, n, 1, 3), features, zoomed))
        if self.config.triangulation_readout:
            target = self.triangulated_target(pose, label.reshape(*pose.shape[:-1], 1))
            readouts.append(egocentric_readout(target[:, None, None, :].expand(-1, n, 1, 3), features, zoomed))
        joint = torch.cat([features, x, rho, *readouts], dim=-1)
        if self.config.lean_policy_head:
            policy_in = torch.cat([features.index_select(-1, self._lean_feature_index), *readouts], dim=-1)
        else:
            policy_in = joint
        logits = self.policy_head(policy_in).reshape(*lead, n, -1)
        value = self.value_head(joint).reshape(*lead, n, 1)
        return logits, value


class PoseController(TensorDictModule):
    """The pose-based controller as a ``TensorDictModule``.

    Reads each camera's pose and switcher label, writes the action logits and the value of
    every camera. Sampling is left to :func:`make_pose_actor` (a
    ``ProbabilisticTensorDictModule``), which follows tensordict's interaction type: a
    sample under ``set_interaction_type("random")`` (collectors), the mode (argmax) otherwise.

    Args:
        config: architecture (:class:`PoseControllerConfig`); keyword overrides below win.
        in_keys: ``[pose, switch_label]``.
        out_keys: ``[logits, state_value]``.
        **overrides: fields of :class:`PoseControllerConfig` (``hidden_size=64``...).

    Examples:
        >>> from pamc_torchrl.envs import PoseTrackingEnv
        >>> env = PoseTrackingEnv("garden", num_envs=2, num_cameras=3, seed=0)
        >>> td = env.reset().set(keys.SWITCH_LABEL, torch.ones(2, 3, 1))
        >>> PoseController()(td)[keys.POSE_LOGITS].shape
        torch.Size([2, 3, 11])
    """

    def __init__(
        self,
        config: PoseControllerConfig | None = None,
        in_keys: Sequence = (keys.POSE, keys.SWITCH_LABEL),
        out_keys: Sequence = (keys.POSE_LOGITS, keys.POSE_STATE_VALUE),
        **overrides,
    ) -> None:
        base = asdict(config) if config is not None else {}
        config = PoseControllerConfig(**{**base, **overrides})
        if len(in_keys) != 2 or len(out_keys) != 2:
            raise ValueError(f"PoseController needs 2 in_keys (pose, switch_label) and 2 out_keys (logits, value), "
                             f"got in_keys={list(in_keys)}, out_keys={list(out_keys)}")
        super().__init__(PoseNet(config), in_keys=list(in_keys), out_keys=list(out_keys))

    @property
    def config(self) -> PoseControllerConfig:
        """The architecture, as stored in checkpoints."""
        return self.module.config

    @classmethod
    def from_env(cls, env, **kwargs) -> "PoseController":
        """A controller whose action head matches ``env``'s action spec."""
        num_actions = int(env.full_action_spec[keys.ACTION].space.n)
        return cls(num_actions=num_actions, **kwargs)


def make_pose_actor(
    controller: PoseController,
    action_key=keys.POSE_ACTION,
    log_prob_key=keys.POSE_LOG_PROB,
) -> ProbabilisticTensorDictSequential:
    """The pose controller followed by its Categorical action distribution.

    Writes ``action_key`` (a sample in ``"random"`` interaction mode, the argmax otherwise)
    and its log-probability ``log_prob_key``, besides the controller's logits and value.

    Args:
        controller: the network.
        action_key: where the proposed action ``a^p`` goes.
        log_prob_key: where its log-probability goes.
    """
    logits_key = controller.out_keys[0]
    head = ProbabilisticTensorDictModule(
        in_keys={"logits": logits_key},
        out_keys=[action_key],
        distribution_class=torch.distributions.Categorical,
        return_log_prob=True,
        log_prob_key=log_prob_key,
    )
    return ProbabilisticTensorDictSequential(controller, head)
