"""Type stubs of ``slerp._core``, the compiled PyO3 binding of the Rust core (private).

The kernels come twice, in the submodules :mod:`slerp._core.f64` and :mod:`slerp._core.f32`
(one per dtype, the same functions); :mod:`slerp._core.small` holds the small-call fast path.
Every kernel takes C-contiguous arrays of its dtype that the Python layer has checked,
broadcast and flattened, writes ``out`` and returns None; bad values raise the exceptions
below (``slerp.errors`` re-exports them).
"""

from typing import Final, Literal, final

import numpy as np
from numpy.typing import NDArray

from slerp.options import Extrapolate, Method, Placement

from . import f32 as f32
from . import f64 as f64
from . import small as small

__all__ = [
    "Clip",
    "DegenerateError",
    "InvalidArgumentError",
    "NonFiniteError",
    "NotUnitError",
    "RigidTrack",
    "RotChannel",
    "Skeleton",
    "SlerpError",
    "TimesError",
    "Track",
    "UNIT_TOL_F32",
    "OPTION_NAMES",
    "UNIT_TOL_F64",
    "VecChannel",
    "__version__",
    "allocate_frames",
    "blend",
    "f32",
    "f64",
    "forward_kinematics",
    "get_threads",
    "local_speed",
    "meshopt_decode",
    "meshopt_encode",
    "meshopt_encode_quaternions",
    "meshopt_vertex_version",
    "order_joints",
    "parse_vector_interpolation",
    "rotation_channel",
    "set_threads",
    "simd_env_error",
    "simd_level",
    "small",
    "vector_channel",
    "quantize_rotations",
    "reduce_angles",
    "reduce_clip",
    "shell_errors",
]

__version__: Final[str]
#: The names each option's core parser accepts (checked against slerp.options by a test).
OPTION_NAMES: Final[dict[str, tuple[str, ...]]]
UNIT_TOL_F64: Final[float]
UNIT_TOL_F32: Final[float]

class SlerpError(ValueError):
    """Base class of every error slerp raises for bad input (a ValueError)."""

class NonFiniteError(SlerpError):
    """An input holds NaN or infinity."""

class NotUnitError(SlerpError):
    """A quaternion (or vector) that must be unit is not, within the documented tolerance."""

class DegenerateError(SlerpError):
    """The input has no unique answer."""

class InvalidArgumentError(SlerpError):
    """An option is not one of the valid values, or an array has the wrong shape."""

class TimesError(SlerpError):
    """Key times are not strictly increasing, or a query time lies outside a track."""

def set_threads(n: int | None = None) -> None:
    """Limit the threads the batch kernels use (None: every core)."""

def get_threads() -> int:
    """Threads the batch kernels use."""

def simd_level() -> str:
    """The SIMD code path the kernels take ("avx512", "avx2", "sse2", ...)."""

def simd_env_error() -> str | None:
    """Why SLERP_SIMD could not be honoured, or None."""

def allocate_frames(keys: NDArray[np.float64], total: int) -> list[int]:
    """Frame counts per key interval (``keys`` (K, 4)), summing to ``total``."""

def local_speed(out: NDArray[np.float64], q: NDArray[np.float64], len: int) -> None:
    """V(q_i) along series of ``len`` samples (``q`` (n, 4), ``out`` (n,))."""

