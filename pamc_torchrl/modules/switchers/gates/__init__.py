"""Gates: modules placed after a switcher that rewrite some of its labels.

Each wraps a switcher (:class:`SwitcherGate`), runs it, then rewrites ``("agents", "switch_label")``:
:class:`HysteresisGate` (a camera that saw at the last step keeps seeing down to a lower probability; the one gate
that adds "seeing" labels, so it runs first), :class:`ReacquireGate` (a world the pose side has lost for a few steps
accepts a lower probability; it adds labels too, and runs second),
:class:`StillViewGate` (a view that has not changed), :class:`OnsetGate` (too few "seeing" steps in a row),
:class:`ConsensusGate` (pointing away from where the other seeing cameras see the target). They read only what
the cameras have (images, poses, labels), so they are deployable parts of a policy; nothing in them is trained.
"""

from pamc_torchrl.modules.switchers.gates.base import SwitcherGate
from pamc_torchrl.modules.switchers.gates.consensus import ConsensusGate, consensus_disagreement_deg, relabel_outliers
from pamc_torchrl.modules.switchers.gates.hysteresis import HysteresisGate
from pamc_torchrl.modules.switchers.gates.onset import OnsetGate
from pamc_torchrl.modules.switchers.gates.reacquire import ReacquireGate
from pamc_torchrl.modules.switchers.gates.still_view import STILL_VIEW_LAGS, StillViewGate, changed_share

__all__ = ["SwitcherGate", "HysteresisGate", "ReacquireGate", "StillViewGate", "STILL_VIEW_LAGS", "changed_share",
           "OnsetGate", "ConsensusGate", "consensus_disagreement_deg", "relabel_outliers"]
