"""Training a switcher on its own, after phase 2: collect rendered camera-steps, then fit it by BCE.

The vision controller and the pose controller stay as shipped. The switcher (e.g.
:class:`~pamc_torchrl.modules.switchers.CropSwitcher`) is supervised by the env's ground-truth
visibility ``gt_visible``, on the camera-steps that the shipped full system visits:

1. :func:`collect_switcher_data`: ``worlds`` episodes (``num_envs`` worlds at a time), the full
   system driving with its own switcher, deterministic; every ``every``-th valid camera-step is kept
   as the crop (uint8), psi (float16), ``gt_visible`` and the visible mask fraction. Each chunk of
   worlds is written atomically to its own file, so an interrupted collection continues where it stopped.
2. :func:`fit_switcher`: the switcher's loss module (:class:`~pamc_torchrl.objectives.SwitcherLoss`, or
   :class:`~pamc_torchrl.objectives.MaskSwitcherLoss` for a mask switcher; balanced: each class weighs half of
   a batch) over TensorDict batches of the camera-steps, Adam, a horizontal flip of the images as
   augmentation; after every epoch the switcher is scored on validation camera-steps (recall and
   specificity per validation map) and the epoch with the best mean balanced accuracy is kept.
   An epoch checkpoint (weights, optimiser, generator, history) is written atomically after each one.

The training worlds come from ``seed`` upwards (chunk ``k``: ``seed + k * num_envs``); the validation
worlds from :data:`~pamc_torchrl.evaluation.protocol.VALIDATION_SEED`, on the validation maps only
(:func:`~pamc_torchrl.evaluation.protocol.check_selection_maps` refuses test maps).
"""

from __future__ import annotations

import math
import os
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import torch
from tensordict import TensorDict
from tensordict.nn import TensorDictModuleBase

from pamc_torchrl.envs import keys
from pamc_torchrl.evaluation.metrics import switcher_scores, valid_step_mask
from pamc_torchrl.evaluation.protocol import VALIDATION_SCENARIOS, VALIDATION_SEED, check_selection_maps
from pamc_torchrl.modules.switchers import ENSEMBLE_REDUCTIONS, LearnedSwitcher, MaskSwitcher
from pamc_torchrl.objectives.switcher_loss import MaskSwitcherLoss, SwitcherLoss, balanced_class_weights
from pamc_torchrl.training.augment import PhotometricAugment
from pamc_torchrl.training.checkpoint import atomic_torch_save
from pamc_torchrl.validation import check_choice, check_float, check_int, check_positive, check_seed

__all__ = ["DAGGER_DRIVERS", "SWITCHER_MODELS", "SWITCHER_DATA_FIELDS", "VIEW_DATA_FIELDS", "collect_switcher_data", "load_switcher_data", "fit_switcher",
           "score_switcher", "balanced_weights", "hidden_sample_weights", "switcher_loss", "switcher_tensordict", "SwitcherCollectSettings", "SwitcherFitSettings", "TrainSwitcherConfig",
           "train_switcher_config"]

SWITCHER_MODELS: tuple[str, ...] = ("crop", "mask")
"""``model``'s choices in ``recipes/train_switcher.py``: the switcher the recipe fits."""

DAGGER_DRIVERS: tuple[str, ...] = ("fitted", "exported")
"""``collect.dagger_driver``'s choices: the switcher that drives the collection rounds after the first."""

SWITCHER_DATA_FIELDS: tuple[str, ...] = ("crop", "psi", "visible", "fraction", "own_label")
"""What a data chunk holds per kept camera-step: ``crop`` uint8 ``(M, H, W, 3)`` (the env's pixel layout), ``psi`` float16 ``(M, F)``,
``visible`` bool ``(M,)`` (``gt_visible``), ``fraction`` float16 ``(M,)`` (the visible mask's share of the image),
``own_label`` bool ``(M,)`` (the driving system's own switcher label)."""

VIEW_DATA_FIELDS: tuple[str, ...] = ("pixels", "mask")
"""What a chunk collected with ``views=True`` holds besides: the camera's full view ``pixels`` uint8
``(M, H, W, 3)`` and the person's visible pixels in it, ``mask`` bool ``(M, H, W)`` (what
:class:`~pamc_torchrl.modules.switchers.MaskSwitcher` learns from)."""

IMAGE_LAYOUT = "HWC"
"""The images' layout a chunk records (``image_layout``). A chunk without it was collected when the env's images were
channels-first ``(3, H, W)``; :func:`load_switcher_data` permutes its images to ``(H, W, 3)``."""
_IMAGE_FIELDS: tuple[str, ...] = ("crop", "pixels")


