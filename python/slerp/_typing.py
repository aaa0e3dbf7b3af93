"""Type aliases of the public signatures (for type checkers; nothing here runs).

Every function keeps float32 as float32 when all of its array arguments are float32 and gives
float64 otherwise: each is declared with an overload for float32 arrays first and one for any
other array_like, so ``mypy`` and pyright know the result's dtype.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["Array32", "Array64", "ArrayLike", "Real32", "Scalar32", "Scalar64"]

#: A float32 array (what a function returns for float32 inputs).
Array32 = NDArray[np.float32]
#: A float64 array (what a function returns for every other input).
Array64 = NDArray[np.float64]
#: A float32 argument that does not decide the dtype (Python numbers do not count).
Real32 = float | Array32
#: The result of a reduction to shape ``(...)``: a numpy scalar for one item, else an array.
Scalar64 = np.float64 | Array64
Scalar32 = np.float32 | Array32
