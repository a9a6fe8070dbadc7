"""Switchers: which cameras see the target (label ``g = 1``) and so follow the vision side.

A switcher is a ``TensorDictModule`` that writes ``("agents", "switch_label")``, float ``(*batch, N, 1)`` in
``{0, 1}``. :class:`~pamc_torchrl.modules.policy.SwitchGatedPolicy` lets a camera with ``g = 1`` act with the
vision-side controller and a camera with ``g = 0`` with the pose controller, and feeds every label to the pose
controller. A learned switcher also writes ``switch_logit`` and ``switch_prob``; a gate wraps a switcher and
rewrites some of its labels (all but two take "seeing" labels away). Every one of them, by file (keys in the
``("agents", ...)`` group):

=========================  ==========  =============================================  ====================================  ==========================================================
class                      file        reads                                          writes                                trained
=========================  ==========  =============================================  ====================================  ==========================================================
``RandomSwitcher``         labels      ``is_init``, its last labels; ``gt_visible``   ``switch_label``                      no: random draws (phase 1)
                                       (``mode="occlusion"``)
``GroundTruthSwitcher``    labels      ``gt_visible``                                 ``switch_label``                      no: the ideal switcher, an evaluation reference
``FalseSeeingSwitcher``    labels      ``gt_visible``, ``is_init``,                   ``switch_label``, ``vision_action``,  no: ground truth plus false "seeing" episodes (phase 1)
                                       ``vision_action``, its state                   its state
``LearnedSwitcher``        learned     ``vision_features`` (psi)                      ``switch_logit/prob/label``           BCE on ``gt_visible`` (``SwitcherLoss``, ``fit_switcher``)
``CropSwitcher``           learned     ``crop`` (and psi)                             ``switch_logit/prob/label``           BCE on ``gt_visible`` (+ fraction head on
                                                                                                                            ``gt_visible_fraction``: ``SwitcherLoss(fraction_coeff=)``)
``MaskSwitcher``           learned     ``pixels``                                     ``switch_logit/prob/label``           per-cell BCE on ``gt_mask`` + BCE on ``gt_visible``
                                                                                                                            + log pixel count (``MaskSwitcherLoss``)
``EnsembleSwitcher``       combine     what its members read                          ``switch_logit/prob/label``           its members, each on its own; the ``reduce`` rule is fixed
``ExposedSwitcher``        exposure    what its switcher reads (images brightened)    its switcher's outputs                its switcher; ``target_mean``, ``max_gain`` chosen on validation
``HysteresisGate``         gates       its switcher's inputs, ``is_init``,            its switcher's outputs,               no: ``keep_threshold`` chosen on validation
                                       ``last_seeing``                                ``last_seeing``
``ReacquireGate``          gates       its switcher's inputs, ``is_init``,            its switcher's outputs                no: ``lost_threshold``, ``after_unseen_steps`` chosen on validation
                                       ``target_memory`` (the pose side's)
``StillViewGate``          gates       its switcher's inputs, ``pixels``,             its switcher's outputs,               no: ``max_changed_share``, ``lags`` chosen on validation
                                       ``view_history``, ``is_init``                  ``view_history``
``OnsetGate``              gates       its switcher's inputs, ``is_init``,            its switcher's outputs,               no: ``steps`` chosen on validation
                                       ``seeing_run``                                 ``seeing_run``
``ConsensusGate``          gates       its switcher's inputs, ``pose``                its switcher's outputs                no: ``threshold_deg`` chosen on validation
=========================  ==========  =============================================  ====================================  ==========================================================

* :mod:`~pamc_torchrl.modules.switchers.labels`: label sources (random, ground truth, false seeing);
* :mod:`~pamc_torchrl.modules.switchers.learned`: learned switchers, one per input;
* :mod:`~pamc_torchrl.modules.switchers.combine`: ensembles, and :func:`switcher_from_config` (a checkpoint's
  ``switcher_config`` to a module);
* :mod:`~pamc_torchrl.modules.switchers.exposure`: a switcher that reads dim views brightened (a camera's auto gain);
* :mod:`~pamc_torchrl.modules.switchers.gates`: the gates and their base :class:`SwitcherGate`.

The shipped system (``checkpoints/system.yaml``) is an ``EnsembleSwitcher`` of ``MaskSwitcher`` members
(``reduce="min"``) behind a ``StillViewGate``.
"""

from pamc_torchrl.modules.switchers.combine import ENSEMBLE_REDUCTIONS, EnsembleSwitcher, switcher_from_config
from pamc_torchrl.modules.switchers.exposure import EXPOSED_IMAGE_KEYS, ExposedSwitcher, auto_exposure
from pamc_torchrl.modules.switchers.gates import (
    STILL_VIEW_LAGS,
    ConsensusGate,
    HysteresisGate,
    OnsetGate,
    ReacquireGate,
    StillViewGate,
    SwitcherGate,
    changed_share,
    consensus_disagreement_deg,
    relabel_outliers,
)
from pamc_torchrl.modules.switchers.labels import SWITCH_MODES, FalseSeeingSwitcher, GroundTruthSwitcher, RandomSwitcher
from pamc_torchrl.modules.switchers.learned import (
    FRACTION_LINE,
    SWITCH_PROB_THRESHOLD,
    CropSwitcher,
    LearnedSwitcher,
    MaskSwitcher,
    fraction_target,
)

__all__ = [
    "RandomSwitcher", "GroundTruthSwitcher", "FalseSeeingSwitcher", "SWITCH_MODES",
    "LearnedSwitcher", "CropSwitcher", "MaskSwitcher", "SWITCH_PROB_THRESHOLD", "FRACTION_LINE", "fraction_target",
    "EnsembleSwitcher", "ENSEMBLE_REDUCTIONS", "switcher_from_config",
    "ExposedSwitcher", "EXPOSED_IMAGE_KEYS", "auto_exposure",
    "SwitcherGate", "StillViewGate", "STILL_VIEW_LAGS", "changed_share", "HysteresisGate", "ReacquireGate",
    "OnsetGate", "ConsensusGate", "consensus_disagreement_deg", "relabel_outliers",
]