def _images_hwc(part: Mapping[str, torch.Tensor]) -> dict[str, torch.Tensor]:
    """A loaded chunk's fields with its images in :data:`IMAGE_LAYOUT` (older, channels-first chunks permuted)."""
    layout = part.get("image_layout")
    if layout == IMAGE_LAYOUT:
        return dict(part)
    if layout is not None:
        raise ValueError(f"a chunk's image_layout={layout!r} is not known (this version writes {IMAGE_LAYOUT!r})")
    return {f: v.permute(0, 2, 3, 1).contiguous() if f in _IMAGE_FIELDS and v.dim() == 4 else v
            for f, v in part.items()}


def _augment_hwc(augment: PhotometricAugment, images: torch.Tensor, generator: torch.Generator) -> torch.Tensor:
    """``augment`` (which reads channels-first images) on ``(M, H, W, 3)`` images, returned as ``(M, H, W, 3)``."""
    return augment(images.permute(0, 3, 1, 2), generator).permute(0, 2, 3, 1)


@torch.no_grad()
def _rollout_chunk(make_env: Callable[[int, int], Any], make_policy: Callable[[Any], TensorDictModuleBase],
                   seed: int, num_envs: int, max_steps: int, every: int, views: bool = False
                   ) -> dict[str, torch.Tensor]:
    """One batch of worlds, one deterministic episode each; the kept camera-steps, flat."""
    from pamc_torchrl.evaluation.rollouts import deterministic_rollout

    base = make_env(seed, num_envs)
    # the root crop (and with views, the root view and mask) is the data; the next step's copies are not kept
    exclude = [("next", *keys.PIXELS), ("next", *keys.CROP), ("next", *keys.GT_MASK)]
    if not views:
        exclude.append(keys.PIXELS)
    rollout = deterministic_rollout(base, make_policy(base), max_steps, exclude=tuple(exclude))
    keep = valid_step_mask(rollout.get(("next", "done")))  # (B, T)
    keep[:, torch.arange(keep.shape[1]) % every != 0] = False
    data = {"crop": rollout.get(keys.CROP)[keep].flatten(0, 1),
            "psi": rollout.get(keys.VISION_FEATURES)[keep].flatten(0, 1).half(),
            "visible": rollout.get(keys.GT_VISIBLE)[keep].flatten(0, 1)[..., 0],
            "fraction": rollout.get(keys.GT_VISIBLE_FRACTION)[keep].flatten(0, 1)[..., 0].half(),
            "own_label": rollout.get(keys.SWITCH_LABEL)[keep].flatten(0, 1)[..., 0] > 0.5}
    if views:
        if keys.GT_MASK not in rollout.keys(True):
            raise ValueError("views=True needs the env's person mask: SapienTrackingEnv(target_mask=True)")
        data["pixels"] = rollout.get(keys.PIXELS)[keep].flatten(0, 1)
        data["mask"] = rollout.get(keys.GT_MASK)[keep].flatten(0, 1)
    return data


def collect_switcher_data(folder: str | os.PathLike, *, make_env: Callable[[int, int], Any],
                          make_policy: Callable[[Any], TensorDictModuleBase], worlds: int, num_envs: int, seed: int,
                          max_steps: int, every: int = 2, views: bool = False,
                          progress: Callable[[int, int], None] | None = None) -> list[Path]:
    """Collects (or completes) ``ceil(worlds / num_envs)`` chunk files in ``folder``; returns their paths.

    Args:
        folder: where ``chunk_<k>.pt`` go; chunks already there are kept (the run continues), and refused
            when they hold other worlds (another ``seed``, ``num_envs``, ``max_steps`` or ``every``).
        make_env: ``(seed, num_envs)`` -> a SAPIEN env with the switcher's crop (``crop_zoom``).
        make_policy: env -> the policy that drives (the shipped full system).
        worlds: episodes in all (one per world).
        num_envs: worlds rendered at a time.
        seed: chunk ``k``'s env seed is ``seed + k * num_envs``.
        max_steps: episode length.
        every: keep every ``every``-th step (neighbouring frames are nearly the same).
        views: also keep the full views and the person's masks (:data:`VIEW_DATA_FIELDS`; ``make_env``
            must build ``SapienTrackingEnv(target_mask=True)``); a kept chunk without them is refused.
        progress: called with ``(chunks done, chunks)`` after each chunk.
    """
    if worlds < 1 or num_envs < 1 or every < 1:
        raise ValueError(f"worlds={worlds}, num_envs={num_envs} and every={every} must be >= 1")
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    chunks = math.ceil(worlds / num_envs)
    paths = []
    for k in range(chunks):
        path = folder / f"chunk_{k:04d}.pt"
        n = min(num_envs, worlds - k * num_envs)
        asked = {"seed": seed + k * num_envs, "worlds": n, "max_steps": max_steps, "every": every}
        if views:  # only then: chunks collected before the field existed hold no views
            asked["views"] = True
        if not path.exists():
            data = _rollout_chunk(make_env, make_policy, asked["seed"], n, max_steps, every, views)
            atomic_torch_save({**asked, "image_layout": IMAGE_LAYOUT, **data}, path)
        else:  # kept: it must hold the worlds this run asks for (mmap: the header only is read)
            kept = torch.load(path, map_location="cpu", weights_only=True, mmap=True)
            other = {f: (kept.get(f), v) for f, v in asked.items() if kept.get(f) != v}
            if other:
                raise ValueError(f"{path} was collected with {', '.join(f'{f}={a}' for f, (a, _) in other.items())}; "
                                 f"this run asks for {', '.join(f'{f}={b}' for f, (_, b) in other.items())}: "
                                 "run with the settings it was collected with, or another data_dir / output_dir")
        paths.append(path)
        if progress is not None:
            progress(k + 1, chunks)
    return paths


