"""Storage chosen per rotation channel for bytes (issue 27): the simplified channel's sparse
keys, or *dense* low-bit samples of the reference at every grid frame on one time accessor
that every dense channel shares (no key times of its own), as the Animation Compression
Library's variable bit rate stores its tracks.

For each LINEAR rotation channel of more than two keys whose reference has a key at every
grid frame, :func:`choose` weighs its sparse keys (their key times and values as the file
stores them — meshopt: the bytes of their ``EXT_meshopt_compression`` streams, encoded by
meshoptimizer's own codec; plain: 4 bytes a time and the output type's a value — plus
:data:`TIME_ACCESSOR_JSON` for its own time accessor) against its reference at every grid
frame at each bit depth the output can hold (meshopt: the quaternion filter at
:data:`MESHOPT_BITS`; plain: normalised ``int16`` / ``int8``, glTF's own rotation output
types — ``KHR_mesh_quantization`` does not extend animation samplers, so translations and
key times stay float32). Each channel cheaper dense starts at its fewest bits; the dense
channels alone (every other channel exact) are measured on the whole skeleton, the object-
space error the simplifier measures, and each dense channel on the chain of a joint over
:data:`DENSE_SHARE` × its tolerance takes more bits (past 16, sparse keys again) until none
is over. The shared grid (its time accessor and stream) is paid once: the dense choice is
taken only where its savings exceed it. The simplifier then keeps those channels at every
frame, measured as stored, and chooses the other keys around them (the rest of each
tolerance), and keeps the result only where :func:`estimate` finds fewer bytes
(:func:`slerp.keyframes.simplify_clips_to`); the bound is measured on the file read back, as
always, and an attempt over it halves the share.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from slerp import _core
from slerp.clip import Channel, Clip
from slerp.io import _gltf_meshopt
from slerp.io._gltf_write import encode_normalized
from slerp.options import CHANNEL_PATHS
from slerp.track import Track

__all__ = ["DENSE_SHARE", "MESHOPT_BITS", "TIME_ACCESSOR_JSON", "choose", "estimate"]

#: the quaternion filter's bit depths a dense meshopt channel may take
MESHOPT_BITS = (16, 14, 12, 10, 8)
#: the JSON bytes of a time accessor of a channel's own (``{"bufferView":…,"max":[…]}``)
TIME_ACCESSOR_JSON = 100
#: the share of a sparse channel's own largest angle error that dense samples may spend
DENSE_SHARE = 0.5
#: glTF's normalised signed types of the plain options and their bytes per component
PLAIN_TYPES = {"int16": (5122, 2), "int8": (5120, 1)}


def _unit(q: np.ndarray) -> np.ndarray:
    q = np.asarray(q, dtype=np.float64)
    out: np.ndarray = q / np.linalg.norm(q, axis=-1, keepdims=True)
    return out


def _meshopt(q: np.ndarray, bits: int) -> tuple[np.ndarray, int]:
    """(decoded unit quaternions, stream bytes) of ``q`` through the filter at ``bits``."""
    raw, dec = _gltf_meshopt.quaternion_stream(q, bits)
    n = len(_core.meshopt_encode(raw.tobytes(), 8, 0))
    return _unit(np.maximum(dec / 32767.0, -1.0)), n


def _plain(q: np.ndarray, kind: str) -> tuple[np.ndarray, int]:
    """(decoded unit quaternions, bytes) of ``q`` as glTF's normalised ``kind``."""
    ct, size = PLAIN_TYPES[kind]
    m = 32767.0 if ct == 5122 else 127.0
    c = encode_normalized(q, ct).astype(np.float64)
    return _unit(np.maximum(c / m, -1.0)), q.size * size


def _times_bytes(times: np.ndarray, meshopt: bool) -> int:
    t32 = np.ascontiguousarray(times, dtype="<f4")
    return len(_core.meshopt_encode(t32.tobytes(), 4, 0)) if meshopt else t32.nbytes


def _ancestors(parents: np.ndarray) -> list[list[int]]:
    """Each joint and its ancestors (the joints whose rotation moves its shell)."""
    out = []
    for j in range(len(parents)):
        chain = [j]
        while parents[chain[-1]] >= 0:
            chain.append(int(parents[chain[-1]]))
        out.append(chain)
    return out


