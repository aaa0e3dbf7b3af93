"""Angle-mode simplify (issue 24: one reduction engine): rotation keys kept and time, per file of
tests/data and method, at 0.1° and 0.5°, on two code trees side by side.

Each row is ``slerp.keyframes.simplify_to`` (what ``slerp simplify FILE --tolerance A`` runs)
on one input, written where the golden test writes it (the input's own format; a BVH as glb),
or as JSON-tracks for the methods glTF cannot hold (nlerp, squad, bezier). "keys" counts the
rotation keys of the file written, read back; the time is the wall time of the call, the
fastest of ``--repeat`` runs (this 2-core machine is shared: indicative only).

Run one tree, writing its rows as JSON (the tree's own ``slerp`` is imported: run it with that
tree's interpreter)::

    /work/main/.venv/bin/python bench/simplify_angle.py --json /tmp/before.json
    .venv/bin/python bench/simplify_angle.py --json /tmp/after.json

then the table of both: ``python bench/simplify_angle.py --compare /tmp/before.json
/tmp/after.json --markdown bench/SIMPLIFY_ANGLE.md`` (``--repeat`` as the runs had it).
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "tests" / "data"
sys.path.insert(0, str(ROOT / "tests"))
from golden import INPUTS as FILES  # noqa: E402 - every readable file of tests/data

TOLERANCES = ["0.1deg", "0.5deg"]
METHODS = ["slerp", "step", "nlerp", "squad", "bezier"]


def run(repeat: int, methods: list[str], files: list[str]) -> list[dict[str, object]]:
    import slerp.io
    from slerp.keyframes import simplify_to

    rows: list[dict[str, object]] = []
    for rel in files:
        src = DATA / rel
        doc = slerp.io.read(src)
        for method in methods:
            ext = ".glb" if src.suffix == ".bvh" else src.suffix
            if method not in ("slerp", "step"):
                ext = ".json"
            for tol in TOLERANCES:
                best = float("inf")
                keys: int | str = "-"
                err = None
                with tempfile.TemporaryDirectory() as d:
                    out = Path(d) / f"out{ext}"
                    for _ in range(repeat):
                        t0 = time.perf_counter()
                        try:
                            res = simplify_to(out, doc, tol, method=method)
                        except Exception as e:  # noqa: BLE001 - a row says why it failed
                            keys = f"error: {type(e).__name__}: {e}"[:120]
                            break
                        best = min(best, time.perf_counter() - t0)
                        back = slerp.io.read(out)
                        keys = int(sum(len(t) for t in back.tracks))
                        err = res.max_error
                rows.append(
                    {
                        "file": rel,
                        "method": method,
                        "tolerance": tol,
                        "keys_before": int(sum(len(t) for t in doc.tracks)),
                        "keys": keys,
                        "seconds": best if best < float("inf") else None,
                        "max_error_deg": None if err is None else float(err) * 57.29577951308232,
                    }
                )
                print(json.dumps(rows[-1]), file=sys.stderr)
    return rows


HEADER = """# Angle-mode simplify: one reduction engine (issue 24)

`slerp simplify FILE --tolerance A [--method M]` (`slerp.keyframes.simplify_to`) on every file
of tests/data, before (main: the Python greedy / insertion / removal search of
`keyframes/simplification.py`) and after (the core's engine with the angle metric,
`crates/slerp-core/src/reduce/angle.rs`), run side by side on this shared 2-core machine by
`bench/simplify_angle.py` (its docstring has the commands; wall time of the call, the fastest
of {repeat} runs, written where the golden test writes: the input's format, a BVH as glb;
JSON-tracks for nlerp, squad and bezier, which glTF cannot hold). "keys" counts the rotation
keys of the file written, read back. A row whose cell says "error" failed the same way on
both sides (the message is the old code's).

"""


def compare(before: list[dict[str, object]], after: list[dict[str, object]], repeat: int) -> str:
    key = lambda r: (r["file"], r["method"], r["tolerance"])  # noqa: E731
    old = {key(r): r for r in before}
    lines = [
        HEADER.format(repeat=repeat),
        "| file | method | tolerance | keys in | keys before → after | time before → after (s) |",
        "|---|---|---|---|---|---|",
    ]
    counts = {"fewer": 0, "equal": 0, "more": 0, "failed": 0}
    worse = []
    total = [0.0, 0.0]
    for r in after:
        o = old.get(key(r))
        if o is None:
            continue

        def t(x: object) -> str:
            return "-" if x is None else f"{x:.3f}"

        kb, ka = o["keys"], r["keys"]
        mark = ""
        if isinstance(kb, int) and isinstance(ka, int):
            counts["more" if ka > kb else "fewer" if ka < kb else "equal"] += 1
            if ka > kb:
                mark = " **more**"
                worse.append(key(r))
            if o["seconds"] is not None and r["seconds"] is not None:
                total[0] += float(o["seconds"])  # type: ignore[arg-type]
                total[1] += float(r["seconds"])  # type: ignore[arg-type]
        else:
            counts["failed"] += 1
            kb = ka = str(ka if not isinstance(ka, int) else kb)[:90]
        cell = f"{kb} → {ka}{mark}" if kb != ka or mark else f"{kb} → {ka}"
        lines.append(
            f"| {Path(str(r['file'])).name} | {r['method']} | {r['tolerance']} | "
            f"{r['keys_before']} | {cell} | {t(o['seconds'])} → {t(r['seconds'])} |"
        )
    lines.append("")
    lines.append(
        f"Rows: {counts['equal']} with the same keys, {counts['fewer']} with fewer, "
        f"{counts['more']} with more"
        + (f" ({', '.join(map(str, worse))})" if worse else "")
        + f"; {counts['failed']} failing on both sides. Time of the rows that ran: "
        f"{total[0]:.1f} s before, {total[1]:.1f} s after."
    )
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--json", help="run this tree and write its rows here")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--methods", default=",".join(METHODS))
    ap.add_argument("--files", default=None, help="comma-separated substrings of FILES")
    ap.add_argument("--compare", nargs=2, metavar=("BEFORE", "AFTER"))
    ap.add_argument("--markdown", help="with --compare: write the table here")
    a = ap.parse_args(argv)
    if a.json:
        files = FILES
        if a.files:
            files = [f for f in FILES if any(s in f for s in a.files.split(","))]
        rows = run(a.repeat, a.methods.split(","), files)
        Path(a.json).write_text(json.dumps(rows, indent=1) + "\n")
    if a.compare:
        b, c = (json.loads(Path(p).read_text()) for p in a.compare)
        table = compare(b, c, a.repeat)
        if a.markdown:
            Path(a.markdown).write_text(table)
        else:
            print(table)
    return 0


if __name__ == "__main__":
    sys.exit(main())
