"""pamc-torchrl: Pose-Assisted Multi-Camera collaboration for active object tracking, on TorchRL."""

__version__ = "0.1.0"