def load_switcher_data(paths: Sequence[str | os.PathLike], *, views: bool = False) -> dict[str, torch.Tensor]:
    """The chunks' camera-steps concatenated (fields: :data:`SWITCHER_DATA_FIELDS`, and with ``views``
    :data:`VIEW_DATA_FIELDS`, which every chunk must then hold)."""
    if not paths:
        raise ValueError("no data chunks to load")
    parts = [_images_hwc(torch.load(p, map_location="cpu", weights_only=True)) for p in paths]
    fields = SWITCHER_DATA_FIELDS + (VIEW_DATA_FIELDS if views else ())
    for path, part in zip(paths, parts):
        missing = [f for f in fields if f not in part]
        if missing:
            raise ValueError(f"{path} holds no {', '.join(missing)} (collected without collect.views=true)")
    return {f: torch.cat([p[f] for p in parts]) for f in fields}


def _psi(switcher: torch.nn.Module, psi: torch.Tensor) -> torch.Tensor | None:
    return psi.float() if getattr(switcher, "feature_size", 0) else None


def _logits(switcher: torch.nn.Module, data: Mapping[str, torch.Tensor], idx) -> torch.Tensor:
    """``switcher``'s ``(M,)`` logits of the camera-steps ``data[...][idx]``, from what it reads."""
    if isinstance(switcher, MaskSwitcher):
        return switcher.logit(data["pixels"][idx])[..., 0]
    if isinstance(switcher, LearnedSwitcher):  # psi only (a vision file's own switcher)
        return switcher.logit(data["psi"][idx].float())[..., 0]
    psi = _psi(switcher, data["psi"][idx])
    if getattr(switcher, "reads_pixels", False):  # an ensemble with a MaskSwitcher member
        return switcher.logit(data["crop"][idx], psi, data["pixels"][idx])[..., 0]
    return switcher.logit(data["crop"][idx], psi)[..., 0]


@torch.no_grad()
def score_switcher(switcher: torch.nn.Module, data: Mapping[str, torch.Tensor], *, batch_size: int = 1024
                   ) -> dict[str, float]:
    """``recall``, ``specificity``, ``accuracy`` (:func:`~pamc_torchrl.evaluation.metrics.switcher_scores`),
    ``camera_steps`` and ``visible_fraction`` of ``switcher`` on collected camera-steps, and with their
    ``fraction`` ``specificity_fully_hidden``, ``sliver_seeing`` and ``sliver_share`` (the same function's)."""
    was_training = switcher.training
    switcher.eval()
    probs = torch.cat([torch.sigmoid(_logits(switcher, data, slice(i, i + batch_size)))
                       for i in range(0, len(data["visible"]), batch_size)])
    switcher.train(was_training)
    scores = {k.removeprefix("switcher_"): float(v)
              for k, v in switcher_scores(probs > switcher.threshold, data["visible"],
                                          fraction=data.get("fraction")).items()}
    return {**scores, "camera_steps": int(len(data["visible"]))}


def hidden_sample_weights(visible: torch.Tensor, fraction: torch.Tensor | None = None,
                          driven_label: torch.Tensor | None = None, *, sliver_weight: float = 1.0,
                          false_seeing_weight: float = 1.0) -> torch.Tensor:
    """Per-camera-step weights within a class (the ``sample_weight`` of
    :func:`~pamc_torchrl.objectives.balanced_class_weights`): 1, except in the hidden class, where a *sliver*
    (``fraction > 0``, :func:`~pamc_torchrl.evaluation.metrics.switcher_scores`) weighs ``sliver_weight`` and a
    fully hidden camera-step that the driving switcher called seeing (``driven_label``: the kept
    ``own_label``) weighs ``false_seeing_weight``: the mistakes that lead a camera, and through its pose the
    pose side, to a distractor.
    """
    if not (sliver_weight > 0 and false_seeing_weight > 0):
        raise ValueError(f"sliver_weight={sliver_weight} and false_seeing_weight={false_seeing_weight} must be > 0")
    visible = visible.bool()
    weight = torch.ones(len(visible))
    if sliver_weight != 1.0 or false_seeing_weight != 1.0:
        if fraction is None:
            raise ValueError(f"sliver_weight={sliver_weight} and false_seeing_weight={false_seeing_weight} need "
                             "the camera-steps' mask fraction")
        sliver = ~visible & (fraction.float() > 0)
        weight[sliver] = sliver_weight
        if false_seeing_weight != 1.0:
            if driven_label is None:
                raise ValueError(f"false_seeing_weight={false_seeing_weight} needs the driving switcher's labels")
            weight[~visible & ~sliver & driven_label.bool()] = false_seeing_weight
    return weight


