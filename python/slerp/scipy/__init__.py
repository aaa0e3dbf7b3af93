"""A drop-in for ``scipy.spatial.transform`` on slerp's core: ``Rotation``, ``Slerp``,
``RotationSpline`` and ``RigidTransform`` with scipy 1.17's constructors, methods, operators,
indexing, errors and messages, judged by scipy's own test suite (``tests/test_scipy_suite.py``
runs it against these classes).

Replace ``from scipy.spatial.transform import Rotation`` by ``from slerp.scipy import
Rotation``; the rest of the code runs unchanged. scipy itself is not imported by this package
(numpy is slerp's only runtime dependency), except by :func:`to_scipy`, which converts to
scipy's own objects; :func:`from_scipy` converts back.

Quaternions are (x, y, z, w) unless ``scalar_first=True`` (scipy's convention, and slerp's);
dual quaternions (``RigidTransform.as_dual_quat``) are the real part then the dual part,
each (x, y, z, w).

>>> import numpy as np
>>> from slerp.scipy import Rotation, RigidTransform
>>> r = Rotation.from_euler("xyz", [90, 0, 0], degrees=True)
>>> r.as_quat().round(6)
array([0.707107, 0.      , 0.      , 0.707107])
>>> tf = RigidTransform.from_components([0, 0, 1.0], r)
>>> tf.apply([0, 1.0, 0]).round(12) + 0.0
array([0., 0., 2.])
"""

from __future__ import annotations

from typing import Any

import numpy as np

from slerp.scipy._interp import RotationSpline, Slerp
from slerp.scipy._rigid import RigidTransform
from slerp.scipy._rotation import Rotation

__all__ = ["RigidTransform", "Rotation", "RotationSpline", "Slerp", "from_scipy", "to_scipy"]


def to_scipy(obj: Rotation | RigidTransform) -> Any:
    """scipy's own ``Rotation`` or ``RigidTransform`` holding the same rotations / transforms
    (same quaternions, signs included; same matrices). Imports scipy.

    Examples
    --------
    >>> from slerp.scipy import Rotation, to_scipy
    >>> type(to_scipy(Rotation.identity(2))).__module__
    'scipy.spatial.transform._rotation'
    """
    from scipy.spatial import transform as st

    if isinstance(obj, Rotation):
        return st.Rotation(obj.as_quat(), normalize=False)
    if isinstance(obj, RigidTransform):
        return st.RigidTransform(obj.as_matrix(), normalize=False)
    raise TypeError(
        f"to_scipy takes a slerp.scipy Rotation or RigidTransform, got {type(obj).__name__}"
    )


def from_scipy(obj: Any) -> Rotation | RigidTransform:
    """The ``slerp.scipy`` twin of a scipy ``Rotation`` or ``RigidTransform`` (same
    quaternions, signs included; same matrices). scipy is not imported: the object is
    recognised by its class.

    Examples
    --------
    >>> from scipy.spatial.transform import Rotation as SR
    >>> from slerp.scipy import from_scipy
    >>> from_scipy(SR.from_rotvec([0, 0, 1.0])).as_rotvec()
    array([0., 0., 1.])
    """
    t = type(obj)
    mod = t.__module__
    if mod.startswith("scipy.spatial.transform"):
        if t.__name__ == "Rotation":
            return Rotation(np.asarray(obj.as_quat(), dtype=np.float64), normalize=False)
        if t.__name__ == "RigidTransform":
            return RigidTransform(np.asarray(obj.as_matrix(), dtype=np.float64), normalize=False)
    raise TypeError(
        "from_scipy takes a scipy.spatial.transform Rotation or RigidTransform, got "
        f"{t.__module__}.{t.__name__}"
    )
