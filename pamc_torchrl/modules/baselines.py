"""Non-learned controllers for the pose side of the gated policy (phase-1 baselines).

Each writes a proposal for every camera at ``("agents", "pose_action")``, exactly where the
learned :class:`~pamc_torchrl.modules.pose.PoseController`'s actor writes, so any of them can
replace it inside :class:`~pamc_torchrl.modules.policy.SwitchGatedPolicy`:

* :class:`HoldStill`: keep still (the camera stays where it was when it went blind).
* :class:`RandomActions`: a uniformly random action.
* :class:`TriangulationController`: classical multi-view geometry on the *same inputs* as the
  pose controller (poses and labels, no ground truth): the blind cameras steer toward the
  point closest, in the least-squares sense, to the pointing rays of the cameras that see
  (:func:`triangulate_poses`), completed by the person's aim height and by the distance the
  seeing cameras' zoom implies.
"""

from __future__ import annotations

from collections.abc import Sequence

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModuleBase

from pamc_torchrl.envs import keys
from pamc_torchrl.modules.oracle import greedy_actions
from pamc_torchrl.world.geometry import angle_error_deg, camera_axes, direction_angles_deg
from pamc_torchrl.world.reward import RewardConfig, distance_from_zoom, expected_zoom
from pamc_torchrl.world.rig import ACTION_NAMES, NUM_ACTIONS, RigConfig

__all__ = ["HoldStill", "RandomActions", "TriangulationController", "aim_actions", "triangulate_poses", "triangulate_rays",
           "TYPICAL_AIM_HEIGHT_M"]

KEEP_STILL = ACTION_NAMES.index("keep_still")

TYPICAL_AIM_HEIGHT_M = 0.875
"""Height of the aim point (the middle body sample) of a 1.75 m tall person."""

GROUND_PRIOR_WEIGHT = 1e-2
"""Weight of the "target at aim height" plane against one ray (each ray weighs 1 per metre^2)."""

CENTROID_PRIOR_WEIGHT = 1e-6
"""Weight pulling the estimate toward the centre of the camera set; keeps the system solvable."""

POSE_GROUND_PRIOR_WEIGHT = 30.0
"""Aim-height plane weight of :func:`triangulate_poses` (with the zoom range prior).

The person's aim point varies by a few centimetres in height while a ray's sideways error is
tens of centimetres (about 1.6 deg of tracking error at 10 m), so the plane deserves more weight
than a ray. With :data:`RANGE_PRIOR_WEIGHT`, chosen on ``random_room`` validation episodes
(seed 1000, VirtualTracker-driven seeing cameras, none of the test maps): the estimate's angular
error seen from the blind cameras fell from 3.63 to 2.28 deg (one seeing camera 4.93 -> 3.09,
two 1.90 -> 1.17, three 1.64 -> 1.09), against the plane alone at weight 1e-2."""

RANGE_PRIOR_WEIGHT = 0.3
"""Weight of "the target is where the seeing camera's zoom says" along each seeing ray."""


class _PoseSideModule(TensorDictModuleBase):
    """Common key handling: reads the group's pose (and labels), writes one action per camera."""

    def __init__(self, in_keys: Sequence, out_keys: Sequence) -> None:
        super().__init__()
        self.in_keys = list(in_keys)
        self.out_keys = list(out_keys)
        if len(self.out_keys) != 1:
            raise ValueError(f"{type(self).__name__} writes one key (the proposed action), got out_keys={self.out_keys}")


class HoldStill(_PoseSideModule):
    """Proposes ``keep_still`` for every camera.

    Args:
        in_keys: ``[pose]`` (only its shape is read).
        out_keys: ``[pose_action]``.
    """

    def __init__(self, in_keys: Sequence = (keys.POSE,), out_keys: Sequence = (keys.POSE_ACTION,)) -> None:
        super().__init__(in_keys, out_keys)

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        pose = tensordict.get(self.in_keys[0])
        return tensordict.set(self.out_keys[0], torch.full(pose.shape[:-1], KEEP_STILL, dtype=torch.long,
                                                           device=pose.device))


