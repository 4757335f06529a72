"""Stopping a run cleanly on SIGINT or SIGTERM: ``hlpm run`` installs :func:`install`; the engines
check :func:`requested` between chunks of at most ~1 s of wall time (LAMMPS) or every step
(reference), write a checkpoint and raise :class:`Interrupted`.  A second signal stops at once."""

import signal

_state = {"signal": None}


class Interrupted(Exception):
    """A run stopped by a signal at ``step`` (its checkpoint, if any, at ``checkpoint``)."""

    def __init__(self, signum, step, n_steps, checkpoint=None):
        super().__init__(f"stopped by {signal.Signals(signum).name} at step {step} of {n_steps}")
        self.signum, self.step, self.n_steps, self.checkpoint = signum, step, n_steps, checkpoint

    @property
    def exit_code(self):
        return 128 + self.signum


def _handler(signum, frame):
    if _state["signal"] is not None:  # the second one: no waiting for the chunk
        raise KeyboardInterrupt
    _state["signal"] = signum


def install():
    """Catch SIGINT and SIGTERM (the main thread of the main interpreter only)."""
    _state["signal"] = None
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, _handler)


def requested():
    """The signal number asked for a stop, or None."""
    return _state["signal"]


def reset():
    _state["signal"] = None