def balanced_weights(visible: torch.Tensor, fraction: torch.Tensor | None = None,
                     driven_label: torch.Tensor | None = None, *, sliver_weight: float = 1.0,
                     false_seeing_weight: float = 1.0) -> torch.Tensor:
    """The switchers' one weighting rule (:func:`~pamc_torchrl.objectives.balanced_class_weights`) over all of
    the camera-steps: each class weighs half of ``len(visible)``, shared within the class by
    :func:`hidden_sample_weights`. :func:`fit_switcher` applies the same rule to each batch."""
    visible = visible.bool()
    n, positives = len(visible), int(visible.sum())
    if not 0 < positives < n:
        raise ValueError(f"the training camera-steps are all {'visible' if positives else 'hidden'}: nothing to learn")
    weight = hidden_sample_weights(visible, fraction, driven_label, sliver_weight=sliver_weight,
                                   false_seeing_weight=false_seeing_weight)
    return balanced_class_weights(visible, weight)


def switcher_loss(switcher: torch.nn.Module, *, mask_weight: float = 0.1, count_weight: float = 0.0,
                  fraction_weight: float = 0.0) -> SwitcherLoss:
    """The loss module :func:`fit_switcher` fits ``switcher`` with: :class:`~pamc_torchrl.objectives.MaskSwitcherLoss`
    for a :class:`~pamc_torchrl.modules.switchers.MaskSwitcher` (``mask_coeff=mask_weight``,
    ``count_coeff=count_weight``), else :class:`~pamc_torchrl.objectives.SwitcherLoss`
    (``fraction_coeff=fraction_weight``); balanced class weighting."""
    if isinstance(switcher, MaskSwitcher):
        return MaskSwitcherLoss(switcher, class_weighting="balanced", mask_coeff=mask_weight, count_coeff=count_weight)
    if count_weight > 0:
        raise ValueError(f"count_weight={count_weight} needs a MaskSwitcher (model=mask); got {type(switcher).__name__}")
    return SwitcherLoss(switcher, class_weighting="balanced", fraction_coeff=fraction_weight)


def switcher_tensordict(switcher: torch.nn.Module, data: Mapping[str, torch.Tensor],
                        sample_weight: torch.Tensor | None = None) -> TensorDict:
    """Collected camera-steps (:data:`SWITCHER_DATA_FIELDS`, :data:`VIEW_DATA_FIELDS`) as a ``(M,)`` TensorDict
    under the keys ``switcher`` and its loss read: the images under the switcher's own in_keys, the labels
    ``gt_visible`` / ``gt_visible_fraction`` / ``gt_mask`` and the ``switch_sample_weight`` ``(M, 1)``."""
    if isinstance(switcher, MaskSwitcher):
        images = {"pixels": switcher.in_keys[0]}
    elif isinstance(switcher, LearnedSwitcher):
        images = {"psi": switcher.in_keys[0]}
    else:
        images = {"crop": switcher.in_keys[-1], **({"psi": switcher.in_keys[0]} if _psi(switcher, data["psi"][:1]) is not None else {})}
    n = len(data["visible"])
    td = TensorDict({key: data[field] for field, key in images.items()}, batch_size=[n])
    td.set(keys.GT_VISIBLE, data["visible"].bool()[:, None])
    if "fraction" in data:
        td.set(keys.GT_VISIBLE_FRACTION, data["fraction"][:, None])
    if "mask" in data and isinstance(switcher, MaskSwitcher):
        td.set(keys.GT_MASK, data["mask"])
    if sample_weight is not None:
        td.set(keys.SWITCH_SAMPLE_WEIGHT, sample_weight.float()[:, None])
    return td