class RandomActions(_PoseSideModule):
    """Proposes a uniformly random action for every camera.

    Args:
        num_actions: number of discrete actions.
        seed: seed of the module's own generator (``None``: random).
        in_keys: ``[pose]`` (only its shape is read).
        out_keys: ``[pose_action]``.
    """

    def __init__(self, num_actions: int = NUM_ACTIONS, seed: int | None = None,
                 in_keys: Sequence = (keys.POSE,), out_keys: Sequence = (keys.POSE_ACTION,)) -> None:
        super().__init__(in_keys, out_keys)
        self.num_actions = int(num_actions)
        self._generator = torch.Generator()
        if seed is None:
            self._generator.seed()
        else:
            self._generator.manual_seed(int(seed))

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        pose = tensordict.get(self.in_keys[0])
        action = torch.randint(0, self.num_actions, pose.shape[:-1], generator=self._generator)
        return tensordict.set(self.out_keys[0], action.to(pose.device))


def triangulate_rays(
    origin_m: torch.Tensor,
    direction: torch.Tensor,
    weight: torch.Tensor,
    aim_height_m: float = TYPICAL_AIM_HEIGHT_M,
    ground_weight: float = GROUND_PRIOR_WEIGHT,
    centroid_weight: float = CENTROID_PRIOR_WEIGHT,
    range_m: torch.Tensor | None = None,
    range_weight: torch.Tensor | float = 0.0,
    prior_m: torch.Tensor | None = None,
    prior_weight: torch.Tensor | float = 0.0,
    range_is_minimum: bool = False,
) -> torch.Tensor:
    """Least-squares point closest to a set of rays, with weak "aim height", range and point priors.

    Minimises ``sum_i w_i |(I - d_i d_i^T)(p - c_i)|^2 + sum_i w_i r_i (d_i . (p - c_i) - R_i)^2
    + ground_weight (p_z - h)^2 + centroid_weight |p - c_bar|^2 + prior_weight |p - p_0|^2``. With two or more
    non-parallel rays the rays decide; with one ray the plane ``z = h`` (and the range ``R_i``, if given) fixes
    the depth along it; with none the estimate is the centre of the cameras at height ``h``. A far camera's ray
    meets the plane at a grazing angle, so its depth there is poor (at 30 m from a 3 m mount, 1 deg of pitch moves
    it by about 7 m); a point prior ``p_0`` (e.g. where the target was expected) then holds the depth instead.

    Args:
        origin_m: ``(*batch, N, 3)`` ray origins (camera centres).
        direction: ``(*batch, N, 3)`` unit ray directions.
        weight: ``(*batch, N)`` non-negative weight of each ray (1 = a camera that sees).
        aim_height_m: height ``h`` of the plane prior.
        ground_weight: weight of the plane prior.
        centroid_weight: weight of the centroid prior.
        range_m: ``(*batch, N)`` expected distance ``R_i`` of the point along each ray, or ``None``.
        range_weight: ``r_i``, scalar or ``(*batch, N)`` (0 where a ray's range is unknown).
        prior_m: ``(*batch, 3)`` the point prior ``p_0``, or ``None``.
        prior_weight: its weight, scalar or ``(*batch,)`` (0: none).
        range_is_minimum: each ``R_i`` is a least distance: a point farther along ray ``i`` than ``R_i`` pays no
            range cost (the term is dropped where the estimate lies beyond it and the rest solved again, twice). A
            camera whose zoom lags a person walking away reads a range short of the truth.

    Returns:
        ``(*batch, 3)`` the estimated target point in metres.

    Examples:
        >>> o = torch.tensor([[[0.0, -5, 1], [5.0, 0, 1]]])
        >>> d = torch.tensor([[[0.0, 1, 0], [-1.0, 0, 0]]])
        >>> triangulate_rays(o, d, torch.ones(1, 2), aim_height_m=1.0).abs().round(decimals=3)
        tensor([[0., 0., 1.]])
    """
    dtype = origin_m.dtype
    # float64: the centroid prior is 6 orders of magnitude weaker than a ray.
    origin_m, direction, weight = origin_m.double(), direction.double(), weight.double()
    eye = torch.eye(3, dtype=torch.float64, device=origin_m.device)
    along = direction[..., :, None] * direction[..., None, :]  # (*batch, N, 3, 3)
    weighted = weight[..., None, None] * (eye - along)  # w_i (I - d_i d_i^T)
    # the terms that do not depend on which ranges are active, computed once (added in this order: bit-stable)
    rays_a = weighted.sum(-3)
    rays_b = (weighted @ origin_m[..., None]).sum(-3)[..., 0]
    e_z = eye[2]
    centre = origin_m.mean(-2)
    centre = torch.cat([centre[..., :2], torch.full_like(centre[..., 2:], aim_height_m)], dim=-1)
    ground_a, centroid_a = ground_weight * e_z[:, None] * e_z[None, :], centroid_weight * eye
    ground_b, centroid_b = ground_weight * aim_height_m * e_z, centroid_weight * centre
    if prior_m is not None:
        wp = torch.as_tensor(prior_weight, dtype=torch.float64, device=origin_m.device).expand(weight.shape[:-1])
        prior_a, prior_b = wp[..., None, None] * eye, wp[..., None] * prior_m.double()
    if range_m is not None:
        range_m = range_m.double()
        wr = weight * torch.as_tensor(range_weight, dtype=torch.float64, device=origin_m.device)
        range_b = (along @ origin_m[..., None])[..., 0] + range_m[..., None] * direction

    def solve(active: torch.Tensor | None) -> torch.Tensor:
        a, b = rays_a, rays_b
        if range_m is not None:
            w = (wr if active is None else wr * active)[..., None]
            a = a + (w[..., None] * along).sum(-3)
            b = b + (w * range_b).sum(-2)
        a, b = a + ground_a + centroid_a, b + ground_b + centroid_b
        if prior_m is not None:
            a, b = a + prior_a, b + prior_b
        return torch.linalg.solve(a, b[..., None])[..., 0]

    point = solve(None)
    if range_m is not None and range_is_minimum:
        for _ in range(2):  # beyond its least distance a ray's range costs nothing: drop it there, solve again
            depth = (direction * (point[..., None, :] - origin_m)).sum(-1)
            point = solve((depth < range_m).to(wr.dtype))
    return point.to(dtype)


