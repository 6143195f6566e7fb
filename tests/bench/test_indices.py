"""The indices benchmark: batched against its loop, the quick run, BLAS thread pinning."""

from __future__ import annotations

import ctypes
import glob
import os

import numpy as np

from pipeline.bench import registry
from pipeline.bench.indices import (
    INDEX_NAMES,
    evaluate_batched,
    evaluate_loop,
    make_workload,
    max_relative_difference,
    single_blas_thread,
)
from pipeline.kinematics.branches import branch_signs
from pipeline.robots import get_robot
from tests.indices.pinocchio_reference import MASSES


def test_indices_benchmark_agrees_with_its_loop() -> None:
    arm = get_robot("iiwa14")
    work = make_workload(arm, 6, 5, seed=92)
    ours, valid = evaluate_batched(arm, MASSES, branch_signs(arm), work)
    loop, ik_seconds = evaluate_loop(arm, MASSES, work)
    assert valid.any() and ik_seconds > 0
    for name in INDEX_NAMES:
        assert ours[name].shape[:3] == valid.shape
    assert max_relative_difference(ours, valid, loop) < 1e-9
    # A perturbed result is caught.
    broken = dict(ours, k_eta=np.asarray(ours["k_eta"]) * (1 + 1e-6))
    assert max_relative_difference(broken, valid, loop) > 1e-7


def test_indices_benchmark_quick_run() -> None:
    result = registry()["indices"](True)
    assert result.name == "indices" and result.unit == "configurations"
    assert result.extra["configurations"] == 40 * 25 * 8
    assert result.extra["max_rel_diff"] < 1e-9
    assert result.per_second > 0 and result.baseline_per_second > 0 and result.peak_mib > 0


def test_single_blas_thread_pins_and_restores_openblas() -> None:
    site = os.path.dirname(os.path.dirname(np.__file__))
    (library,) = glob.glob(os.path.join(site, "numpy.libs", "libscipy_openblas64_*.so"))
    threads = ctypes.CDLL(library).scipy_openblas_get_num_threads64_
    before = threads()
    with single_blas_thread() as pinned:
        assert pinned and threads() == 1
    assert threads() == before


def test_condition_number_benchmark_quick_run() -> None:
    result = registry()["condition_number"](True)
    assert result.extra["jacobians"] == 5_000 and result.per_second > 0 and result.baseline_per_second > 0
    assert result.extra["max_rel_diff_lapack_kappa_le_50"] < 1e-12
    assert result.extra["max_rel_err_over_eps_kappa2"] < 4.0
