"""Phase-2 training-log helpers."""

from pamc_torchrl.training.phase2 import dagger_to_a2c_frames


def test_dagger_to_a2c_switch_is_read_from_the_stage_flag_not_from_beta():
    # two DAgger stages joined (the second with beta 0 throughout), then A2C from frame 500
    log = {"frames": [100.0, 200.0, 300.0, 400.0, 500.0, 600.0],
           "beta": [0.2, 0.1, 0.0, 0.0, 0.0, 0.0],
           "dagger_stage": [1.0, 1.0, 1.0, 1.0, 0.0, 0.0]}
    assert dagger_to_a2c_frames(log) == [400.0]
    assert dagger_to_a2c_frames({"frames": [1.0, 2.0], "dagger_stage": [1.0, 1.0]}) == []
