"""Shared test set-up: few threads (CI has 2 cores), deterministic defaults."""

import torch

torch.set_num_threads(1)