def fit_switcher(switcher: torch.nn.Module, train: Mapping[str, torch.Tensor],
                 validation: Mapping[str, Mapping[str, torch.Tensor]], *, epochs: int, batch_size: int, lr: float,
                 seed: int, checkpoint: str | os.PathLike, flip: bool = True, sliver_weight: float = 1.0,
                 false_seeing_weight: float = 1.0, fraction_weight: float = 0.0, mask_weight: float = 0.1,
                 count_weight: float = 0.0, subsample: float = 1.0, photometric: float = 0.0,
                 on_batch: Callable[[int, float], None] | None = None) -> dict[str, Any]:
    """Fits ``switcher`` through its loss module (:func:`switcher_loss`) with per-epoch validation; keeps the
    best epoch's weights in ``switcher``.

    Each epoch draws ``subsample`` of the camera-steps in a random order, in TensorDict batches of
    ``batch_size`` (:func:`switcher_tensordict`); the batch's images are mirrored and augmented, the loss
    module's ``loss_*`` entries summed, and Adam steps. The loss is balanced within each batch
    (:func:`~pamc_torchrl.objectives.balanced_class_weights`: each class weighs half of the batch, shared
    within the class by :func:`hidden_sample_weights`).

    Args:
        switcher: the module to train (its ``threshold`` is used for the validation scores).
        train: training camera-steps (:data:`SWITCHER_DATA_FIELDS`).
        validation: ``{map: camera-steps}``; the score is the mean over maps of (recall + specificity) / 2.
        epochs, batch_size, lr: the optimisation.
        seed: shuffling and augmentation.
        checkpoint: the epoch checkpoint (written atomically after each epoch; an existing one is resumed).
        flip: mirror half of each batch's images left-right.
        sliver_weight: how much more a *sliver* (a hidden camera-step with some of the person's pixels in
            view) weighs than a fully hidden one; the hidden class still weighs half in all
            (:func:`hidden_sample_weights`). Needs ``train["fraction"]`` when it is not 1.
        false_seeing_weight: the same for a fully hidden camera-step the driving switcher called seeing
            (``train["own_label"]``).
        fraction_weight: > 0: the loss adds this times the fraction head's squared error against
            :func:`~pamc_torchrl.modules.switchers.fraction_target` of ``train["fraction"]`` (with the same
            per-camera-step weights as the BCE, ``SwitcherLoss(fraction_coeff=)``); needs a switcher with a
            fraction head. The epoch is still chosen on the label.
        mask_weight: for a :class:`~pamc_torchrl.modules.switchers.MaskSwitcher` (which reads ``train["pixels"]``):
            the weight of its per-cell BCE against the person's mask (``train["mask"]``,
            ``MaskSwitcherLoss(mask_coeff=)``).
        count_weight: for a :class:`~pamc_torchrl.modules.switchers.MaskSwitcher`: > 0 adds this times the
            absolute error of its log expected pixel count (``MaskSwitcherLoss(count_coeff=)``).
        subsample: the share of the training camera-steps each epoch draws (anew each epoch; 1: all).
        photometric: > 0: the images of each batch (the views of a MaskSwitcher, the crops of a CropSwitcher)
            pass through :class:`~pamc_torchrl.training.augment.PhotometricAugment` of this strength
            (brightness, contrast, colour, noise, blur); the labels and masks are unchanged.
        on_batch: called with ``(batch index within the epoch, loss)``.

    Returns:
        ``{"history": [per-epoch figures], "best_epoch": int, "best_score": float}``.
    """
    if epochs < 1 or batch_size < 1 or not lr > 0:
        raise ValueError(f"epochs={epochs} and batch_size={batch_size} must be >= 1, lr={lr} > 0")
    if not validation:
        raise ValueError("fit_switcher needs validation camera-steps to choose the epoch")
    if fraction_weight < 0:
        raise ValueError(f"fraction_weight={fraction_weight} must be >= 0 (0: no fraction target)")
    augment = PhotometricAugment(strength=photometric) if photometric > 0 else None
    if not 0.0 < subsample <= 1.0 or mask_weight < 0 or count_weight < 0:
        raise ValueError(f"subsample={subsample} must be in (0, 1], mask_weight={mask_weight} and "
                         f"count_weight={count_weight} >= 0")
    masked = isinstance(switcher, MaskSwitcher)
    if masked and not all(f in train for f in VIEW_DATA_FIELDS):
        raise ValueError("a MaskSwitcher learns from the views and masks: collect with collect.views=true")
    loss_module = switcher_loss(switcher, mask_weight=mask_weight, count_weight=count_weight,
                                fraction_weight=fraction_weight)
    image_key = switcher.in_keys[0] if masked else switcher.in_keys[-1]
    features_key = switcher.in_keys[0] if not masked and len(switcher.in_keys) > 1 else None
    optimizer = torch.optim.Adam(switcher.parameters(), lr=lr)
    generator = torch.Generator().manual_seed(seed)
    history: list[dict[str, Any]] = []
    best: dict[str, Any] = {"epoch": -1, "score": -math.inf, "state": None}
    checkpoint = Path(checkpoint)
    if checkpoint.exists():
        saved = torch.load(checkpoint, map_location="cpu", weights_only=False)
        switcher.load_state_dict(saved["model"])
        optimizer.load_state_dict(saved["optimizer"])
        generator.set_state(saved["generator"])
        history, best = saved["history"], saved["best"]
    balanced_weights(train["visible"], train.get("fraction"), train.get("own_label"),  # its checks
                     sliver_weight=sliver_weight, false_seeing_weight=false_seeing_weight)
    data = switcher_tensordict(switcher, train, hidden_sample_weights(
        train["visible"], train.get("fraction"), train.get("own_label"), sliver_weight=sliver_weight,
        false_seeing_weight=false_seeing_weight))
    n = data.batch_size[0]
    for epoch in range(len(history), epochs):
        start = time.perf_counter()
        switcher.train()
        order = torch.randperm(n, generator=generator)[:math.ceil(subsample * n)]
        total, batches = 0.0, 0
        for b, i in enumerate(range(0, len(order), batch_size)):
            batch = data[order[i:i + batch_size]]
            if features_key is not None:
                batch.set(features_key, batch.get(features_key).float())
            if flip:
                mirror = torch.rand(batch.batch_size[0], generator=generator) < 0.5
                images = batch.get(image_key)
                batch.set(image_key, torch.where(mirror[:, None, None, None], images.flip(-2), images))  # (M, H, W, 3)
                if masked:
                    mask = batch.get(keys.GT_MASK)
                    batch.set(keys.GT_MASK, torch.where(mirror[:, None, None], mask.flip(-1), mask))
            if augment is not None:
                batch.set(image_key, _augment_hwc(augment, batch.get(image_key), generator))
            losses = loss_module(batch)
            loss = sum(v for k, v in losses.items() if k.startswith("loss_"))
            optimizer.zero_grad(set_to_none=True)
            loss.backward()
            optimizer.step()
            total += loss.item()
            batches += 1
            if on_batch is not None:
                on_batch(b, loss.item())
        scores = {name: score_switcher(switcher, data) for name, data in validation.items()}
        score = sum((s["recall"] + s["specificity"]) / 2 for s in scores.values()) / len(scores)
        history.append({"epoch": epoch, "loss": total / max(batches, 1), "validation": scores, "score": score,
                        "seconds": round(time.perf_counter() - start, 1)})
        if score > best["score"]:
            best = {"epoch": epoch, "score": score,
                    "state": {k: v.detach().clone() for k, v in switcher.state_dict().items()}}
        atomic_torch_save({"model": switcher.state_dict(), "optimizer": optimizer.state_dict(),
                           "generator": generator.get_state(), "history": history, "best": best}, checkpoint)
    switcher.load_state_dict(best["state"])
    switcher.eval()
    return {"history": history, "best_epoch": best["epoch"], "best_score": best["score"]}


