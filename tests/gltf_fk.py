"""A small glTF reader and forward kinematics of the tests' own (numpy only, nothing of
slerp): node TRS, animation key values of float accessors, world transforms. Enough to
measure what slerp wrote without slerp reading it."""

from __future__ import annotations

import json
import struct
from pathlib import Path

import numpy as np

_COUNT = {"SCALAR": 1, "VEC3": 3, "VEC4": 4, "MAT4": 16}


def load(path: Path) -> tuple[dict, bytes]:
    data = Path(path).read_bytes()
    assert data[:4] == b"glTF"
    n = struct.unpack_from("<I", data, 12)[0]
    doc = json.loads(data[20 : 20 + n])
    off = 20 + n
    m = struct.unpack_from("<I", data, off)[0]
    return doc, data[off + 8 : off + 8 + m]


def accessor(doc: dict, binary: bytes, i: int) -> np.ndarray:
    a = doc["accessors"][i]
    assert a["componentType"] == 5126 and "sparse" not in a, a  # float, as slerp writes
    v = doc["bufferViews"][a["bufferView"]]
    k = _COUNT[a["type"]]
    start = v.get("byteOffset", 0) + a.get("byteOffset", 0)
    stride = v.get("byteStride", 4 * k)
    rows = [np.frombuffer(binary, "<f4", k, start + r * stride) for r in range(a["count"])]
    return np.array(rows, dtype=np.float64).reshape(a["count"], k)


def qmul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    ax, ay, az, aw = np.moveaxis(a, -1, 0)
    bx, by, bz, bw = np.moveaxis(b, -1, 0)
    return np.stack(
        [
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz,
        ],
        axis=-1,
    )


def qrot(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    u, w = q[..., :3], q[..., 3:]
    t = 2 * np.cross(u, v)
    return v + w * t + np.cross(u, t)


class Animated:
    """One animation of a glTF, at its key times (every channel must share them)."""

    def __init__(self, path: Path, animation: str) -> None:
        doc, binary = load(path)
        self.doc = doc
        nodes = doc["nodes"]
        self.names = [n.get("name", "") for n in nodes]
        self.parent = [-1] * len(nodes)
        for i, n in enumerate(nodes):
            for c in n.get("children", []):
                self.parent[c] = i
        (an,) = [a for a in doc["animations"] if a.get("name") == animation]
        times = None
        vals: dict[tuple[int, str], np.ndarray] = {}
        for ch in an["channels"]:
            s = an["samplers"][ch["sampler"]]
            t = accessor(doc, binary, s["input"])[:, 0]
            times = t if times is None else times
            assert np.array_equal(t, times)
            vals[(ch["target"]["node"], ch["target"]["path"])] = accessor(doc, binary, s["output"])
        assert times is not None
        self.times = times
        F, N = len(times), len(nodes)
        self.T = np.zeros((F, N, 3))
        self.R = np.zeros((F, N, 4))
        self.S = np.ones((F, N, 3))
        for i, n in enumerate(nodes):
            self.T[:, i] = n.get("translation", [0, 0, 0])
            self.R[:, i] = n.get("rotation", [0, 0, 0, 1])
            self.S[:, i] = n.get("scale", [1, 1, 1])
        for (i, p), v in vals.items():
            {"translation": self.T, "rotation": self.R, "scale": self.S}[p][:, i] = v
        self.R /= np.linalg.norm(self.R, axis=-1, keepdims=True)
        self.world()

    def world(self) -> None:
        """World rotations (uniform scales) and positions of every node at every key time."""
        F, N = self.R.shape[:2]
        self.WR = np.zeros((F, N, 4))
        self.WP = np.zeros((F, N, 3))
        self.WS = np.ones((F, N, 1))
        done = [False] * N

        def go(i: int) -> None:
            if done[i]:
                return
            p = self.parent[i]
            if p < 0:
                self.WR[:, i], self.WP[:, i] = self.R[:, i], self.T[:, i]
                self.WS[:, i] = self.S[:, i, :1]
            else:
                go(p)
                self.WR[:, i] = qmul(self.WR[:, p], self.R[:, i])
                self.WP[:, i] = self.WP[:, p] + qrot(self.WR[:, p], self.WS[:, p] * self.T[:, i])
                self.WS[:, i] = self.WS[:, p] * self.S[:, i, :1]
            done[i] = True

        for i in range(N):
            go(i)

    def node(self, name: str) -> int:
        return self.names.index(name)

    def pos(self, name: str) -> np.ndarray:
        return self.WP[:, self.node(name)]

    def axis(self, name: str, v=(0.0, 1.0, 0.0)) -> np.ndarray:
        return qrot(
            self.WR[:, self.node(name)],
            np.broadcast_to(np.asarray(v, float), self.WP.shape[:1] + (3,)),
        )


def angle(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.arctan2(np.linalg.norm(np.cross(a, b), axis=-1), np.sum(a * b, axis=-1))