def triangulate_poses(
    pose: torch.Tensor,
    label: torch.Tensor,
    *,
    use_zoom: bool = True,
    reward: RewardConfig | None = None,
    zoom_range: tuple[float, float] | None = None,
    aim_height_m: float = TYPICAL_AIM_HEIGHT_M,
    prior_m: torch.Tensor | None = None,
    prior_weight: torch.Tensor | float = 0.0,
    zoom_is_minimum_range: bool = False,
) -> torch.Tensor:
    """The target a camera group's poses and labels point at (no ground truth).

    The seeing cameras' (label 1) optical axes are intersected by :func:`triangulate_rays`. With
    ``use_zoom`` a seeing camera's zoom also says how far along its axis the target is (the
    reward asks for zoom = distance / ``reward.zoom_reference_distance_m``, see
    :func:`~pamc_torchrl.world.reward.distance_from_zoom`; a zoom at either limit says nothing)
    and the aim-height plane weighs :data:`POSE_GROUND_PRIOR_WEIGHT`; without it, the rays and a
    weak plane only (the estimate pose controllers trained before the range prior read).

    Args:
        pose: ``(*batch, N, 6)`` poses (:data:`~pamc_torchrl.world.simulation.POSE_FIELDS`).
        label: ``(*batch, N)`` or ``(*batch, N, 1)`` switcher labels.
        use_zoom: add the zoom range prior (and the stronger plane).
        reward, zoom_range: the zoom rule (defaults: ``RewardConfig()`` and ``RigConfig().zoom_range``).
        aim_height_m: height of the plane prior.
        prior_m, prior_weight: a point prior and its weight (:func:`triangulate_rays`; ``None``: none).
        zoom_is_minimum_range: a zoom says how far the target is *at least* (``range_is_minimum`` of
            :func:`triangulate_rays`): the vision controller zooms a far person in too little.

    Returns:
        ``(*batch, 3)`` target estimate in metres.
    """
    forward, _, _ = camera_axes(pose[..., 3], pose[..., 4])
    weight = label.reshape(pose.shape[:-1]).to(pose.dtype)
    if not use_zoom:
        return triangulate_rays(pose[..., :3], forward, weight, aim_height_m=aim_height_m, prior_m=prior_m,
                                prior_weight=prior_weight)
    reward = reward or RewardConfig()
    zoom_range = zoom_range or RigConfig().zoom_range
    range_m, informative = distance_from_zoom(pose[..., 5], reward, zoom_range)
    return triangulate_rays(pose[..., :3], forward, weight, aim_height_m=aim_height_m,
                            ground_weight=POSE_GROUND_PRIOR_WEIGHT, range_m=range_m,
                            range_weight=informative.to(pose.dtype) * RANGE_PRIOR_WEIGHT, prior_m=prior_m,
                            prior_weight=prior_weight, range_is_minimum=zoom_is_minimum_range)