# ---------------------------------------------------------------------- settings (recipes/conf/train_switcher.yaml)


@dataclass
class SwitcherCollectSettings:
    """The camera-steps the switcher learns from.

    Attributes:
        scenario: training map (``families``: the hall / square / street families).
        worlds: training episodes per round, one per world (each a fresh world of ``scenario``).
        rounds: collection rounds; round 0 is driven by the shipped system, round ``r > 0`` by the
            switcher fitted on rounds ``0 .. r-1`` (DAgger for the switcher: it learns on the
            camera-steps its own choices lead to), each followed by ``fit.epochs`` more epochs on all data.
        dagger_driver: which switcher drives rounds ``r > 0``: ``fitted`` (the crop switcher fitted so far)
            or ``exported`` (what the run exports: with ``combine_with_own`` the ensemble of the vision
            file's own switcher and the crop switcher, so that it learns on the states the deployed
            switcher leads to; without it the same as ``fitted``).
        still_view: the driving system has :class:`~pamc_torchrl.modules.switchers.StillViewGate` after its
            switcher, as in the shipped system (``False``: as the shipped switcher was collected).
        num_envs: worlds rendered at a time.
        every: keep every ``every``-th step.
        validation_scenarios: maps the epoch is chosen on (never a test map).
        validation_worlds: worlds per validation map (seed :data:`VALIDATION_SEED`).
        num_cameras, max_steps: the worlds' rig and episode length.
        crop_zoom: the env's ``crop_zoom`` (the crop's magnification).
        views: also keep every kept camera-step's full view and the person's mask in it
            (:data:`VIEW_DATA_FIELDS`; about 3.5x the disk), the data a ``model=mask`` switcher learns from.
    """

    scenario: str = "families"
    worlds: int = 128
    rounds: int = 1
    dagger_driver: str = "fitted"
    still_view: bool = False
    num_envs: int = 8
    every: int = 2
    validation_scenarios: list[str] = field(default_factory=lambda: list(VALIDATION_SCENARIOS))
    validation_worlds: int = 4
    num_cameras: int = 4
    max_steps: int = 500
    crop_zoom: float = 2.0
    views: bool = False

    def __post_init__(self) -> None:
        for name in ("worlds", "rounds", "num_envs", "every", "validation_worlds", "max_steps"):
            check_int(f"collect.{name}", getattr(self, name), minimum=1)
        check_int("collect.num_cameras", self.num_cameras, minimum=2)
        check_choice("collect.dagger_driver", self.dagger_driver, DAGGER_DRIVERS)
        check_float("collect.crop_zoom", self.crop_zoom, minimum=1.0)
        if not self.validation_scenarios:
            raise ValueError("collect.validation_scenarios is empty: the epoch is chosen on them")
        check_selection_maps("collect.validation_scenarios", self.validation_scenarios)


