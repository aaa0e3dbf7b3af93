"""Files through one operation: over many files, in parallel processes or on a Dask cluster
(:func:`run`), or over one, here (:func:`run_file`) — one :class:`Result` per file. Every file
command of ``slerp`` (``inspect``, ``resample``, ``simplify``, ``convert``, ``positions``,
``report FILE``) runs through it, one file or a folder, with the options each operation
declares once (:mod:`slerp.batch.spec`).

>>> import pathlib, tempfile, slerp.batch
>>> d = pathlib.Path(tempfile.mkdtemp())
>>> row = "time,x,y,z,w" + chr(10) + "0,0,0,0,1" + chr(10) + "2,0,0,1,0" + chr(10)
>>> for name in ("a.csv", "b.csv"):
...     _ = (d / name).write_text(row)
>>> for r in slerp.batch.run("convert", [d], d / "json", jobs=1, format="json"):
...     print(r.input.name, r.status, r.output.relative_to(d).as_posix())
a.csv ok json/a.json
b.csv ok json/b.json
>>> import shutil; shutil.rmtree(d)

:func:`run` plans the outputs (:func:`plan`: the input tree below the inputs' common folder,
mirrored under the output folder), then runs each file's :class:`Task` — here with
``jobs=1``, in ``jobs`` spawned processes (:class:`concurrent.futures.ProcessPoolExecutor`),
or on a Dask cluster with ``client=`` (:mod:`slerp.batch.cluster`; the ``dask`` extra) — and
gathers the results in input order. A task reads its input with :func:`slerp.io.read` and
applies the :class:`Operation` with its writes captured; the files it would write are checked
here against the inputs and every other output (:class:`slerp.batch.outputs.OutputPlan`) and
written in one transaction; whatever goes wrong with one file becomes its result's status and
message, never an exception that stops the others. :func:`totals` and :func:`exit_code` sum
a run up as the command line does.

The built-in operations (:data:`OPERATIONS`) make exactly the one-file commands' library calls
(:mod:`slerp.batch.operations`); another per-file operation plugs in as an
:class:`Operation` of a module-level function ``apply(doc, out, **options) -> Outcome``.
"""

from slerp.batch.model import (
    STATUSES,
    ErrorUnit,
    Operation,
    Outcome,
    Result,
    Status,
    Task,
    Totals,
    exit_code,
    totals,
)
from slerp.batch.operations import OPERATIONS, register
from slerp.batch.runner import Plan, excluded, plan, plan_file, run, run_file
from slerp.batch.spec import Option, Spec

__all__ = [
    "OPERATIONS",
    "STATUSES",
    "ErrorUnit",
    "Operation",
    "Option",
    "Outcome",
    "Plan",
    "Result",
    "Spec",
    "Status",
    "Task",
    "Totals",
    "excluded",
    "exit_code",
    "plan",
    "plan_file",
    "register",
    "run",
    "run_file",
    "totals",
]
