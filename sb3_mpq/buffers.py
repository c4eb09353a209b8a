"""Replay buffers saved at the size of what they hold.

SB3 preallocates a replay buffer at its capacity (1,000,000 transitions by default) and pickles all of it, so a
checkpoint of a 100-step run is hundreds of MB. The rows never written are zeros (``np.zeros`` at construction): a
saved buffer keeps only the written rows, and loading puts the zeros back, giving the buffer that was saved.
"""

from __future__ import annotations

import copy
from typing import Any

import numpy as np
from stable_baselines3.common.buffers import DictReplayBuffer, ReplayBuffer

# Only SB3's own buffers, whose every per-row array starts as zeros; any other class is saved whole, as SB3 does.
_TRIMMABLE = (ReplayBuffer, DictReplayBuffer)
_ROW_ARRAYS = ("observations", "next_observations", "actions", "rewards", "dones", "timeouts")


def written_rows(buffer: ReplayBuffer) -> ReplayBuffer:
    """A shallow copy of ``buffer`` holding only its written rows (``buffer`` itself when full or of another class)."""
    if type(buffer) not in _TRIMMABLE or buffer.full:
        return buffer
    # One row past pos: with optimize_memory_usage the newest next observation is stored there.
    rows = min(buffer.pos + 1, buffer.buffer_size)
    trimmed = copy.copy(buffer)
    for name in _ROW_ARRAYS:
        setattr(trimmed, name, _map_arrays(getattr(buffer, name, None), lambda array: array[:rows]))
    return trimmed


def restore_capacity(buffer: ReplayBuffer) -> None:
    """Give a buffer saved by :func:`written_rows` its capacity back, unwritten rows zero; others are left as they are."""
    if type(buffer) not in _TRIMMABLE:
        return

    def padded(array: np.ndarray) -> np.ndarray:
        if len(array) == buffer.buffer_size:
            return array
        whole = np.zeros((buffer.buffer_size, *array.shape[1:]), dtype=array.dtype)
        whole[: len(array)] = array
        return whole

    for name in _ROW_ARRAYS:
        if hasattr(buffer, name):
            setattr(buffer, name, _map_arrays(getattr(buffer, name), padded))


def _map_arrays(value: Any, function) -> Any:
    """``function`` applied to an array, or to each array of a dict of them (DictReplayBuffer); None stays None."""
    if value is None:
        return None
    if isinstance(value, dict):
        return {key: function(array) for key, array in value.items()}
    return function(value)
