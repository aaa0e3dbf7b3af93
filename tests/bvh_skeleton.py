"""A small, independent BVH parser for the skeleton tests and benchmarks: the hierarchy
(joints and End Sites, named ``<parent>_end``), offsets, channel orders and the motion table,
and a :class:`slerp.Clip` built from them.

Deliberately separate from ``slerp.io``'s reader, so that the tests check the model against
data read by other code.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np


@dataclass
class Bvh:
    names: list[str] = field(default_factory=list)
    parents: list[int] = field(default_factory=list)
    offsets: list[list[float]] = field(default_factory=list)
    channels: list[list[str]] = field(default_factory=list)
    frame_time: float = 0.0
    motion: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))

    def columns(self, j: int) -> list[int]:
        """Column indices of joint j's channels in the motion table."""
        start = sum(len(c) for c in self.channels[:j])
        return list(range(start, start + len(self.channels[j])))


def parse(path: str | Path) -> Bvh:
    toks = Path(path).read_text().split()
    b = Bvh()
    stack: list[int] = []
    i = 0
    assert toks[i] == "HIERARCHY"
    i += 1
    pending = -1
    while toks[i] != "MOTION":
        t = toks[i]
        if t in ("ROOT", "JOINT"):
            b.names.append(toks[i + 1])
            b.parents.append(stack[-1] if stack else -1)
            b.channels.append([])
            b.offsets.append([0.0, 0.0, 0.0])
            pending = len(b.names) - 1
            i += 2
        elif t == "End":
            parent = stack[-1]
            base = f"{b.names[parent]}_end"
            name, k = base, 2
            while name in b.names:
                name, k = f"{base}_{k}", k + 1
            b.names.append(name)
            b.parents.append(parent)
            b.channels.append([])
            b.offsets.append([0.0, 0.0, 0.0])
            pending = len(b.names) - 1
            i += 2
        elif t == "{":
            stack.append(pending)
            i += 1
        elif t == "}":
            stack.pop()
            i += 1
        elif t == "OFFSET":
            b.offsets[stack[-1]] = [float(x) for x in toks[i + 1 : i + 4]]
            i += 4
        elif t == "CHANNELS":
            n = int(toks[i + 1])
            b.channels[stack[-1]] = toks[i + 2 : i + 2 + n]
            i += 2 + n
        else:
            raise ValueError(f"unexpected token {t!r}")
    frames = int(toks[i + 2])
    b.frame_time = float(toks[i + 5])
    data = np.array(toks[i + 6 :], dtype=np.float64)
    b.motion = data.reshape(frames, -1)
    return b


def euler_seq(chans: list[str]) -> str:
    """The intrinsic sequence of a joint's rotation channels ("ZYX" for Z, Y, X rotation)."""
    return "".join(c[0].upper() for c in chans if c.endswith("rotation"))


def clip(b: Bvh, method: str = "slerp"):
    """A slerp.Clip of the BVH: rotations per joint with channels, root translation."""
    import slerp

    sk = slerp.Skeleton(b.names, b.parents, translations=b.offsets)
    times = np.arange(b.motion.shape[0]) * b.frame_time
    rots, trans = {}, {}
    for j, ch in enumerate(b.channels):
        if not ch:
            continue
        cols = b.columns(j)
        rc = [c for c, n in zip(cols, ch) if n.endswith("rotation")]
        pc = [c for c, n in zip(cols, ch) if n.endswith("position")]
        q = slerp.from_euler(euler_seq(ch), b.motion[:, rc], degrees=True)
        rots[b.names[j]] = slerp.Channel(times, q, method)
        if pc:
            order = ["XYZ".index(n[0].upper()) for n in ch if n.endswith("position")]
            p = np.zeros((len(times), 3))
            p[:, order] = b.motion[:, pc]
            trans[b.names[j]] = slerp.Channel(times, p, "linear")
    return slerp.Clip(sk, rots, trans, name=Path("clip").name)
