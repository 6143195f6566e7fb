"""The public API exported from pipeline/__init__.py."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

import pipeline
from pipeline import InputError, task_from_dict

PRESS = {
    "name": "press",
    "robot": "iiwa14",
    "redundancy": {"parameterisation": "swivel", "step_deg": 10},
    "objective": {"maximise": "lambda_sat"},
    "limits": {"max_parameter_step_deg": 20, "max_joint_step_deg": 30},
    "poses": [{"name": "p1", "position_m": np.array([0.5, 0.0, 0.4]), "approach": (0, 0, -1), "kind": "drill"}],
}


def test_every_exported_name_resolves_and_import_stays_light() -> None:
    assert sorted(pipeline.__all__) == sorted(["__version__", *pipeline._API])
    for name in pipeline.__all__:
        assert getattr(pipeline, name) is not None
    script = "import sys, pipeline; print(sorted(m for m in sys.modules if m.startswith('pipeline')))"
    loaded = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True).stdout
    assert loaded.strip() == "['pipeline', 'pipeline.kernel_cache']"  # the kernels' cache folder, set first
    with pytest.raises(AttributeError, match="has no attribute 'plan_tsk'"):
        _ = pipeline.plan_tsk  # type: ignore[attr-defined]


def test_a_task_from_a_dict_takes_numpy_arrays_and_tuples() -> None:
    task = task_from_dict(PRESS)
    np.testing.assert_array_equal(task.poses[0].position_m, [0.5, 0.0, 0.4])
    np.testing.assert_allclose(task.poses[0].rotation[:, 2], [0.0, 0.0, -1.0])
    assert task.source == "<dict>"


def test_a_task_from_a_dict_names_the_field_of_a_mistake() -> None:
    bad = {**PRESS, "limits": {"max_parameter_step_deg": "20", "max_joint_step_deg": 30}}
    with pytest.raises(InputError, match=r"^mine, field 'limits.max_parameter_step_deg': must be a number"):
        task_from_dict(bad, source="mine")
    with pytest.raises(InputError, match=r"^<dict>, field 'poses\[0\].position_m': must be plain data \(got a set\)"):
        task_from_dict({**PRESS, "poses": [{**PRESS["poses"][0], "position_m": {0.5}}]})  # type: ignore[dict-item]
