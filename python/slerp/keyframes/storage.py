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
always, and an attempt over it halves the share. Where the simplifier cannot hold the bound
around the dense channels, :func:`densify` halves the share (more bits) and retries; where
it gives up, or the estimate finds no saving, the clip's :class:`StorageChoice` says so (the
CLI prints it): never a silent fallback.

The sparse keys' storage is per channel too (:func:`choose_bits`, ACL's variable bit rate):
each LINEAR / STEP rotation channel at the fewest bits (meshopt 8–16, plain int8 / int16)
whose rounding alone, with every other channel's, keeps each joint within
:data:`BITS_SHARE` of its tolerance. A meshopt file's translation keys are rounded to
multiples of ``2^e`` (:func:`translation_grid`, :func:`round_translations`), within
:data:`TRANSLATION_SHARE` of each tolerance, taken from it first, which the exponential
filter then holds exactly in small integers.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from slerp import _core
from slerp.clip import Channel, Clip
from slerp.io import _gltf_meshopt
from slerp.io._gltf_write import encode_normalized
from slerp.options import CHANNEL_PATHS
from slerp.skeleton import forward_kinematics
from slerp.track import Track

__all__ = [
    "DENSE_SHARE",
    "DENSE_TRIES",
    "MESHOPT_BITS",
    "TIME_ACCESSOR_JSON",
    "StorageChoice",
    "BITS_SHARE",
    "choose",
    "SPARSE_MIN_BITS",
    "TRANSLATION_SHARE",
    "choose_bits",
    "round_translations",
    "translation_grid",
    "densify",
    "estimate",
]

#: the quaternion filter's bit depths a dense meshopt channel may take
MESHOPT_BITS = (16, 14, 12, 10, 8)
#: the JSON bytes of a time accessor of a channel's own (``{"bufferView":…,"max":[…]}``)
TIME_ACCESSOR_JSON = 100
#: the share of a sparse channel's own largest angle error that dense samples may spend
DENSE_SHARE = 0.5
#: the share of each joint's tolerance that the quaternion filter's rounding of every
#: rotation channel alone may spend, where :func:`choose_bits` picks the filter's bits
BITS_SHARE = 1 / 3
#: the fewest quaternion-filter bits :func:`choose_bits` gives sparse keys (dense samples may
#: take :data:`MESHOPT_BITS`' fewest): at 8 bits the rounding's steps (about 0.5°) leave the
#: refit between sparse keys too coarse a grid (01_01 at 2 cm: 4,514 keys at 8/10 bits
#: against 3,216 at 10, 37,228 against 31,248 bytes)
SPARSE_MIN_BITS = 10
#: the share of each joint's tolerance that rounding the translation keys to the grid of
#: meshopt's exponential filter may spend (:func:`translation_grid`)
TRANSLATION_SHARE = 1 / 16
#: how many times :func:`densify` halves the share (more bits for the dense channels) when
#: the simplifier cannot hold the bound around them, before it keeps sparse keys
DENSE_TRIES = 4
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
    sparse: dict[str, str] | None = None,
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
        cost = _stored_bytes(
            np.asarray(ch.values), (sparse or {}).get(joint), meshopt, bits, quantize
        )
        cost += _times_bytes(np.asarray(ch.times), meshopt) + TIME_ACCESSOR_JSON
        cheaper = []
        for opt in options:
            if meshopt:
                dec, n = _meshopt(ref[:, j], int(opt.split(":")[1]))
            else:
                dec, n = _plain(ref[:, j], opt)
            if n < cost:
                cheaper.append((n, opt, dec))
        if cheaper:
            found[joint] = (cost, cheaper)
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


def _stored_bytes(
    q: np.ndarray, own: str | None, meshopt: bool, bits: int, quantize: str | None
) -> int:
    """Bytes of rotations ``q`` at the channel's own storage ``own`` if any."""
    if own is not None and own.startswith("meshopt:"):
        return _meshopt(q, int(own.split(":")[1]))[1]
    if own is not None:
        return _plain(q, own)[1]
    return _rotation_bytes(q, meshopt, bits, quantize)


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
    sparse: dict[str, str] | None = None,
) -> int:
    """The bytes the channels of ``clip`` take in the file (``stores``: the dense rotation
    channels' storage; ``sparse``: the other channels' own, :func:`choose_bits`): each
    distinct key-time array once (the writer shares them) with its accessor's JSON, every
    output as stored."""
    stores = {**(sparse or {}), **stores}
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