class TriangulationController(_PoseSideModule):
    """Classical pose-only baseline: steer toward the triangulated target.

    The seeing cameras (label 1) are assumed to point at the target; their optical axes are
    intersected in the least-squares sense, with the aim-height plane and (``use_zoom``) the
    distance their zoom implies (:func:`triangulate_poses`), and each camera takes the
    action that best reduces its pitch, yaw and zoom error toward that point, with the same
    greedy rule as the :class:`~pamc_torchrl.modules.VirtualTracker` (the expected zoom follows
    the reward's distance rule). Reads only poses and labels, like the pose controller.

    Args:
        rig: the env's camera rig (step sizes, limits).
        reward: the env's reward constants (error weights, expected zoom rule).
        aim_height_m: height of the plane prior for the one-seeing-camera case.
        use_zoom: read the seeing cameras' zoom as a range (the reward's zoom rule).
        in_keys: ``[pose, switch_label]``.
        out_keys: ``[pose_action]``.

    Examples:
        >>> from pamc_torchrl.envs import PoseTrackingEnv
        >>> env = PoseTrackingEnv("garden", num_envs=2, seed=0)
        >>> td = env.reset().set(keys.SWITCH_LABEL, torch.ones(2, 4, 1))
        >>> TriangulationController.from_env(env)(td)[keys.POSE_ACTION].shape
        torch.Size([2, 4])
    """

    def __init__(
        self,
        rig: RigConfig | None = None,
        reward: RewardConfig | None = None,
        aim_height_m: float = TYPICAL_AIM_HEIGHT_M,
        use_zoom: bool = True,
        in_keys: Sequence = (keys.POSE, keys.SWITCH_LABEL),
        out_keys: Sequence = (keys.POSE_ACTION,),
    ) -> None:
        super().__init__(in_keys, out_keys)
        if len(self.in_keys) != 2:
            raise ValueError(f"TriangulationController needs 2 in_keys (pose, switch_label), got {self.in_keys}")
        self.rig = rig or RigConfig()
        self.reward = reward or RewardConfig()
        self.aim_height_m = float(aim_height_m)
        self.use_zoom = bool(use_zoom)

    @classmethod
    def from_env(cls, env, **kwargs) -> "TriangulationController":
        """A controller using ``env.config``'s rig and reward constants."""
        return cls(rig=env.config.rig, reward=env.config.reward, **kwargs)

    def estimate_target(self, pose: torch.Tensor, label: torch.Tensor) -> torch.Tensor:
        """``(*batch, 3)`` triangulated target from ``(*batch, N, 6)`` poses and ``(*batch, N, 1)`` labels."""
        return triangulate_poses(pose, label, use_zoom=self.use_zoom, reward=self.reward,
                                 zoom_range=self.rig.zoom_range, aim_height_m=self.aim_height_m)

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        pose, label = (tensordict.get(k) for k in self.in_keys)
        target = self.estimate_target(pose, label)
        return tensordict.set(self.out_keys[0], aim_actions(pose, target, self.rig, self.reward))


def aim_actions(pose: torch.Tensor, target_m: torch.Tensor, rig: RigConfig, reward: RewardConfig,
                keep_zoom: bool = False) -> torch.Tensor:
    """``(*batch, N)`` greedy actions that turn and zoom every camera toward one point per world.

    The VirtualTracker's rule (:func:`~pamc_torchrl.modules.oracle.greedy_actions`) with the
    error taken to ``target_m`` ``(*batch, 3)`` instead of the ground truth, and the zoom the
    reward expects at that distance (``keep_zoom``: the camera's own zoom, so only turns are chosen).
    """
    target = target_m[..., None, :]
    position = pose[..., :3]
    target_pitch, target_yaw = direction_angles_deg(position, target)
    error = angle_error_deg(pose[..., 3], pose[..., 4], target_pitch, target_yaw)
    zoom = pose[..., 5] if keep_zoom else expected_zoom((target - position).norm(dim=-1), reward, rig.zoom_range)
    return greedy_actions(pose, error, zoom, rig, reward)
