"""The everyday calls on one quaternion (or one pair) from Python: microseconds per call.

Run by ``make bench`` (``python bench/small_calls.py [--markdown FILE]``, which appends the
table). One row per call: slerp with numpy float64 inputs (the small-call fast path), slerp
with Python lists, and each peer on its own objects built once (scipy ``Rotation``,
numpy-quaternion ``quaternion``, PyGLM ``quat``), with the ratio peer time / slerp time
(above 1: slerp is faster). Each time is the minimum over several runs of a loop (the least
disturbed run on a shared machine), after a warm-up.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable

import numpy as np

import slerp

Fn = Callable[[], object]


def per_call(fn: Fn, repeat: int = 7, min_time: float = 0.05) -> float:
    """Seconds per call: the minimum over ``repeat`` loops of at least ``min_time`` each."""
    fn()
    n = 1
    while True:  # calibrate the loop count
        t0 = time.perf_counter()
        for _ in range(n):
            fn()
        if time.perf_counter() - t0 >= min_time:
            break
        n *= 2
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(n):
            fn()
        best = min(best, (time.perf_counter() - t0) / n)
    return best


def cases() -> list[tuple[str, Fn, Fn, dict[str, Fn]]]:
    """(call, slerp on numpy arrays, slerp on lists, {peer: call})."""
    import quaternion as npq
    from pyglm import glm
    from scipy.spatial.transform import Rotation

    p = slerp.normalize(np.array([0.3, 0.2, -0.1, 0.8]))
    q = slerp.normalize(np.array([0.1, -0.2, 0.3, 0.9]))
    v = np.array([1.0, 2.0, 3.0])
    m = slerp.as_matrix(q)
    e = slerp.as_euler(q, "ZYX")
    rv = slerp.as_rotvec(q)
    pl, ql, vl, ml, el, rvl = (
        p.tolist(),
        q.tolist(),
        v.tolist(),
        m.tolist(),
        e.tolist(),
        rv.tolist(),
    )
    rp, rq = Rotation.from_quat(p), Rotation.from_quat(q)
    np_p, np_q = npq.from_float_array(slerp.as_wxyz(p)), npq.from_float_array(slerp.as_wxyz(q))
    gp, gq = glm.quat(*slerp.as_wxyz(p)), glm.quat(*slerp.as_wxyz(q))
    gv, gm, ge = glm.vec3(*v), glm.mat3_cast(gq), glm.vec3(*e[::-1])
    return [
        (
            "multiply",
            lambda: slerp.multiply(p, q),
            lambda: slerp.multiply(pl, ql),
            {
                "scipy": lambda: rp * rq,
                "numpy-quaternion": lambda: np_p * np_q,
                "PyGLM": lambda: gp * gq,
            },
        ),
        (
            "conjugate",
            lambda: slerp.conjugate(q),
            lambda: slerp.conjugate(ql),
            {"numpy-quaternion": lambda: np_q.conjugate(), "PyGLM": lambda: glm.conjugate(gq)},
        ),
        (
            "inverse",
            lambda: slerp.inverse(q),
            lambda: slerp.inverse(ql),
            {
                "scipy": lambda: rq.inv(),
                "numpy-quaternion": lambda: np_q.inverse(),
                "PyGLM": lambda: glm.inverse(gq),
            },
        ),
        (
            "normalize",
            lambda: slerp.normalize(q),
            lambda: slerp.normalize(ql),
            {"numpy-quaternion": lambda: np_q.normalized(), "PyGLM": lambda: glm.normalize(gq)},
        ),
        (
            "dot",
            lambda: slerp.dot(p, q),
            lambda: slerp.dot(pl, ql),
            {"PyGLM": lambda: glm.dot(gp, gq)},
        ),
        (
            "angle_between",
            lambda: slerp.angle_between(p, q),
            lambda: slerp.angle_between(pl, ql),
            {
                "scipy": lambda: (rp.inv() * rq).magnitude(),
                "numpy-quaternion": lambda: npq.rotation_intrinsic_distance(np_p, np_q),
            },
        ),
        (
            "magnitude",
            lambda: slerp.magnitude(q),
            lambda: slerp.magnitude(ql),
            {
                "scipy": lambda: rq.magnitude(),
                "numpy-quaternion": lambda: np_q.angle(),
                "PyGLM": lambda: glm.angle(gq),
            },
        ),
        (
            "rotate",
            lambda: slerp.rotate(q, v),
            lambda: slerp.rotate(ql, vl),
            {
                "scipy": lambda: rq.apply(v),
                "numpy-quaternion": lambda: npq.rotate_vectors(np_q, v),
                "PyGLM": lambda: gq * gv,
            },
        ),
        (
            "as_matrix",
            lambda: slerp.as_matrix(q),
            lambda: slerp.as_matrix(ql),
            {
                "scipy": lambda: rq.as_matrix(),
                "numpy-quaternion": lambda: npq.as_rotation_matrix(np_q),
                "PyGLM": lambda: glm.mat3_cast(gq),
            },
        ),
        (
            "from_matrix",
            lambda: slerp.from_matrix(m),
            lambda: slerp.from_matrix(ml),
            {
                "scipy": lambda: Rotation.from_matrix(m),
                "numpy-quaternion": lambda: npq.from_rotation_matrix(m),
                "PyGLM": lambda: glm.quat_cast(gm),
            },
        ),
        (
            "as_euler",
            lambda: slerp.as_euler(q, "ZYX"),
            lambda: slerp.as_euler(ql, "ZYX"),
            {"scipy": lambda: rq.as_euler("ZYX"), "PyGLM": lambda: glm.eulerAngles(gq)},
        ),
        (
            "from_euler",
            lambda: slerp.from_euler("ZYX", e),
            lambda: slerp.from_euler("ZYX", el),
            {"scipy": lambda: Rotation.from_euler("ZYX", e), "PyGLM": lambda: glm.quat(ge)},
        ),
        (
            "as_rotvec",
            lambda: slerp.as_rotvec(q),
            lambda: slerp.as_rotvec(ql),
            {
                "scipy": lambda: rq.as_rotvec(),
                "numpy-quaternion": lambda: npq.as_rotation_vector(np_q),
            },
        ),
        (
            "from_rotvec",
            lambda: slerp.from_rotvec(rv),
            lambda: slerp.from_rotvec(rvl),
            {
                "scipy": lambda: Rotation.from_rotvec(rv),
                "numpy-quaternion": lambda: npq.from_rotation_vector(rv),
            },
        ),
        (
            "slerp",
            lambda: slerp.slerp(p, q, 0.3),
            lambda: slerp.slerp(pl, ql, 0.3),
            {
                "numpy-quaternion": lambda: npq.slerp_evaluate(np_p, np_q, 0.3),
                "PyGLM": lambda: glm.slerp(gp, gq, 0.3),
            },
        ),
        (
            "nlerp",
            lambda: slerp.nlerp(p, q, 0.3),
            lambda: slerp.nlerp(pl, ql, 0.3),
            {"PyGLM": lambda: glm.normalize(glm.lerp(gp, gq, 0.3))},
        ),
        *rigid_cases(p, q, v),
    ]


def rigid_cases(
    p: np.ndarray, q: np.ndarray, v: np.ndarray
) -> list[tuple[str, Fn, Fn, dict[str, Fn]]]:
    """The one-item calls of ``slerp.rigid`` (dual quaternions), scipy's ``RigidTransform``
    beside them where it has the operation (it has no interpolation)."""
    from scipy.spatial.transform import RigidTransform, Rotation

    t0, t1 = np.array([1.0, 2.0, -0.5]), np.array([-1.0, 0.5, 2.0])
    s0, s1 = slerp.dq_from_rt(p, t0), slerp.dq_from_rt(q, t1)
    l0, l1, vl = s0.tolist(), s1.tolist(), v.tolist()
    a = RigidTransform.from_components(t0, Rotation.from_quat(p))
    b = RigidTransform.from_components(t1, Rotation.from_quat(q))
    return [
        (
            "dq_from_rt",
            lambda: slerp.dq_from_rt(p, t0),
            lambda: slerp.dq_from_rt(p.tolist(), t0.tolist()),
            {"scipy": lambda: RigidTransform.from_components(t0, Rotation.from_quat(p))},
        ),
        (
            "dq_multiply",
            lambda: slerp.dq_multiply(s0, s1),
            lambda: slerp.dq_multiply(l0, l1),
            {"scipy": lambda: a * b},
        ),
        (
            "dq_transform",
            lambda: slerp.dq_transform(s0, v),
            lambda: slerp.dq_transform(l0, vl),
            {"scipy": lambda: a.apply(v)},
        ),
        (
            "sclerp",
            lambda: slerp.sclerp(s0, s1, 0.3),
            lambda: slerp.sclerp(l0, l1, 0.3),
            {},
        ),
        ("dlb", lambda: slerp.dlb(s0, s1, 0.3), lambda: slerp.dlb(l0, l1, 0.3), {}),
    ]


PEERS = ("scipy", "numpy-quaternion", "PyGLM")


def table() -> list[str]:
    lines = [
        "| call | slerp, numpy (µs) | slerp, lists (µs) | "
        + " | ".join(f"{p} (µs, ×)" for p in PEERS)
        + " |",
        "|---|---|---|" + "---|" * len(PEERS),
    ]
    for name, arrays, lists, peers in cases():
        t_np, t_list = per_call(arrays) * 1e6, per_call(lists) * 1e6
        cells = []
        for peer in PEERS:
            if peer in peers:
                t = per_call(peers[peer]) * 1e6
                cells.append(f"{t:.2f} ({t / t_np:.2f}×)")
            else:
                cells.append("-")
        lines.append(f"| {name} | {t_np:.2f} | {t_list:.2f} | " + " | ".join(cells) + " |")
    return lines


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--markdown", help="append the table to this Markdown file")
    args = ap.parse_args()
    out = table()
    print("\n".join(out))
    if args.markdown:
        with open(args.markdown, "a") as f:
            f.write(
                "\n## Small calls from Python\n\n`bench/small_calls.py`: microseconds per call on "
                "one quaternion (or one pair), minimum of 7 loops; × is peer time / slerp time "
                "(numpy inputs). Peers work on their own objects, built once.\n\n"
            )
            f.write("\n".join(out) + "\n")


if __name__ == "__main__":
    main()
