"""Stop a training run on Ctrl-C or ``kill`` without losing what it learned since the last checkpoint.

:class:`GracefulStop` turns the first SIGINT or SIGTERM into a request that the training loop
reads between two iterations, where the model, the optimiser and the counters agree with one
another: the loop then writes its checkpoint and exits with the shell's status for the signal
(130 for SIGINT, 143 for SIGTERM). ``resume=true`` continues from there. A second signal
aborts at once (the default behaviour), for a loop that is stuck.

Examples:
    >>> import os, signal
    >>> with GracefulStop() as stop:
    ...     os.kill(os.getpid(), signal.SIGINT)  # what Ctrl-C sends
    ...     stop.requested
    True
"""

from __future__ import annotations

import signal
import sys
import threading
from types import FrameType
from typing import Any

__all__ = ["GracefulStop"]


class GracefulStop:
    """Context manager: the first SIGINT / SIGTERM sets :attr:`requested` instead of killing the process.

    Outside the main thread (where Python cannot install signal handlers) it does nothing and
    :attr:`requested` stays ``False``.

    Args:
        signals: the signals to catch.
        message: printed to stderr when the first signal arrives.
    """

    def __init__(self, signals: tuple[int, ...] = (signal.SIGINT, signal.SIGTERM),
                 message: str = "stopping after this iteration: writing a checkpoint (signal again to abort now)"
                 ) -> None:
        self.signals = signals
        self.message = message
        self.signum: int | None = None
        """The first signal received, ``None`` before one."""
        self._previous: dict[int, Any] = {}

    @property
    def requested(self) -> bool:
        """Whether a signal asked the run to stop."""
        return self.signum is not None

    @property
    def signal_name(self) -> str:
        """``"SIGINT"`` / ``"SIGTERM"`` (empty before a signal)."""
        return signal.Signals(self.signum).name if self.signum is not None else ""

    @property
    def exit_code(self) -> int:
        """The shell's exit status for the signal: ``128 + signal number``."""
        return 128 + (self.signum or 0)

    def exit_if_requested(self, saved: str) -> None:
        """Call once the loop has written its checkpoint: after a signal, exits with its status.

        Args:
            saved: what was saved, for the message (``"runs/x/checkpoint.pt at iteration 12"``).

        Raises:
            SystemExit: with :attr:`exit_code`, when a signal was received.
        """
        if self.requested:
            print(f"{self.signal_name}: saved {saved}; continue with resume=true", flush=True)
            raise SystemExit(self.exit_code)

    def _handle(self, signum: int, frame: FrameType | None) -> None:
        if self.signum is not None:  # the second one: give up waiting
            self._restore()
            if signum == signal.SIGINT:
                raise KeyboardInterrupt
            sys.exit(128 + signum)
        self.signum = signum
        print(f"\n{signal.Signals(signum).name}: {self.message}", file=sys.stderr, flush=True)

    def _restore(self) -> None:
        for signum, handler in self._previous.items():
            signal.signal(signum, handler)
        self._previous.clear()

    def __enter__(self) -> GracefulStop:
        if threading.current_thread() is threading.main_thread():
            for signum in self.signals:
                self._previous[signum] = signal.signal(signum, self._handle)
        return self

    def __exit__(self, *exc: object) -> None:
        self._restore()