@dataclass
class StorageChoice:
    """What :func:`densify` chose for one clip's rotation channels, as the clip's result and
    the CLI report it: ``dense`` joint → storage (``"meshopt:BITS"``, ``"int16"``,
    ``"int8"``) of the channels written as dense samples (empty: all sparse), ``tries`` the
    simplifier's reruns around them, ``sparse_bytes`` / ``dense_bytes`` the channels' bytes
    as :func:`estimate` counts them with sparse keys only and with the dense channels (None
    where not run), and ``abandoned`` why dense storage is not used where it was considered
    (None where it is used, or where no channel is cheaper dense: ``candidates`` 0)."""

    dense: dict[str, str] = field(default_factory=dict)
    candidates: int = 0
    tries: int = 0
    share: float = DENSE_SHARE
    sparse_bytes: int | None = None
    dense_bytes: int | None = None
    abandoned: str | None = None

    def bits(self) -> dict[str, int]:
        """How many dense channels at each storage (``{"meshopt:12": 5, …}``)."""
        out: dict[str, int] = {}
        for q in self.dense.values():
            out[q] = out.get(q, 0) + 1
        return dict(sorted(out.items()))

    def describe(self) -> str:
        """One line for the CLI: ``"dense 12 of 28 rotation channels (meshopt:12 ×5, …)"``."""
        if self.dense:
            parts = ", ".join(f"{q} ×{n}" for q, n in self.bits().items())
            return (
                f"{len(self.dense)} rotation channels dense ({parts}), "
                f"{self.dense_bytes} B against {self.sparse_bytes} B sparse"
            )
        if self.abandoned:
            return f"dense storage abandoned: {self.abandoned}"
        return "no rotation channel cheaper dense"

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready (the CLI's ``--json``)."""
        return {
            "dense_channels": dict(self.dense),
            "dense_bits": self.bits(),
            "candidates": self.candidates,
            "tries": self.tries,
            "sparse_bytes": self.sparse_bytes,
            "dense_bytes": self.dense_bytes,
            "abandoned": self.abandoned,
        }


def densify(
    reference: Clip,
    new: Clip,
    grid: np.ndarray,
    tolerances: np.ndarray,
    measure: Callable[[Clip], np.ndarray],
    rerun: Callable[[dict[str, str]], tuple[Clip, Any]],
    *,
    share: float = DENSE_SHARE,
    tries: int = DENSE_TRIES,
    **store: Any,
) -> tuple[Clip | None, Any, StorageChoice]:
    """The simplification of ``reference`` rerun (``rerun(dense)``: the simplifier with
    those channels kept dense) with the channels :func:`choose` finds cheaper dense, where
    the file's channels then cost fewer bytes (:func:`estimate`): ``(clip, its result,
    choice)``; ``(None, None, choice)`` where sparse keys stay (``choice.abandoned`` says why).

    Where the simplifier cannot hold a joint's bound around the dense channels (their
    rounding leaves too little of a tolerance: ``rerun`` raises
    :class:`~slerp.errors.InvalidArgumentError`), the share they may spend is halved, so that
    :func:`choose` gives the channels over it more bits (past 16: sparse again), and the rerun
    is tried again, ``tries`` times in all, as the simplifier tightens its own tolerances.
    """
    from slerp.errors import InvalidArgumentError

    choice = StorageChoice(share=share)
    last = ""
    for k in range(tries):
        choice.share = share / 2**k
        want = choose(reference, new, grid, tolerances, measure, share=choice.share, **store)
        if not want:
            if k == 0:
                return None, None, choice
            choice.abandoned = (
                f"after {k} reruns that could not hold the bound ({last}), no channel stays "
                f"cheaper dense within {choice.share:g} of its tolerance"
            )
            return None, None, choice
        choice.candidates = max(choice.candidates, len(want))
        choice.tries = k + 1
        try:
            new2, res2 = rerun(want)
        except InvalidArgumentError as e:  # the dense channels' rounding leaves too little
            last = str(e)
            continue
        choice.sparse_bytes = estimate(new, {}, **store)
        choice.dense_bytes = estimate(new2, want, **store)
        if choice.dense_bytes < choice.sparse_bytes:
            choice.dense = dict(want)
            return new2, res2, choice
        choice.abandoned = (
            f"{len(want)} channels dense would take {choice.dense_bytes} B, sparse keys "
            f"{choice.sparse_bytes} B (the other channels' keys around them cost more)"
        )
        return None, None, choice
    choice.abandoned = (
        f"the simplifier could not hold the bound around the dense channels in {tries} "
        f"tries (share halved to {choice.share:g}): {last}"
    )
    return None, None, choice


def choose_bits(
    reference: Clip,
    tolerances: np.ndarray,
    times: np.ndarray,
    *,
    shell: float,
    compress: str | None = "meshopt",
    quantize: str | None = None,
    share: float = BITS_SHARE,
) -> dict[str, str]:
    """Each rotation channel's storage for its sparse keys (``slerp simplify`` without
    ``--compress-bits``): joint → ``"meshopt:BITS"`` (``compress="meshopt"``: the
    quaternion filter at :data:`MESHOPT_BITS` from :data:`SPARSE_MIN_BITS`) or ``"int8"`` /
    ``"int16"`` (plain, ``quantize="int16"``: glTF's normalised types), as ACL gives each
    track its own bit rate. The rotations of ``reference``'s channels rounded at ``times``
    (its frames), nothing else changed, are measured on the whole skeleton (the
    simplifier's object-space measure: joints and their ``shell`` vertices): first the
    fewest depth for every channel alike that keeps each joint within ``share`` × its
    ``tolerances``; then every channel one depth fewer, and on the chain of each joint over,
    the channel of the largest contribution (its lever to the joint × its depth's step)
    takes its depth back, until none is over. The simplifier chooses each channel's keys at
    its depth with the rest of each tolerance, and measures the rounding as stored. Each 2
    bits fewer about quadruple the rounding's error (01_01, every channel alike: 0.03 cm at
    14 bits, 0.11 at 12, 0.42 at 10); a third of the tolerance gave the fewest bytes at 0.1,
    0.5 and 1 cm (bench/MESHOPT.md), one share for every clip and tolerance. The reference
    is posed once; each round is one rounding and one measure. Empty where the storage has
    one depth (float32).
    """
    if compress == "meshopt":
        options = [f"meshopt:{b}" for b in sorted(MESHOPT_BITS) if b >= SPARSE_MIN_BITS]
    elif quantize == "int16":
        options = ["int8", "int16"]
    else:
        return {}
    limit = share * np.asarray(tolerances, dtype=np.float64)
    sk = reference.skeleton
    nj = len(sk)
    t = np.ascontiguousarray(np.asarray(times, dtype=np.float64).reshape(-1))
    moving = np.zeros(nj, dtype=bool)
    for (joint, path), ch in reference.channels.items():
        interp = ch.method if isinstance(ch, Track) else ch.interpolation
        if path == "rotation" and interp in (None, "slerp", "step") and len(ch.times) > 1:
            moving[sk.index(joint)] = True
    if not len(t) or not moving.any():
        return {}
    p = reference.sample(t)
    rot = np.ascontiguousarray(p.rotations, dtype=np.float64).reshape(len(t), nj, 4)
    pose = (
        np.ascontiguousarray(rot.reshape(-1, 4)),
        np.ascontiguousarray(p.translations, dtype=np.float64).reshape(-1, 3),
        np.ascontiguousarray(p.scales, dtype=np.float64).reshape(-1, 3),
    )
    names, parents = list(sk.names), np.ascontiguousarray(sk.parents, dtype=np.int64)
    chains = _ancestors(np.asarray(sk.parents))
    top = len(options) - 1

    def worst(level: np.ndarray) -> np.ndarray:
        cand = rot.copy()
        for k, opt in enumerate(options):
            sel = moving & (level == k)
            if sel.any():
                flat = np.ascontiguousarray(cand[:, sel].reshape(-1, 4))
                q = _core.quantize_rotations(flat, opt)
                cand[:, sel] = q.reshape(len(t), -1, 4)
        err = _core.shell_errors(
            names, parents, pose, (cand.reshape(-1, 4), pose[1], pose[2]), float(shell)
        )
        out: np.ndarray = np.asarray(err).reshape(len(t), nj).max(axis=0)
        return out

    # one depth for every channel first: the fewest that holds
    uniform = top
    for k in range(top):
        if bool((worst(np.where(moving, k, top)) <= limit).all()):
            uniform = k
            break
    if uniform == 0:
        return {names[j]: options[0] for j in range(nj) if moving[j]}
    # then each channel one depth fewer, and the largest contributor on the chain of each
    # joint over takes its depth back (lever × the depth's step), until none is over
    _, pos = forward_kinematics(sk, reference.sample(t[:1]))
    p0 = np.asarray(pos, dtype=np.float64).reshape(nj, 3)
    step = np.array(
        [2.0 ** -int(o.split(":")[1]) if ":" in o else 2.0 ** -int(o[3:]) for o in options]
    )
    level = np.where(moving, uniform - 1, top)
    for _ in range(nj + 1):
        over = np.flatnonzero(worst(level) > limit)
        bump = set()
        for j in over:
            cands = [a for a in chains[j] if moving[a] and level[a] < uniform]
            if cands:
                lever = [(np.linalg.norm(p0[j] - p0[a]) + shell) * step[level[a]] for a in cands]
                bump.add(cands[int(np.argmax(lever))])
        if not bump:
            break
        for a in bump:
            level[a] += 1
    return {names[j]: options[int(level[j])] for j in range(nj) if moving[j]}


def _rounded_paths(clip: Clip) -> list[int]:
    """The joints whose translation channel :func:`round_translations` rounds (LINEAR /
    STEP: CUBICSPLINE ones keep their values and tangents)."""
    out = []
    for j, name in enumerate(clip.skeleton.names):
        ch = clip.channel(name, "translation")
        if isinstance(ch, Channel) and ch.interpolation != "cubicspline":
            out.append(j)
    return out


def translation_grid(
    clip: Clip, tolerances: np.ndarray, *, share: float = TRANSLATION_SHARE
) -> tuple[int | None, np.ndarray]:
    """``(e, allowance)``: the grid ``2^e`` (metres, or the clip's unit) that
    :func:`round_translations` rounds a meshopt file's translation keys to — the
    exponential filter then holds them in small integers, which its byte deltas pack — and
    what the rounding may cost each joint (``allowance``: ``√3 · 2^(e-1)`` for every rounded
    channel on its chain, at most ``share`` × its ``tolerances``), which the simplifier
    takes from the joint's tolerance first; ``(None, zeros)`` where no channel is rounded.
    """
    tol = np.asarray(tolerances, dtype=np.float64)
    moving = set(_rounded_paths(clip))
    count = np.array(
        [sum(a in moving for a in chain) for chain in _ancestors(np.asarray(clip.skeleton.parents))]
    )
    if not moving or not (count > 0).any():
        return None, np.zeros(len(tol))
    per = share * tol[count > 0] / count[count > 0]
    if not (per > 0).all():
        return None, np.zeros(len(tol))
    e = int(np.floor(np.log2(2.0 * float(per.min()) / np.sqrt(3.0))))
    return e, count * np.sqrt(3.0) * 2.0 ** (e - 1)


def round_translations(clip: Clip, e: int | None) -> Clip:
    """``clip`` with its LINEAR / STEP translation keys rounded to multiples of ``2^e``
    (each component within ``2^(e-1)``; :func:`translation_grid`); as it is for None."""
    if e is None:
        return clip
    parts: dict[str, dict[str | int, Channel | Track]] = {p: {} for p in CHANNEL_PATHS}
    q = 2.0**e
    rounded = set(_rounded_paths(clip))
    names = list(clip.skeleton.names)
    for (joint, path), ch in clip.channels.items():
        if path == "translation" and names.index(joint) in rounded and isinstance(ch, Channel):
            vals = np.round(np.asarray(ch.values, dtype=np.float64) / q) * q
            ch = Channel(ch.times, vals, ch.interpolation)
        parts[path][joint] = ch
    return Clip(
        clip.skeleton, parts["rotation"], parts["translation"], parts["scale"], name=clip.name
    )