@final
class Track:
    """A frozen core track (float64): keys, method data and extrapolation, built once.

    ``euler`` (K, 3) holds the key angles (radians, in ``seq``) of a ``"lin_euler"`` track
    when they are given rather than derived from the keys.
    """

    def __new__(
        cls,
        times: NDArray[np.float64],
        keys: NDArray[np.float64],
        method: Method,
        extrapolate: Extrapolate,
        placement: Placement | None = None,
        seq: str | None = None,
        euler: NDArray[np.float64] | None = None,
        in_tangents: NDArray[np.float64] | None = None,
        out_tangents: NDArray[np.float64] | None = None,
        tension: NDArray[np.float64] | None = None,
        continuity: NDArray[np.float64] | None = None,
        bias: NDArray[np.float64] | None = None,
    ) -> Track: ...
    def eval(self, out: NDArray[np.float64], t: NDArray[np.float64]) -> None:
        """Rotations (n, 4) at the times ``t`` (n,)."""

    def angular(
        self,
        omega: NDArray[np.float64],
        alpha: NDArray[np.float64] | None,
        t: NDArray[np.float64],
    ) -> None:
        """Angular velocity (n, 3) and, when ``alpha`` is given, acceleration at ``t``."""

    @property
    def times(self) -> NDArray[np.float64]:
        """The key times (K,)."""

    @property
    def keys(self) -> NDArray[np.float64]:
        """The keys (K, 4): sign-aligned, except for ``"cubicspline"`` (as given)."""

    @property
    def controls_a(self) -> NDArray[np.float64]:
        """The outgoing control point of each key (squad's s⁺_i, Bézier's a_i), (K, 4)."""

    @property
    def controls_b(self) -> NDArray[np.float64]:
        """The incoming control point of each key (squad's s⁻_i, Bézier's b_i), (K, 4)."""

# --- rigid motions (crates/slerp-python/src/rigid.rs) -----------------------------------------

@final
class RigidTrack:
    """A frozen core rigid track (float64): keys (K, 8), real part then dual part, each x y z w;
    method "sclerp" or "bezier"; extrapolation "error", "clamp" or "extend"."""

    def __new__(
        cls,
        times: NDArray[np.float64],
        keys: NDArray[np.float64],
        method: Literal["sclerp", "bezier"],
        extrapolate: Extrapolate,
    ) -> RigidTrack: ...
    @property
    def keys(self) -> NDArray[np.float64]:
        """The keys as the track holds them (sign-aligned, normalised): a new (K, 8) array."""

    def eval(self, out: NDArray[np.float64], t: NDArray[np.float64]) -> None:
        """Evaluate at the query times `t` into `out` (n, 8)."""

# --- skeletons and clips (crates/slerp-python/src/skeleton.rs) -------------------------------

@final
class Skeleton:
    """A frozen core skeleton: joint names, parents (parents first) and rest transforms."""

    def __new__(
        cls,
        names: list[str],
        parents: NDArray[np.int64],
        translations: NDArray[np.float64] | None = None,
        rotations: NDArray[np.float64] | None = None,
        scales: NDArray[np.float64] | None = None,
    ) -> Skeleton: ...
    def __len__(self) -> int: ...

@final
class RotChannel:
    """A rotation channel of a clip (a core track, or a constant for one key)."""

@final
class VecChannel:
    """A translation or scale channel of a clip."""

