import sys

import pytest
import torch

from pamc_torchrl.runtime import configure_cpu, keep_heap


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="mallopt is glibc's")
def test_keep_heap_applies_on_glibc():
    assert keep_heap() is True


def test_configure_cpu_sets_threads_and_rejects_bad_counts():
    before = torch.get_num_threads()
    try:
        configure_cpu(1, keep_freed_memory=False)
        assert torch.get_num_threads() == 1
        with pytest.raises(ValueError, match="num_threads=0"):
            configure_cpu(0)
    finally:
        torch.set_num_threads(before)


def test_core_imports_load_no_optional_dependency():
    # The pose env, the modules and the losses need only torch, torchrl, tensordict and numpy.
    import subprocess
    import sys

    code = ("import sys; import pamc_torchrl.envs, pamc_torchrl.modules, pamc_torchrl.objectives, pamc_torchrl.world; "
            "print(sorted(m for m in ('sapien', 'cv2', 'rerun', 'hydra', 'matplotlib', 'omegaconf') if m in sys.modules))")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=True)
    assert done.stdout.strip() == "[]"
