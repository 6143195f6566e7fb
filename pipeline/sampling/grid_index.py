"""Grid indices evaluated again on demand instead of stored.

A long run's grid would hold every index at every state — 36 bytes per branch state,
518 MiB for 10,000 poses × 180 E1 values × 8 branches — yet planning reads only the
objective's values and which states the task allows (both kept by the sampler). The
other indices are read at a few states: those the plan, the baselines and the per-pose
bests pick, and the states of single poses that an infeasibility explanation
describes. :class:`SolvedIndex` gives them there, evaluated by
:func:`pipeline.sampling.grid_states.grid_states` — the sampler's own code path, so the
values equal the sampled ones bit for bit (``tests/sampling/test_grid_index.py``).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from pipeline.kinematics.branches import N_BRANCHES
from pipeline.sampling.sampler import CHUNK_STATES, TaskArrays
from pipeline.tasks.task import Task
from pipeline.types import FloatArray


def _integers(item: Any) -> bool:
    """True for an integer or an array of integers (a fancy index, not a slice or a mask)."""
    if isinstance(item, (int, np.integer)):
        return True
    return isinstance(item, (np.ndarray, list, tuple)) and np.asarray(item).dtype.kind in "iu"


class SolvedIndex:
    """The ``(P, A, B, K)`` values of one grid field (a :class:`~pipeline.sampling.grid.SampledGrid`
    index name), evaluated where they are read.

    ``index[p]`` and ``index[start:stop]`` evaluate whole poses; ``index[p, a, b, k]`` with
    integer arrays evaluates those states only; ``np.asarray(index)`` evaluates the whole
    grid (chunk by chunk). Any other key reads the whole grid first.
    """

    def __init__(
        self,
        task: Task,
        arrays: TaskArrays,
        parameter_rad: FloatArray,
        tool_rotation_rad: FloatArray,
        name: str,
        dtype: np.dtype[Any],
    ):
        self.task, self.arrays, self.name = task, arrays, name
        self.parameter_rad, self.tool_rotation_rad = parameter_rad, tool_rotation_rad
        self.shape = (len(task.poses), tool_rotation_rad.size, parameter_rad.size, N_BRANCHES)
        self.ndim = 4
        self.dtype = np.dtype(dtype)

    @property
    def size(self) -> int:
        """States of the grid, as an array's ``size``."""
        return int(np.prod(self.shape))

    @property
    def nbytes(self) -> int:
        """Bytes held: none beyond the task (the values are not stored)."""
        return 0

    def _evaluate(self, poses: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """The field at the states ``(poses, a, b)`` ``(N,)`` × 8 branches, ``(N, K)``."""
        from pipeline.sampling.grid_states import grid_states  # it builds on the sampler

        out = np.empty((poses.size, N_BRANCHES), dtype=self.dtype)
        for start in range(0, poses.size, CHUNK_STATES):
            rows = slice(start, start + CHUNK_STATES)
            ev = grid_states(
                self.task,
                self.arrays,
                poses[rows],
                self.tool_rotation_rad[a[rows]],
                self.parameter_rad[b[rows]],
                needed={self.name},
            )
            out[rows] = getattr(ev, self.name)
        return out

    def poses(self, poses: np.ndarray) -> np.ndarray:
        """The field at whole ``poses`` (m,), shape ``(m, A, B, K)``."""
        grid = np.meshgrid(
            np.asarray(poses, np.int64), np.arange(self.shape[1]), np.arange(self.shape[2]), indexing="ij"
        )
        return self._evaluate(*(g.ravel() for g in grid)).reshape((np.size(poses),) + self.shape[1:])

    def states(self, poses: np.ndarray, a: np.ndarray, b: np.ndarray, k: np.ndarray) -> np.ndarray:
        """The field at the states ``(poses, a, b, k)`` (broadcast together), shaped like them."""
        poses, a, b, k = np.broadcast_arrays(*(np.asarray(x, dtype=np.int64) for x in (poses, a, b, k)))
        shape = poses.shape
        flat = [np.ravel(x) for x in (poses, a, b, k)]
        for x, size in zip(flat, self.shape, strict=True):
            if x.size and (x.min() < -size or x.max() >= size):
                raise IndexError(f"index out of range for {self.name} of shape {self.shape}")
        flat = [np.where(x < 0, x + size, x) for x, size in zip(flat, self.shape, strict=True)]
        out: np.ndarray = self._evaluate(flat[0], flat[1], flat[2])[np.arange(flat[0].size), flat[3]]
        return out.reshape(shape)

    def __array__(self, dtype: Any = None, copy: Any = None) -> np.ndarray:
        out = self.poses(np.arange(self.shape[0]))
        return out if dtype is None else out.astype(dtype)

    def __getitem__(self, key: Any) -> Any:
        key = key if isinstance(key, tuple) else (key,)
        if len(key) == 4 and all(_integers(item) for item in key):
            return self.states(*key)
        first, rest = key[0], key[1:]
        whole_poses = isinstance(first, (int, np.integer, slice))
        if whole_poses and not any(item is Ellipsis for item in rest):
            picked = np.arange(self.shape[0])[first]
            block = self.poses(np.atleast_1d(picked))
            return block[(0 if picked.ndim == 0 else slice(None),) + rest]
        return np.asarray(self)[key]