@final
class Clip:
    """A frozen core clip: a skeleton and per joint an optional channel of each path."""

    def __new__(
        cls,
        skeleton: Skeleton,
        name: str,
        rotations: list[RotChannel | None],
        translations: list[VecChannel | None],
        scales: list[VecChannel | None],
    ) -> Clip: ...
    @property
    def start(self) -> float: ...
    @property
    def end(self) -> float: ...
    def sample_one(
        self, t: float
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """One pose at time `t` with each channel's own method, clamped (the playback path:
        channel cursors kept between calls). Returns (rotations (J, 4), translations (J, 3),
        scales (J, 3)), bit for bit what `sample` gives."""
    def sample_one_into(
        self, t: float, rotations: object, translations: object, scales: object
    ) -> None:
        """`sample_one(t)` written into the caller's arrays (a reused `Pose`: playback without an
        allocation per frame, the checks included): rotations (J, 4), translations (J, 3),
        scales (J, 3), each an exact float64 numpy array, C-contiguous, writeable, not
        overlapping the others; else the error `_out_arrays` of clip.py raises for it."""
    def sample(
        self,
        t: float | NDArray[np.float64],
        method: str | None = None,
        extrapolate: str = "clamp",
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """Sample all joints at `t` (a Python float: shapes (J, ·); a 1-D float64 array of M
        times: (M, J, ·)). Returns (rotations, translations, scales)."""

def order_joints(names: list[str], parents: list[int]) -> list[int]:
    """Stable parents-first order of joints given in any order."""

def rotation_channel(
    times: NDArray[np.float64],
    keys: NDArray[np.float64],
    method: str,
    placement: str | None = None,
    seq: str | None = None,
    in_tangents: NDArray[np.float64] | None = None,
    out_tangents: NDArray[np.float64] | None = None,
) -> RotChannel:
    """A rotation channel: `times` (K,), `keys` (K, 4); K = 1 gives a constant channel."""

def vector_channel(
    times: NDArray[np.float64],
    values: NDArray[np.float64],
    interpolation: str,
    in_tangents: NDArray[np.float64] | None = None,
    out_tangents: NDArray[np.float64] | None = None,
) -> VecChannel:
    """A translation or scale channel."""

def parse_vector_interpolation(name: str) -> None:
    """Check that `names` are the option names the core parses (the options test)."""

def forward_kinematics(
    skeleton: Skeleton,
    rotations: NDArray[np.float64],
    translations: NDArray[np.float64],
    scales: NDArray[np.float64],
    matrices: bool = False,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64] | None]:
    """Forward kinematics of (N, ·) poses: (world_rotations (N, 4), world_positions (N, 3),
    matrices (N, 16) or None)."""

_Pose = tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]

def blend(
    a: _Pose, b: _Pose, weight: NDArray[np.float64], mask: NDArray[np.bool_] | None = None
) -> _Pose:
    """Blend two (N, ·) poses with N or 1 weights and an optional N- or 1-flag mask."""

# --- simplification: object space and angle (crates/slerp-python/src/reduce.rs) -------------

def shell_errors(
    names: list[str],
    parents: NDArray[np.int64],
    reference: _Pose,
    candidate: _Pose,
    shell: float,
) -> NDArray[np.float64]:
    """Per joint-sample (N,), the largest object-space distance between the reference's and
    the candidate's vertices (joint + 3 shell vertices)."""

def reduce_clip(
    names: list[str],
    parents: NDArray[np.int64],
    times: NDArray[np.float64],
    reference: _Pose,
    roles: NDArray[np.int64],
    tolerances: NDArray[np.float64],
    shell: float,
    refit: bool,
    quantize: str | None,
    start: float,
    max_rounds: int = 24,
    levers: bool = True,
    full_rounds: int = 3,
    cubic: bool = False,
    prune: bool = True,
    kept: list[str | None] | None = None,
) -> tuple[
    list[
        tuple[
            int,
            int,
            NDArray[np.int64],
            NDArray[np.float64],
            tuple[NDArray[np.float64], NDArray[np.float64]] | None,
        ]
    ],
    NDArray[np.float64],
    int,
]:
    """Reduce the channels with role 2 on the grid ``times``: (channels, errors, rounds); a
    channel's last item is None (linear) or its (in, out) CUBICSPLINE tangents."""

def quantize_rotations(rotations: NDArray[np.float64], quantize: str) -> NDArray[np.float64]:
    """Rotations (N, 4) as a glTF file stores them with ``quantize``, decoded."""

def reduce_angles(
    times: NDArray[np.float64],
    rotations: NDArray[np.float64],
    tolerance: float,
    method: str,
    held: bool = False,
    passes: int = 64,
) -> tuple[NDArray[np.int64], NDArray[np.float64], int]:
    """The angle-mode reduction of one rotation track: (kept frame indices, the error at
    every frame in radians, rounds)."""

# meshoptimizer's codecs (crates/slerp-python/src/meshopt.rs)
def meshopt_decode(data: bytes, count: int, stride: int, mode: str, filter: str) -> bytes: ...
def meshopt_encode(data: bytes, stride: int, version: int) -> bytes: ...
def meshopt_encode_quaternions(q: NDArray[np.float64], bits: int) -> bytes: ...
def meshopt_vertex_version(data: bytes) -> int | None: ...
