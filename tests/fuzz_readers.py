"""A seeded, structure-aware fuzzer of every reader of :mod:`slerp.io` (glTF, GLB, BVH, CSV,
JSON, and the clip tables json-clip, csv-wide, npz): mutations of the sample files in
tests/data plus truncations, each case read with :func:`slerp.io.read` and, when it reads,
taken through the surfaces a file reaches: its clips (:class:`slerp.Clip` rebuilt from the
channels read, sampled, resampled, extrapolated), its world positions
(:func:`slerp.keyframes.positions`), one :func:`slerp.batch.run` job (a convert), and written
back to its own format (a file that reads must also write).

Every outcome must be a successful read or a :class:`slerp.io.FormatError` — past the read,
a :class:`slerp.SlerpError` refusing one surface (counted as ``"read, <surface> refused"``),
and a batch result ``"ok"`` or ``"bad input"``; anything else (another exception, an
``"internal error"`` result, a numpy warning, a hang, a blow-up of memory) is a failure,
printed with the seed and case number that reproduce it. Cases run in worker processes that
have a memory limit (``RLIMIT_AS``) and a per-case alarm far above any real read, so that
only a hang or a blow-up hits them.

    python tests/fuzz_readers.py --cases 1000000 --seed 1 --jobs 2     # make fuzz
    python tests/fuzz_readers.py --format glb --cases 1 --seed 1 --first 4711  # one case

The last line printed is a JSON summary: counts by format and outcome.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import os
import random
import shutil
import signal
import struct
import sys
import tempfile
import time
import warnings
from collections import Counter
from pathlib import Path

DATA = Path(__file__).resolve().parent / "data"
FORMATS = ("gltf", "glb", "bvh", "csv", "json", "json-clip", "csv-wide", "npz")
#: the file extension of each format (the clip tables are recognised by their content)
EXTENSION = {"json-clip": "json", "csv-wide": "csv"}
#: per case: far above any read of these small files (a hang is what it catches)
CASE_SECONDS = 20
#: address space of a worker: a read that wants more has blown up
MEMORY_BYTES = 3 << 30

INTERESTING_JSON = [
    0,
    1,
    -1,
    2,
    3,
    4,
    5,
    16,
    255,
    5120,
    5121,
    5123,
    5125,
    5126,
    2**31,
    2**32 + 1,
    2**53,
    10**30,
    10**400,
    -(10**400),
    1e308,
    -1e308,
    1.5,
    -0.0,
    1e-320,
    True,
    False,
    None,
    "",
    "VEC4",
    "SCALAR",
    "MAT4",
    "LINEAR",
    "STEP",
    "CUBICSPLINE",
    "rotation",
    "translation",
    "a\u0000b",
    "../x.bin",
    "%2e%2e/x.bin",
    "/etc/passwd",
    "data:application/octet-stream;base64,",
    "data:application/octet-stream;base64,AAAA",
    "http://example.com/x.bin",
    '\n\r,"',
    [],
    {},
    [0],
    [1, 2, 3, 4],
    [[0]],
    {"a": 1},
    [None],
    ["LINEAR"],
]
INTERESTING_TOKENS = [
    "0",
    "-0",
    "1",
    "-1",
    "3",
    "1e999",
    "-1e999",
    "nan",
    "inf",
    "1e308",
    "1_000",
    "\u0661",
    "\u0663\u0660",
    "0x10",
    "999999999999999999999",
    "1" * 500,
    "{",
    "}",
    "ROOT",
    "JOINT",
    "End",
    "Site",
    "OFFSET",
    "CHANNELS",
    "MOTION",
    "Frames:",
    "Frame",
    "Time:",
    "Xrotation",
    "Yposition",
    "",
    "\t",
    "0.0333333",
]


# --- seeds ------------------------------------------------------------------------------------


def seeds() -> dict[str, list[tuple[str, bytes, dict[str, bytes]]]]:
    """Per format: (name, bytes, companion files) of the sample files, small ones whole,
    BVHs cut to 40 frames (the parse is the same, each case is faster)."""
    out: dict[str, list] = {f: [] for f in FORMATS}
    for p in sorted((DATA / "gltf").rglob("*.gltf")):
        comp = {}
        for q in p.parent.glob("*.bin"):
            comp[q.name] = q.read_bytes()
        out["gltf"].append((p.name, p.read_bytes(), comp))
    for p in sorted((DATA / "gltf").rglob("*.glb")):
        out["glb"].append((p.name, p.read_bytes(), {}))
    for p in sorted((DATA / "bvh").rglob("*.bvh")):
        out["bvh"].append((p.name, _cut_bvh(p.read_bytes(), 40), {}))
    import slerp.io as sio

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        fox = sio.read(DATA / "gltf" / "khronos" / "Fox.glb")
        bvh = sio.read(DATA / "bvh" / "bvh_python_tests" / "test_freebvh.bvh")
        cube = sio.read(DATA / "gltf" / "blender_io_roundtrip" / "01_cs_rotate.gltf")
        few = [t.with_keys(t.times[:6], t.rotations[:6]) for t in fox.tracks[:4]]
        for name, doc, kw in (
            ("fox.csv", few, {}),
            ("bvh_euler.csv", bvh.tracks[:3], {"euler": "ZXY"}),
            ("one.csv", few[:1], {}),
        ):
            (_, data), *_ = sio.encode(Path(name), doc, **kw)
            out["csv"].append((name, data, {}))
        for name, doc, kw in (
            ("fox.json", few, {}),
            ("cubic.json", cube.tracks, {}),
            ("bvh_euler.json", bvh.tracks[:2], {"euler": "ZXY"}),
        ):
            (_, data), *_ = sio.encode(Path(name), doc, **kw)
            out["json"].append((name, data, {}))
        # the clip tables: of a short BVH (skeleton, positions), of a glTF (cubic channels)
        with tempfile.TemporaryDirectory() as d:
            cut = Path(d) / "cut.bvh"
            cut.write_bytes(out["bvh"][0][1])
            short = sio.read(cut)
        for fmt in ("json-clip", "csv-wide", "npz"):
            for name, doc in (("bvh", short), ("cube", cube)):
                ext = EXTENSION.get(fmt, fmt)
                (_, data), *_ = sio.encode(Path(f"{name}.{ext}"), doc, format=fmt)
                out[fmt].append((f"{name}.{ext}", data, {}))
    return out


def _cut_bvh(data: bytes, frames: int) -> bytes:
    text = data.decode("latin-1")
    head, sep, rest = text.partition("MOTION")
    lines = rest.splitlines()
    body = [ln for ln in lines[3:] if ln.strip()][:frames]
    fl = [ln for ln in lines if ln.strip().startswith("Frame Time")]
    return (head + sep + f"\nFrames: {len(body)}\n{fl[0]}\n" + "\n".join(body) + "\n").encode(
        "latin-1"
    )


# --- mutations --------------------------------------------------------------------------------


def _bytes_mutation(rng: random.Random, b: bytes) -> bytes:
    if not b:
        return bytes([rng.randrange(256)])
    k = rng.randrange(6)
    i = rng.randrange(len(b))
    if k == 0:  # truncation
        return b[:i]
    if k == 1:  # flip bytes
        ba = bytearray(b)
        for _ in range(rng.randint(1, 8)):
            ba[rng.randrange(len(ba))] = rng.randrange(256)
        return bytes(ba)
    if k == 2:  # delete a run
        return b[:i] + b[i + rng.randint(1, 64) :]
    if k == 3:  # duplicate a run
        n = rng.randint(1, 256)
        return b[:i] + b[i : i + n] * rng.randint(1, 4) + b[i:]
    if k == 4:  # insert a special byte run
        ins = rng.choice([b"\0", b"\xff" * 4, b"\n", b"\r\n", b",", b"{", b"}", b"[", b'"'])
        return b[:i] + ins + b[i:]
    return b[:i] + b[i:][::-1][: rng.randint(0, 16)] + b[i:]


def _random_path(rng: random.Random, x) -> tuple:
    """A random place in parsed JSON: a walk down from the top, stopping at each level with
    probability 1/4 (or at a leaf)."""
    path: tuple = ()
    while isinstance(x, (dict, list)) and x and (not path or rng.random() < 0.75):
        key = rng.choice(list(x)) if isinstance(x, dict) else rng.randrange(len(x))
        path += (key,)
        x = x[key]
    return path


def _get(x, path):
    for p in path:
        x = x[p]
    return x


def _json_mutation(rng: random.Random, j):
    path = _random_path(rng, j)
    k = rng.randrange(7)
    if not path:
        return rng.choice([j, [j], {"tracks": j}, None, 3])
    parent = _get(j, path[:-1])
    key = path[-1]
    if k <= 2:  # replace by an interesting value
        parent[key] = rng.choice(INTERESTING_JSON)
    elif k == 3:  # delete
        del parent[key]
    elif k == 4 and isinstance(parent, list):  # duplicate an element
        parent.insert(key, parent[key])
    elif k == 5:  # numbers nudged
        v = parent[key]
        if isinstance(v, (int, float)) and not isinstance(v, bool):
            parent[key] = rng.choice([v + 1, v - 1, v * 2, -v, v * 1e300, int(v) * 10**20])
        else:
            parent[key] = rng.choice(INTERESTING_JSON)
    else:  # deep nesting
        parent[key] = _deep(rng)
    return j


def _deep(rng: random.Random):
    v: object = 0
    for _ in range(rng.choice([5, 130, 700, 2000])):
        v = [v]
    return v


def _dumps(j) -> str:
    try:
        return json.dumps(j, allow_nan=True)
    except (RecursionError, ValueError):
        return "[" * 3000 + "]" * 3000


def mutate_gltf(rng: random.Random, data: bytes, glb: bool) -> bytes:
    if rng.random() < 0.2:
        return _bytes_mutation(rng, data)
    if glb:
        jlen = struct.unpack_from("<I", data, 12)[0]
        j = json.loads(data[20 : 20 + jlen])
        rest = data[20 + jlen :]
    else:
        j = json.loads(data)
        rest = b""
    for _ in range(rng.randint(1, 3)):
        j = _json_mutation(rng, j)
    text = _dumps(j).encode()
    if rng.random() < 0.1:
        text = _bytes_mutation(rng, text)
    if not glb:
        return text
    text += b" " * (-len(text) % 4)
    if rest and rng.random() < 0.3:
        rest = _bytes_mutation(rng, rest)
    body = struct.pack("<II", len(text), 0x4E4F534A) + text + rest
    return struct.pack("<III", 0x46546C67, 2, 12 + len(body)) + body


def mutate_json(rng: random.Random, data: bytes) -> bytes:
    if rng.random() < 0.2:
        return _bytes_mutation(rng, data)
    j = json.loads(data)
    for _ in range(rng.randint(1, 3)):
        j = _json_mutation(rng, j)
    return _dumps(j).encode()


def mutate_lines(rng: random.Random, data: bytes, sep: str) -> bytes:
    if rng.random() < 0.2:
        return _bytes_mutation(rng, data)
    lines = data.decode("utf-8", "replace").split("\n")
    for _ in range(rng.randint(1, 3)):
        i = rng.randrange(len(lines))
        k = rng.randrange(6)
        if k <= 2:  # replace a token / field
            toks = lines[i].split(sep) if sep else lines[i].split()
            if toks:
                toks[rng.randrange(len(toks))] = rng.choice(INTERESTING_TOKENS)
                lines[i] = (sep or " ").join(toks)
        elif k == 3:
            del lines[i]
        elif k == 4:
            lines.insert(i, lines[i])
        else:
            lines = (
                lines[:i] if rng.random() < 0.5 else lines[:i] + [lines[i][: rng.randint(0, 20)]]
            )
        if not lines:
            lines = [""]
    return "\n".join(lines).encode("utf-8")


INTERESTING_ARRAYS = [
    lambda a: a[:0],
    lambda a: a[:1],
    lambda a: a.reshape(-1),
    lambda a: a[..., :1] if a.ndim else a,
    lambda a: np_nan_like(a),
    lambda a: a.astype("f4") if a.dtype.kind in "fiu" else a,
    lambda a: -a if a.dtype.kind in "fi" else a,
    lambda a: a * 1e300 if a.dtype.kind == "f" else a,
    lambda a: a + 1 if a.dtype.kind in "iu" else a,
    lambda a: np_text(a),
    lambda a: np_repeat(a),
]


def np_nan_like(a):
    import numpy as np

    if a.dtype.kind != "f" or not a.size:
        return a
    b = a.copy()
    b.reshape(-1)[0] = np.nan if a.size % 2 else np.inf
    return b


def np_text(a):
    import numpy as np

    return np.array(["x", "\ud800", "", "a\nb"][: max(1, min(4, a.size))])


def np_repeat(a):
    import numpy as np

    return np.concatenate([a, a]) if a.ndim else a


def mutate_npz(rng: random.Random, data: bytes) -> bytes:
    """An .npz with one array changed (shape, dtype, values), dropped or added; or bytes."""
    import io

    import numpy as np

    if rng.random() < 0.2:
        return _bytes_mutation(rng, data)
    with np.load(io.BytesIO(data), allow_pickle=False) as z:
        arrays = {k: z[k] for k in z.files}
    for _ in range(rng.randint(1, 2)):
        k = rng.choice(sorted(arrays))
        r = rng.random()
        if r < 0.15:
            del arrays[k]
        elif r < 0.25:
            arrays[rng.choice(["scales", "rest_rotations", "rest_scales", "extra", "clip"])] = (
                arrays[k]
            )
        else:
            arrays[k] = rng.choice(INTERESTING_ARRAYS)(arrays[k])
        if not arrays:
            break
    b = io.BytesIO()
    (np.savez_compressed if rng.random() < 0.5 else np.savez)(b, **arrays)
    return b.getvalue()


def _quiet_npz(rng: random.Random, data: bytes) -> bytes:
    import numpy as np

    with np.errstate(all="ignore"):  # the mutation's own overflows (1e300 as float32)
        return mutate_npz(rng, data)


def mutate(rng: random.Random, fmt: str, data: bytes) -> bytes:
    if fmt in ("gltf", "glb"):
        return mutate_gltf(rng, data, fmt == "glb")
    if fmt in ("json", "json-clip"):
        return mutate_json(rng, data)
    if fmt == "npz":
        return _quiet_npz(rng, data)
    return mutate_lines(rng, data, "," if fmt in ("csv", "csv-wide") else "")


def case_bytes(rng: random.Random, fmt: str, data: bytes) -> bytes:
    """One case: a mutation of ``data``, or a truncation where the mutator itself gives up
    (a mutated JSON too deep for Python's json, a key gone)."""
    try:
        return mutate(rng, fmt, data)
    except (ValueError, RecursionError, KeyError, IndexError, TypeError, OverflowError):
        return data[: rng.randrange(len(data) + 1)]


# --- running ----------------------------------------------------------------------------------


class _Alarm(BaseException):
    pass


def _on_alarm(signum, frame):
    raise _Alarm()


def exercise_clips(doc) -> None:
    """Each clip (at most 3) sampled at its ends and middle, rebuilt as a new
    :class:`slerp.Clip` from the channels it holds, resampled and extrapolated."""
    import numpy as np

    import slerp

    for clip in doc.clips[:3]:
        mid = 0.5 * (clip.start + clip.end)
        clip.sample(np.array([clip.start, mid, clip.end]))
        clip.sample(clip.start)
        by_path: dict[str, dict[str, object]] = {"rotation": {}, "translation": {}, "scale": {}}
        for (joint, path), ch in clip.channels.items():
            by_path[path][joint] = ch
        again = slerp.Clip(
            clip.skeleton,
            by_path["rotation"],
            by_path["translation"],
            by_path["scale"],
            name=clip.name,
        )
        if clip.duration > 0:
            again.resample(fps=min(30.0, 200.0 / clip.duration)).sample(mid)
        outside = np.array([clip.start - 1.0, clip.end + 0.5])
        again.sample(outside, extrapolate="extend")
        try:  # a loop needs closed channels (last key = first): most refuse, as documented
            again.sample(outside, extrapolate="cycle")
        except slerp.DegenerateError:
            pass


def exercise_batch(p: Path, work: Path) -> str | None:
    """One :func:`slerp.batch.run` job (a convert to JSON clips) on the case: None when its
    result is ``"ok"`` or ``"bad input"``, else the failure."""
    from slerp import batch

    out = work / "batch"
    shutil.rmtree(out, ignore_errors=True)
    (res,) = batch.run("convert", [p], out, jobs=1, format="json-clip")
    if res.status in ("ok", "bad input"):
        return None
    return f"FAIL batch {res.status}: {res.message}"[:200]


def run_case(fmt: str, data: bytes, work: Path, seconds: int = CASE_SECONDS) -> str:
    """The outcome of reading one file and taking it through the surfaces it reaches (clips,
    positions, a batch job, writing back): "read" (with the surfaces that refused it),
    "FormatError" or a failure "FAIL ..."."""
    import numpy as np

    import slerp
    import slerp.io as sio
    from slerp import keyframes

    p = work / f"case.{EXTENSION.get(fmt, fmt)}"
    p.write_bytes(data)
    signal.alarm(seconds)
    try:
        with warnings.catch_warnings(), np.errstate(over="raise", divide="raise", invalid="raise"):
            warnings.simplefilter("error")
            warnings.simplefilter("ignore", sio.FormatWarning)
            try:
                doc = sio.read(p)
            except sio.FormatError:
                return "FormatError"
            refused = []
            try:  # the clips of what was read (or a SlerpError saying why not)
                exercise_clips(doc)
            except slerp.SlerpError:
                refused.append("clips")
            try:  # world positions at the key times
                keyframes.positions(doc)
            except slerp.SlerpError:
                refused.append("positions")
            failed = exercise_batch(p, work)
            if failed:
                return failed
            try:
                sio.encode(work / f"out.{EXTENSION.get(fmt, fmt)}", doc)
                if doc.tracks:  # a changed track (q -> -q, the same rotations) and a new file
                    t = doc.tracks[0]
                    doc.replace(t, t.with_keys(t.times, -t.rotations))
                    sio.encode(work / f"changed.{EXTENSION.get(fmt, fmt)}", doc)
                    sio.encode(work / "other.json", doc.tracks[:2])
            except slerp.SlerpError:  # (an .npz holds world transforms: none for a scale 0)
                refused.append("write")
            return ", ".join(["read"] + [f"{r} refused" for r in refused])
    except _Alarm:
        return f"FAIL hang (> {seconds} s)"
    except MemoryError:
        return "FAIL MemoryError"
    except BaseException as e:  # noqa: BLE001 - the fuzzer's purpose: report any other outcome
        if os.environ.get("FUZZ_TRACE"):
            import traceback

            traceback.print_exc()
        msg = str(e).splitlines()[0][:120] if str(e) else ""
        return f"FAIL {type(e).__name__}: {msg}"
    finally:
        signal.alarm(0)


def replay(fmt: str, seed: int, case: int, work: Path, sd=None) -> str:
    """The outcome of case ``case`` of a run with ``seed`` (what the failure line names)."""
    sd = sd or seeds()
    rng = random.Random(f"{seed}:{fmt}:{case}")
    name, data, comp = rng.choice(sd[fmt])
    for cname, cdata in comp.items():
        if rng.random() < 0.1:
            cdata = _bytes_mutation(rng, cdata)
        (work / cname).write_bytes(cdata)
    return run_case(fmt, case_bytes(rng, fmt, data), work)


def _worker(args) -> tuple[Counter, list[str]]:
    fmts, seed, start, stop = args
    try:
        import resource

        resource.setrlimit(resource.RLIMIT_AS, (MEMORY_BYTES, MEMORY_BYTES))
    except (ImportError, ValueError, OSError):  # pragma: no cover - not Linux
        pass
    signal.signal(signal.SIGALRM, _on_alarm)
    sys.setrecursionlimit(1000)
    sd = seeds()
    counts: Counter = Counter()
    fails: list[str] = []
    shm = Path("/dev/shm")
    work = Path(tempfile.mkdtemp(prefix="slerp-fuzz-", dir=shm if shm.is_dir() else None))
    placed: dict[str, bytes] = {}
    try:
        for case in range(start, stop):
            fmt = fmts[case % len(fmts)]
            rng = random.Random(f"{seed}:{fmt}:{case}")
            name, data, comp = rng.choice(sd[fmt])
            for cname, cdata in comp.items():
                if rng.random() < 0.1:
                    cdata = _bytes_mutation(rng, cdata)
                if placed.get(cname) != cdata:
                    (work / cname).write_bytes(cdata)
                    placed[cname] = cdata
            case_data = case_bytes(rng, fmt, data)
            out = run_case(fmt, case_data, work)
            counts[(fmt, out)] += 1
            if out.startswith("FAIL") and len(fails) < 50:
                fails.append(f"{out}  [--format {fmt} --seed {seed} --first {case} from {name}]")
    finally:
        shutil.rmtree(work, ignore_errors=True)
    return counts, fails


def fuzz(cases: int, seed: int, jobs: int, fmts=FORMATS, first: int = 0):
    chunk = max(1, min(2000, cases // max(1, jobs * 4) or 1))
    tasks = [
        (tuple(fmts), seed, s, min(s + chunk, first + cases))
        for s in range(first, first + cases, chunk)
    ]
    counts: Counter = Counter()
    fails: list[str] = []
    t0 = last = time.time()

    def add(c: Counter, f: list[str]) -> None:
        nonlocal last
        counts.update(c)
        fails.extend(f)
        if time.time() - last > 60:  # progress on stderr, a line a minute
            last = time.time()
            n = sum(counts.values())
            bad = sum(k for (_, o), k in counts.items() if o.startswith("FAIL"))
            rate = n / (last - t0)
            print(f"{n} cases, {bad} failures, {rate:.0f} cases/s", file=sys.stderr, flush=True)

    try:
        if jobs == 1:
            for c, f in map(_worker, tasks):
                add(c, f)
        else:
            with mp.get_context("spawn").Pool(jobs) as pool:
                for c, f in pool.imap_unordered(_worker, tasks):
                    add(c, f)
    except KeyboardInterrupt:  # (SIGINT, SIGTERM): the summary of the chunks done so far
        print("interrupted: the summary covers the cases done", file=sys.stderr, flush=True)
    return counts, fails


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=5000)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--jobs", type=int, default=max(1, min(2, os.cpu_count() or 1)))
    ap.add_argument("--format", choices=FORMATS, action="append")
    ap.add_argument("--first", type=int, default=0, help="the first case number")
    a = ap.parse_args(argv)
    signal.signal(signal.SIGTERM, signal.default_int_handler)  # a timeout: stop, then report
    t0 = time.time()
    counts, fails = fuzz(a.cases, a.seed, a.jobs, tuple(a.format or FORMATS), a.first)
    by_fmt: dict[str, dict[str, int]] = {}
    for (fmt, out), n in sorted(counts.items()):
        by_fmt.setdefault(fmt, {})[out] = n
    for fmt, outs in by_fmt.items():
        print(f"{fmt:5s} " + ", ".join(f"{o}: {n}" for o, n in outs.items()))
    for f in fails:
        print(f)
    total = sum(counts.values())
    bad = sum(n for (_, o), n in counts.items() if o.startswith("FAIL"))
    secs = time.time() - t0
    print(f"{total} cases in {secs:.0f} s ({total / max(secs, 1e-9):.0f} cases/s), {bad} failures")
    print(json.dumps({"cases": total, "failures": bad, "counts": by_fmt, "examples": fails}))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    sys.exit(main())
