"""How long ``import slerp`` takes, beside numpy alone and the peers (issue 17: target 0.15 s).

Each row is the median over fresh interpreters (``python -c``) of ``import numpy`` followed by
the row's import, timed inside the child (interpreter start-up is not counted): in total and
beyond numpy (the two timed in the same process), as wall time (``time.perf_counter``) and as
CPU time of the process (``time.process_time``, which a loaded machine disturbs less).
Run by ``make bench`` (appended to bench/RESULTS.md), or alone:
``python bench/import_time.py [--runs N] [--markdown FILE]``.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time

#: (label, import statement); each runs in its own fresh interpreter, after ``import numpy``.
ROWS = [
    ("numpy", "pass"),
    ("slerp", "import slerp"),
    ("slerp + slerp.io", "import slerp, slerp.io"),
    ("slerp.report (matplotlib)", "import slerp.report"),
    ("scipy.spatial.transform", "import scipy.spatial.transform"),
    ("quaternion (numpy-quaternion)", "import quaternion"),
]

# numpy first, timed apart, so that each row's own share is measured in the same process
CHILD = (
    "import time\n"
    "t0, c0 = time.perf_counter(), time.process_time()\n"
    "import numpy\n"
    "t1, c1 = time.perf_counter(), time.process_time()\n"
    "{stmt}\n"
    "t2, c2 = time.perf_counter(), time.process_time()\n"
    "print(t2 - t0, t2 - t1, c2 - c0, c2 - c1)"
)

# bytecode caches written by the warm-up run and read by the timed ones, as an installed
# package has them (pip compiles on install); PYTHONDONTWRITEBYTECODE would time the compiler
ENV = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}

#: (total wall, own wall, total CPU, own CPU) seconds; "own" is beyond ``import numpy``.
Timing = tuple[float, float, float, float]


def once(stmt: str) -> Timing | None:
    r = subprocess.run(
        [sys.executable, "-c", CHILD.format(stmt=stmt)], capture_output=True, text=True, env=ENV
    )
    if r.returncode != 0:
        return None
    a, b, c, d = (float(x) for x in r.stdout.split())
    return a, b, c, d


def measure(runs: int) -> list[tuple[str, Timing | None]]:
    out: list[tuple[str, Timing | None]] = []
    for label, stmt in ROWS:
        once(stmt)  # warm the file cache
        ok = [t for t in (once(stmt) for _ in range(runs)) if t is not None]
        if not ok:
            out.append((label, None))
            continue
        med = [statistics.median(t[i] for t in ok) for i in range(4)]
        out.append((label, (med[0], med[1], med[2], med[3])))
    return out


def render(rows: list[tuple[str, Timing | None]]) -> list[str]:
    lines = [
        "| import | wall, total | wall, beyond numpy | CPU, total | CPU, beyond numpy |",
        "|---|---|---|---|---|",
    ]
    for label, t in rows:
        if t is None:
            lines.append(f"| {label} | not installed | - | - | - |")
        else:
            lines.append(
                f"| {label} | {t[0] * 1e3:.0f} ms | {t[1] * 1e3:+.0f} ms "
                f"| {t[2] * 1e3:.0f} ms | {t[3] * 1e3:+.0f} ms |"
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
                "interpreters, each timing `import numpy` then the row's import "
                f"({time.strftime('%Y-%m-%d')}, "
                f"load average {os.getloadavg()[0]:.1f}).\n\n"
            )
            f.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
