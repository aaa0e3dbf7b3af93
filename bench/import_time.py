"""How long ``import slerp`` takes, beside numpy alone and the peers (issue 17: target 0.15 s).

Each row is the median over fresh interpreters (``python -c``) of the wall time of the import
statement alone, measured inside the child with ``time.perf_counter`` (interpreter start-up is
not counted); ``import numpy`` is the floor every row includes. Run by ``make bench`` (appended
to bench/RESULTS.md), or alone: ``python bench/import_time.py [--runs N] [--markdown FILE]``.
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

CHILD = "import time; t = time.perf_counter(); {stmt}; print(time.perf_counter() - t)"


def once(stmt: str) -> float | None:
    r = subprocess.run(
        [sys.executable, "-c", CHILD.format(stmt=stmt)], capture_output=True, text=True
    )
    return float(r.stdout) if r.returncode == 0 else None


def measure(runs: int) -> list[tuple[str, float | None]]:
    out = []
    for label, stmt in ROWS:
        once(stmt)  # warm the file cache
        times = [once(stmt) for _ in range(runs)]
        ok = [t for t in times if t is not None]
        out.append((label, statistics.median(ok) if ok else None))
    return out


def render(rows: list[tuple[str, float | None]]) -> list[str]:
    floor = rows[0][1] or 0.0
    lines = ["| import | median time | beyond numpy |", "|---|---|---|"]
    for label, t in rows:
        if t is None:
            lines.append(f"| {label} | not installed | - |")
        else:
            lines.append(f"| {label} | {t * 1e3:.0f} ms | {(t - floor) * 1e3:+.0f} ms |")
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
