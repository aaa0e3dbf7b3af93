"""How long ``import slerp`` takes, beside numpy alone and the peers (issue 17: target 0.15 s).

Each row is the median over fresh interpreters (``python -c``) of the import statement alone,
measured inside the child (interpreter start-up is not counted): wall time
(``time.perf_counter``) and CPU time of the process (``time.process_time``, which a loaded
machine disturbs less); ``import numpy`` is the floor every row includes. Run by ``make bench``
(appended to bench/RESULTS.md), or alone:
``python bench/import_time.py [--runs N] [--markdown FILE]``.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys

#: (label, import statement); each runs in its own fresh interpreter.
ROWS = [
    ("numpy (the floor)", "import numpy"),
    ("slerp", "import slerp"),
    ("slerp + slerp.io", "import slerp, slerp.io"),
    ("slerp.report (matplotlib)", "import slerp.report"),
    ("scipy.spatial.transform", "import scipy.spatial.transform"),
    ("quaternion (numpy-quaternion)", "import quaternion"),
]

CHILD = (
    "import time; t, c = time.perf_counter(), time.process_time(); {stmt}; "
    "print(time.perf_counter() - t, time.process_time() - c)"
)


Timing = tuple[float, float]  # (wall, CPU) seconds


def once(stmt: str) -> Timing | None:
    r = subprocess.run(
        [sys.executable, "-c", CHILD.format(stmt=stmt)], capture_output=True, text=True
    )
    if r.returncode != 0:
        return None
    wall, cpu = r.stdout.split()
    return float(wall), float(cpu)


def measure(runs: int) -> list[tuple[str, Timing | None]]:
    out: list[tuple[str, Timing | None]] = []
    for label, stmt in ROWS:
        once(stmt)  # warm the file cache
        ok = [t for t in (once(stmt) for _ in range(runs)) if t is not None]
        if not ok:
            out.append((label, None))
            continue
        out.append(
            (label, (statistics.median(w for w, _ in ok), statistics.median(c for _, c in ok)))
        )
    return out


def render(rows: list[tuple[str, Timing | None]]) -> list[str]:
    fw, fc = rows[0][1] or (0.0, 0.0)
    lines = [
        "| import | wall | beyond numpy | CPU | beyond numpy |",
        "|---|---|---|---|---|",
    ]
    for label, t in rows:
        if t is None:
            lines.append(f"| {label} | not installed | - | - | - |")
        else:
            w, c = t
            lines.append(
                f"| {label} | {w * 1e3:.0f} ms | {(w - fw) * 1e3:+.0f} ms "
                f"| {c * 1e3:.0f} ms | {(c - fc) * 1e3:+.0f} ms |"
            )
    return lines


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--runs", type=int, default=15, help="fresh interpreters per row")
    ap.add_argument("--markdown", help="append the table to this Markdown file")
    args = ap.parse_args()
    lines = render(measure(args.runs))
    print("\n".join(lines))
    if args.markdown:
        with open(args.markdown, "a") as f:
            f.write(
                f"\n## Import time\n\n`bench/import_time.py`: median of {args.runs} fresh "
                "interpreters, the import statement alone.\n\n"
            )
            f.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