@dataclass
class SwitcherFitSettings:
    """Attributes: ``epochs``, ``batch_size``, ``lr`` (Adam), ``flip`` (mirror augmentation),
    ``sliver_weight`` and ``false_seeing_weight`` (:func:`balanced_weights`: the weight of a hidden
    camera-step with some of the person's pixels in view, and of a fully hidden one the driving switcher
    called seeing, against 1 for any other hidden one), ``fraction_weight`` (> 0: the switcher has a fraction
    head, and its squared error against the visible mask fraction joins the loss with this weight),
    ``mask_weight`` (``model=mask``: the weight of the per-cell mask BCE), ``count_weight`` (``model=mask``:
    the weight of the log pixel count's absolute error), ``subsample`` (the share of the
    training camera-steps each epoch draws), ``photometric`` (> 0: the strength of the photometric
    augmentation of the images, :class:`~pamc_torchrl.training.augment.PhotometricAugment`; 0: none);
    see :func:`fit_switcher`."""

    epochs: int = 6
    batch_size: int = 256
    lr: float = 3e-4
    flip: bool = True
    sliver_weight: float = 1.0
    false_seeing_weight: float = 1.0
    fraction_weight: float = 0.0
    mask_weight: float = 0.1
    count_weight: float = 0.0
    subsample: float = 1.0
    photometric: float = 0.0

    def __post_init__(self) -> None:
        check_int("fit.epochs", self.epochs, minimum=1)
        check_float("fit.photometric", self.photometric, minimum=0.0)
        if self.photometric > 0:
            PhotometricAugment(strength=self.photometric)  # its own range checks, naming the field
        check_int("fit.batch_size", self.batch_size, minimum=1)
        check_positive("fit.lr", self.lr)
        check_positive("fit.sliver_weight", self.sliver_weight)
        check_positive("fit.false_seeing_weight", self.false_seeing_weight)
        check_float("fit.fraction_weight", self.fraction_weight, minimum=0.0)
        check_float("fit.mask_weight", self.mask_weight, minimum=0.0)
        check_float("fit.count_weight", self.count_weight, minimum=0.0)
        check_float("fit.subsample", self.subsample, maximum=1.0)
        check_positive("fit.subsample", self.subsample)


