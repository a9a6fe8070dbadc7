"""Compares two modules' weights, for tests of what a checkpoint holds."""

from __future__ import annotations

import torch


def same_weights(a: torch.nn.Module, b: torch.nn.Module) -> bool:
    """Whether ``a`` and ``b`` have the same state-dict keys and equal tensors under each."""
    sa, sb = a.state_dict(), b.state_dict()
    return sa.keys() == sb.keys() and all(torch.equal(sa[k], sb[k]) for k in sa)
