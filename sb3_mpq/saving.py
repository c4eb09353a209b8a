"""Files written whole, and replay buffers saved at the size of what they hold.

A Ctrl-C inside a write is held until the file is whole (:func:`ctrl_c_after_writing`). SB3 preallocates a replay
buffer at its capacity (1,000,000 transitions by default) and pickles all of it, so a checkpoint of a 100-step run is
hundreds of MB. The rows never written are zeros (``np.zeros`` at construction): a saved buffer keeps only the
written rows (:func:`save_replay_buffer`), and unpickling it puts the zeros back (:func:`padded_buffer`), so that any
loader, plain SB3's ``load_replay_buffer`` too, gets the buffer that was saved, at its capacity.
"""

from __future__ import annotations

import contextlib
import io
import pathlib
import signal
import threading
from collections.abc import Iterator
from typing import Any

import numpy as np
from stable_baselines3.common.buffers import DictReplayBuffer, ReplayBuffer
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm
from stable_baselines3.common.save_util import save_to_pkl

from sb3_mpq.buffers import PlannedReplayBuffer

# Only SB3's own buffers and ours, whose every per-row array starts as zeros; any other class is saved whole, as SB3
# does. PlannedReplayBuffer's plan arrays (plan_arrays) grow with the rows written and are trimmed, never padded.
_TRIMMABLE = (ReplayBuffer, DictReplayBuffer, PlannedReplayBuffer)
_ROW_ARRAYS = ("observations", "next_observations", "actions", "rewards", "dones", "timeouts")


@contextlib.contextmanager
def ctrl_c_after_writing() -> Iterator[None]:
    """Ctrl-C while a file is written takes effect once the file is whole. A KeyboardInterrupt inside torch's zip
    writer leaves a truncated file and comes out as a RuntimeError, which rl-zoo3's ``except KeyboardInterrupt``
    (its save on Ctrl-C) does not catch. Only where Python's own handler is installed, in the main thread."""
    if threading.current_thread() is not threading.main_thread() or (
        signal.getsignal(signal.SIGINT) is not signal.default_int_handler
    ):
        yield
        return
    interrupted: list[int] = []
    previous = signal.signal(signal.SIGINT, lambda signum, frame: interrupted.append(signum))
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
    if interrupted:
        raise KeyboardInterrupt


def save_replay_buffer(model: OffPolicyAlgorithm, path: str | pathlib.Path | io.BufferedIOBase) -> None:
    """``model``'s replay buffer pickled to ``path`` as SB3 does, its written rows only, the file written whole."""
    assert model.replay_buffer is not None, "The replay buffer is not defined"
    with ctrl_c_after_writing():
        save_to_pkl(path, written_rows(model.replay_buffer), model.verbose)


def written_rows(buffer: ReplayBuffer) -> ReplayBuffer | _TrimmedBuffer:
    """What to pickle for ``buffer``: its written rows only, unpickled at full capacity (``buffer`` itself when it is
    full or of another class)."""
    if type(buffer) not in _TRIMMABLE or buffer.full:
        return buffer
    # One row past pos: with optimize_memory_usage the newest next observation is stored there.
    rows = min(buffer.pos + 1, buffer.buffer_size)
    state = dict(vars(buffer))
    for name in (*_ROW_ARRAYS, "plan_arrays"):
        if name in state:
            state[name] = _map_arrays(state[name], lambda array: array[:rows])
    return _TrimmedBuffer(type(buffer), state)


class _TrimmedBuffer:
    """A buffer's class and its state with the written rows only; it unpickles as that class, padded back."""

    def __init__(self, buffer_class: type[ReplayBuffer], state: dict[str, Any]):
        self.buffer_class, self.state = buffer_class, state

    def __reduce__(self):
        return padded_buffer, (self.buffer_class, self.state)


def padded_buffer(buffer_class: type[ReplayBuffer], state: dict[str, Any]) -> ReplayBuffer:
    """The buffer of a file written by :func:`save_replay_buffer`: its rows as saved, then zeros up to its capacity
    (a PlannedReplayBuffer's plan arrays grow on their own)."""
    buffer = buffer_class.__new__(buffer_class)
    buffer.__dict__.update(state)

    def padded(array: np.ndarray) -> np.ndarray:
        whole = np.zeros((buffer.buffer_size, *array.shape[1:]), dtype=array.dtype)
        whole[: len(array)] = array
        return whole

    for name in _ROW_ARRAYS:
        if getattr(buffer, name, None) is not None:
            setattr(buffer, name, _map_arrays(getattr(buffer, name), padded))
    return buffer


def _map_arrays(value: Any, function) -> Any:
    """``function`` applied to an array, or to each array of a dict of them (DictReplayBuffer); None stays None."""
    if value is None:
        return None
    if isinstance(value, dict):
        return {key: function(array) for key, array in value.items()}
    return function(value)
