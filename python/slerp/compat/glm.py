"""GLM's quaternion ``mix``, ``slerp`` and ``lerp``, reproduced operation for operation.

For porting C++ code written with GLM (OpenGL Mathematics): the same choices, the same
thresholds, and float32 inputs computed in float32 arithmetic as GLM's ``quat`` does (float64
as ``dquat``). Quaternions here are (x, y, z, w) arrays — GLM *stores* ``quat`` as x, y, z, w
too, but its constructor is ``quat(w, x, y, z)``.

============ ============================ ===================== ============================
function     GLM                          which way round       near θ = 0 (``cos θ > 1−ε``)
============ ============================ ===================== ============================
``mix``      ``glm::mix(x, y, a)``        as given (long way    component-wise blend, not
                                          when ``x·y < 0``)     normalised
``slerp``    ``glm::slerp(x, y, a)``      shortest (negates     component-wise blend, not
                                          ``y``)                normalised
``lerp``     ``glm::lerp(x, y, a)``       as given              always linear, not normalised
============ ============================ ===================== ============================

Differences from :func:`slerp.slerp`, which is what new code should use: GLM computes the
angle as ``acos(x·y)``, which loses half the digits for small angles, switches to an
unnormalised linear blend below ``θ ≈ sqrt(2ε)`` (about 5e-4 rad in float32, 2e-8 in
float64), and divides by ``sin θ`` near θ = π; :func:`slerp.slerp` does none of these.

Differences from GLM: none in the arithmetic (measured bit-identical to PyGLM in the tests).
GLM asserts ``0 ≤ a ≤ 1`` in ``lerp`` in debug builds; here any ``a`` is computed. For
(nearly) antipodal inputs to ``mix``, ``x·y ≤ −1 + ε`` (the mirror image of GLM's own cutoff),
GLM divides by ``sin(acos(x·y)) ≈ 0`` and returns a meaningless quaternion, inf or NaN; here
``mix`` raises DegenerateError instead. (``slerp`` never meets this case: it negates ``y``.)
"""

from __future__ import annotations

from typing import Any, overload

import numpy as np

from slerp._array import Batch, as_real_array, check_core, kernels, result_dtype
from slerp._typing import Array32, Array64, ArrayLike, Real32

__all__ = ["lerp", "mix", "slerp"]


def _run(op: str, x: Any, y: Any, a: Any) -> np.ndarray:
    ax = as_real_array(x, "x")
    ay = as_real_array(y, "y")
    check_core(ax, "x", (4,), "quaternions in (x, y, z, w) order")
    check_core(ay, "y", (4,), "quaternions in (x, y, z, w) order")
    aa = as_real_array(a, "a")
    dt = result_dtype(x, y, a)
    b = Batch(dt, {"x": (ax, (4,)), "y": (ay, (4,)), "a": (aa, ())})
    out = b.empty((4,))
    b.call(kernels(dt).glm, op, out, b["x"], b["y"], b["a"])
    return np.asarray(b.shaped(out, (4,)))


@overload
def mix(x: Array32, y: Array32, a: Real32) -> Array32: ...
@overload
def mix(x: ArrayLike, y: ArrayLike, a: ArrayLike) -> Array64: ...
def mix(x: ArrayLike, y: ArrayLike, a: ArrayLike) -> Any:
    """GLM ``mix(x, y, a)``: ``(sin((1−a)θ) x + sin(aθ) y) / sin θ``, ``θ = acos(x·y)``.

    No sign flip (the long way when ``x·y < 0``); when ``x·y > 1 − ε`` the component-wise
    linear blend ``x (1−a) + y a`` instead. Endpoints: ``x`` and ``y`` up to the rounding of
    GLM's formula (not always bit-exact, as in GLM).

    Examples
    --------
    >>> import numpy as np
    >>> from slerp.compat import glm
    >>> glm.mix([0, 0, 0, 1.0], [0, 0, 1.0, 0], 0.5).round(6)
    array([0.      , 0.      , 0.707107, 0.707107])
    """
    return _run("mix", x, y, a)


@overload
def slerp(x: Array32, y: Array32, a: Real32) -> Array32: ...
@overload
def slerp(x: ArrayLike, y: ArrayLike, a: ArrayLike) -> Array64: ...
def slerp(x: ArrayLike, y: ArrayLike, a: ArrayLike) -> Any:
    """GLM ``slerp(x, y, a)``: as :func:`mix`, after negating ``y`` when ``x·y < 0``.

    Examples
    --------
    >>> import numpy as np
    >>> from slerp.compat import glm
    >>> glm.slerp([0, 0, 0, 1.0], [0, 0, 0, -1.0], 0.5)  # -y is x: the blend branch
    array([0., 0., 0., 1.])
    """
    return _run("slerp", x, y, a)


@overload
def lerp(x: Array32, y: Array32, a: Real32) -> Array32: ...
@overload
def lerp(x: ArrayLike, y: ArrayLike, a: ArrayLike) -> Array64: ...
def lerp(x: ArrayLike, y: ArrayLike, a: ArrayLike) -> Any:
    """GLM ``lerp(x, y, a)``: ``x (1 − a) + y a``, not normalised, no sign flip.

    Examples
    --------
    >>> from slerp.compat import glm
    >>> glm.lerp([0, 0, 0, 1.0], [0, 0, 1.0, 0], 0.5)
    array([0. , 0. , 0.5, 0.5])
    """
    return _run("lerp", x, y, a)