@dataclass
class TrainSwitcherConfig:
    """``recipes/train_switcher.py``: a crop switcher for the shipped vision system.

    Attributes:
        vision_checkpoint: the vision system whose psi the switcher reads (and whose own switcher
            drives during collection).
        pose_checkpoint: the pose controller of the full system that drives.
        output_dir: epoch checkpoint, ``history.json``, ``curve.png`` (and the data chunks, unless ``data_dir``).
        data_dir: where the data chunks are collected, or found when already there (``None``:
            ``output_dir/data``); another run's folder refits on that run's camera-steps.
        init_checkpoint: a crop-switcher file to start the fit from (its architecture, not
            ``crop_feature_size`` / ``hidden_sizes``; it must read this ``vision_checkpoint``'s psi);
            ``None``: a fresh switcher.
        export_path: the shipped switcher file (with a ``.yaml`` beside it: command, commit, figures).
        seed: training worlds (``seed + k * num_envs``) and shuffling.
        model: which switcher is fitted: ``crop`` (:class:`~pamc_torchrl.modules.switchers.CropSwitcher`) or
            ``mask`` (:class:`~pamc_torchrl.modules.switchers.MaskSwitcher`: it learns the person's mask in
            the full view and counts its pixels; needs ``collect.views``).
        crop_feature_size, hidden_sizes, use_psi: the :class:`~pamc_torchrl.modules.switchers.CropSwitcher`.
        mask_channels: the :class:`~pamc_torchrl.modules.switchers.MaskSwitcher`'s three widths.
        combine_with_own: ``None``: export the crop switcher; ``"mean"`` / ``"min"`` / ``"max"``: export an
            :class:`~pamc_torchrl.modules.switchers.EnsembleSwitcher` of the vision file's own switcher and
            the crop switcher, their probabilities combined so.
        combine_with: further switcher files whose crop and mask switchers join that ensemble, in this order
            between the own switcher and this run's switcher (an ensemble file gives its
            :class:`~pamc_torchrl.modules.switchers.CropSwitcher` and
            :class:`~pamc_torchrl.modules.switchers.MaskSwitcher` members; each must read this
            ``vision_checkpoint``'s psi, or its images); needs ``combine_with_own``. ``[]``: none.
        own_member: whether the vision file's own switcher is one of that ensemble's members (``False``: only
            ``combine_with``'s switchers and this run's, e.g. a crop switcher and a mask switcher; needs
            ``combine_with_own`` and ``combine_with``).
        export_threshold: the exported switcher's threshold, the probability above which it says "seeing"
            (``None``: :data:`~pamc_torchrl.modules.switchers.SWITCH_PROB_THRESHOLD`, 0.5). Only the export
            carries it: the epoch is chosen, and DAgger rounds are driven, at 0.5. A deployed system's
            threshold is chosen closed loop on the validation protocol (``recipes/evaluate.py
            switcher_threshold=``), then written into the file by starting the run again with it (nothing is
            collected or fitted again).
        collect, fit: see :class:`SwitcherCollectSettings`, :class:`SwitcherFitSettings`.
        num_threads: torch CPU threads.
        progress: progress bars.
    """

    vision_checkpoint: str = "checkpoints/vision_controller.pt"
    pose_checkpoint: str = "checkpoints/pose_controller.pt"
    output_dir: str = "runs/train_switcher"
    data_dir: str | None = None
    init_checkpoint: str | None = None
    export_path: str = "checkpoints/crop_switcher.pt"
    seed: int = 20_000
    model: str = "crop"
    crop_feature_size: int = 256
    hidden_sizes: list[int] = field(default_factory=lambda: [256, 256])
    use_psi: bool = True
    mask_channels: list[int] = field(default_factory=lambda: [8, 16, 32])
    combine_with_own: str | None = None
    combine_with: list[str] = field(default_factory=list)
    own_member: bool = True
    export_threshold: float | None = None
    collect: SwitcherCollectSettings = field(default_factory=SwitcherCollectSettings)
    fit: SwitcherFitSettings = field(default_factory=SwitcherFitSettings)
    num_threads: int = 2
    progress: bool = True

    def __post_init__(self) -> None:
        check_seed("seed", self.seed, allow_none=False)
        if self.seed + self.collect.rounds * self.collect.worlds >= VALIDATION_SEED:
            raise ValueError(f"seed={self.seed} + collect.rounds x collect.worlds={self.collect.rounds * self.collect.worlds} "
                             f"reaches the validation seed "
                             f"{VALIDATION_SEED}: training worlds must not be validation worlds")
        check_int("num_threads", self.num_threads, minimum=1)
        check_choice("model", self.model, SWITCHER_MODELS)
        if self.fit.count_weight > 0 and self.model != "mask":
            raise ValueError(f"fit.count_weight={self.fit.count_weight} needs model=mask (it weighs a MaskSwitcher's "
                             f"pixel count), got model={self.model!r}")
        if self.model == "mask" and not self.collect.views:
            raise ValueError("model=mask learns from the full views and the person's masks: set collect.views=true")
        if self.model == "mask" and self.init_checkpoint is not None:
            raise ValueError(f"init_checkpoint={self.init_checkpoint!r}: only model=crop starts from a file")
        if self.export_threshold is not None and not 0.0 < self.export_threshold < 1.0:
            raise ValueError(f"export_threshold={self.export_threshold}: a probability in (0, 1) "
                             "(null: 0.5, the threshold the epoch is chosen at)")
        if self.combine_with_own is not None:
            check_choice("combine_with_own", self.combine_with_own, ENSEMBLE_REDUCTIONS)
        if self.combine_with and self.combine_with_own is None:
            raise ValueError(f"combine_with={self.combine_with}: joining other switchers needs combine_with_own "
                             f"(one of {ENSEMBLE_REDUCTIONS}), the ensemble's reduction")
        if not self.own_member and (self.combine_with_own is None or not self.combine_with):
            raise ValueError(f"own_member=false leaves the vision file's own switcher out of the exported ensemble, "
                             f"which needs combine_with_own (one of {ENSEMBLE_REDUCTIONS}) and combine_with "
                             f"(other members); got combine_with_own={self.combine_with_own!r}, "
                             f"combine_with={self.combine_with}")
        for i, path in enumerate(self.combine_with):
            if not os.path.isfile(path):
                raise ValueError(f"combine_with[{i}]={path!r}: no such file (a switcher file, e.g. "
                                 "checkpoints/members/mask_switcher.pt)")


def train_switcher_config(cfg: Any = None) -> TrainSwitcherConfig:
    """:class:`TrainSwitcherConfig` from a Hydra config or a dict (unknown keys and wrong types are errors)."""
    from pamc_torchrl.training.config import merge_settings

    return merge_settings(TrainSwitcherConfig, cfg)
