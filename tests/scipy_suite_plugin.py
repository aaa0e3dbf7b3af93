"""pytest plugin: run scipy's installed ``scipy/spatial/transform/tests`` against
:mod:`slerp.scipy`.

Loaded with ``-p scipy_suite_plugin`` (``tests/`` on ``sys.path``) by
``tests/test_scipy_suite.py``, before scipy's test modules are imported: it puts
``slerp.scipy``'s ``Rotation``, ``Slerp``, ``RotationSpline`` and ``RigidTransform`` into
``scipy.spatial.transform`` (which is where the test modules import them from), copies each
method's entry of scipy's array-API capability table to the method of the same name (the
tests' ``make_xp_test_case(Rotation.as_quat, ...)`` decorators look them up), and skips the
tests listed in :data:`SKIPS`, each with its reason. Nothing else is changed: the tests run as
scipy ships them, against the numpy backend.
"""

from __future__ import annotations

from typing import Any

import pytest

#: Tests that check scipy's internals rather than the classes' behaviour, with the reason.
SKIPS: dict[str, str] = {
    "test_rotation.py::test_cython_backend_selection": (
        "asserts which of scipy's private backend modules (_rotation_cy / _rotation_xp) a "
        "Rotation uses"
    ),
    "test_rotation_spline.py::test_angular_rate_to_rotvec_conversions": (
        "tests scipy's private helpers of its spline construction "
        "(_angular_rate_to_rotvec_dot_matrix, _rotvec_dot_to_angular_rate_matrix), not the class"
    ),
    "test_rotation_spline.py::test_angular_rate_nonlinear_term": (
        "tests scipy's private helper _angular_acceleration_nonlinear_term, not the class"
    ),
    "test_rotation_spline.py::test_create_block_3_diagonal_matrix": (
        "tests scipy's private banded-matrix helper _create_block_3_diagonal_matrix"
    ),
    "test_rigid_transform.py::test_normalize_dual_quaternion": (
        "tests scipy's private function _rigid_transform.normalize_dual_quaternion (imported "
        "from scipy's module, not a method of the class)"
    ),
}


def _classes() -> list[tuple[Any, Any]]:
    import scipy.spatial.transform as st

    import slerp.scipy as ss

    return [
        (st.Rotation, ss.Rotation),
        (st.Slerp, ss.Slerp),
        (st.RotationSpline, ss.RotationSpline),
        (st.RigidTransform, ss.RigidTransform),
    ]


def pytest_configure(config: pytest.Config) -> None:
    import scipy.spatial.transform as st
    from scipy._lib._array_api import xp_capabilities_table as table

    for theirs, ours in _classes():
        for name in dir(theirs):
            if not hasattr(ours, name):
                continue
            try:
                cap = table.get(getattr(theirs, name))
            except TypeError:  # an unhashable attribute: not a function
                continue
            if cap is not None:
                table[getattr(ours, name)] = cap
        setattr(st, theirs.__name__, ours)


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    for item in items:
        key = f"{item.path.name}::{getattr(item, 'originalname', item.name)}"
        reason = SKIPS.get(key)
        if reason is not None:
            item.add_marker(pytest.mark.skip(reason=f"slerp.scipy: {reason}"))