def choose(
    reference: Clip,
    new: Clip,
    grid: np.ndarray,
    tolerances: np.ndarray,
    measure: Callable[[Clip], np.ndarray],
    *,
    compress: str | None,
    bits: int,
    quantize: str | None,
    share: float = DENSE_SHARE,
) -> dict[str, str]:
    """The rotation channels of ``new`` (``reference`` simplified, keys on ``grid``) that are
    cheaper as dense samples of ``reference`` at every grid frame, each with its storage
    (``"meshopt:BITS"``, ``"int16"``, ``"int8"``); none where their savings together do not
    pay for the shared grid.

    Each channel starts at its cheapest dense option that costs fewer bytes than its sparse
    keys; then the dense channels alone (every other channel exact) are measured on the whole
    skeleton (``measure``: a clip's errors per check time and joint against ``reference``),
    and every dense channel on the chain of a joint over ``share`` × its ``tolerances`` takes
    its next option (more bits; past the last, sparse keys), until none is over: the rest of
    each tolerance is left to the sparse channels, whose keys the simplifier then chooses
    around the dense ones.

    ``compress`` ``"meshopt"`` (the quaternion filter, sparse keys at ``bits``) or None
    (plain glTF: dense samples only where ``quantize`` is ``"int16"`` / ``"int8"``; float32
    samples never pay). Only channels whose reference has a key at every grid frame qualify.
    """
    grid = np.asarray(grid, dtype=np.float64)
    meshopt = compress == "meshopt"
    if len(grid) < 3 or not (meshopt or quantize in PLAIN_TYPES):
        return {}
    options: list[str] = (
        [f"meshopt:{b}" for b in sorted(MESHOPT_BITS)]
        if meshopt
        else (["int8", "int16"] if quantize == "int16" else ["int8"])
    )
    sk = reference.skeleton
    names = list(sk.names)
    ref = _unit(reference.sample(grid).rotations)
    found: dict[str, tuple[int, list[tuple[int, str, np.ndarray]]]] = {}
    grid_used = False
    for (joint, path), ch in new.channels.items():
        own = reference.channel(joint, path)
        if path != "rotation" or own is None or not _on(own.times, grid):
            continue
        if not isinstance(ch, Channel) or ch.interpolation not in (None, "slerp"):
            continue
        if _on(ch.times, grid):
            grid_used = True
            continue
        if len(ch.times) <= 2:
            continue
        j = names.index(joint)
        sparse = _rotation_bytes(np.asarray(ch.values), meshopt, bits, quantize)
        sparse += _times_bytes(np.asarray(ch.times), meshopt) + TIME_ACCESSOR_JSON
        cheaper = []
        for opt in options:
            if meshopt:
                dec, n = _meshopt(ref[:, j], int(opt.split(":")[1]))
            else:
                dec, n = _plain(ref[:, j], opt)
            if n < sparse:
                cheaper.append((n, opt, dec))
        if cheaper:
            found[joint] = (sparse, cheaper)
    level = dict.fromkeys(found, 0)
    chains = _ancestors(np.asarray(sk.parents))
    limit = share * np.asarray(tolerances, dtype=np.float64)

    def dense_only() -> Clip:
        parts: dict[str, dict[str | int, Channel | Track]] = {p: {} for p in CHANNEL_PATHS}
        for (joint, path), ch in reference.channels.items():
            k = level.get(joint, -1) if path == "rotation" else -1
            if 0 <= k < len(found[joint][1]):
                ch = Channel(grid, found[joint][1][k][2], "slerp")
            parts[path][joint] = ch
        return Clip(sk, parts["rotation"], parts["translation"], parts["scale"], name=new.name)

    for _ in range(len(options) + 1):
        dense = {jn for jn, k in level.items() if k < len(found[jn][1])}
        if not dense:
            break
        worst = measure(dense_only()).max(axis=0)
        over = [j for j in range(len(names)) if worst[j] > limit[j]]
        if not over:
            break
        for jn in {names[a] for j in over for a in chains[j]} & dense:
            level[jn] += 1
    else:
        return {}
    savings = {
        jn: (found[jn][0] - found[jn][1][k][0], found[jn][1][k][1])
        for jn, k in level.items()
        if k < len(found[jn][1])
    }
    total = sum(v for v, _ in savings.values())
    cost = 0 if grid_used else _times_bytes(grid, meshopt) + TIME_ACCESSOR_JSON
    if total <= cost:
        return {}
    return {jn: opt for jn, (_, opt) in savings.items()}


def _on(times: np.ndarray, grid: np.ndarray) -> bool:
    t = np.asarray(times, dtype=np.float64)
    return len(t) == len(grid) and bool(np.array_equal(t, grid))


def _rotation_bytes(q: np.ndarray, meshopt: bool, bits: int, quantize: str | None) -> int:
    if meshopt:
        return _meshopt(q, bits)[1]
    if quantize in PLAIN_TYPES:
        return _plain(q, str(quantize))[1]
    return q.size * 4


def estimate(
    clip: Clip,
    stores: dict[str, str],
    *,
    compress: str | None,
    bits: int,
    quantize: str | None,
) -> int:
    """The bytes the channels of ``clip`` take in the file (``stores``: the dense rotation
    channels' storage): each distinct key-time array once (the writer shares them) with its
    accessor's JSON, every output as stored."""
    meshopt = compress == "meshopt"
    seen: set[bytes] = set()
    total = 0
    for (joint, path), ch in clip.channels.items():
        t32 = np.ascontiguousarray(ch.times, dtype="<f4")
        if t32.tobytes() not in seen:
            seen.add(t32.tobytes())
            total += _times_bytes(t32, meshopt) + TIME_ACCESSOR_JSON
        vals = np.asarray(ch.rotations if isinstance(ch, Track) else ch.values)
        if path != "rotation":
            v32 = np.ascontiguousarray(vals, dtype="<f4")
            total += len(_core.meshopt_encode(v32.tobytes(), 12, 0)) if meshopt else v32.nbytes
        elif joint in stores and meshopt:
            total += _meshopt(vals, int(stores[joint].split(":")[1]))[1]
        elif joint in stores:
            total += _plain(vals, stores[joint])[1]
        else:
            total += _rotation_bytes(vals, meshopt, bits, quantize)
    return total
