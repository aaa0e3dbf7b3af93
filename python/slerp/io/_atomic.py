"""Atomic writes of one file or of several together (a ``.gltf`` and its ``.bin``), and the
recovery of writes that were killed midway — which trusts nothing it did not write.

**A write.** A :class:`Transaction` works per folder of its targets. In each folder it first
creates an *owner file* ``.slerp-<id>.lock`` (who is writing: see *Liveness* below) and holds
an advisory lock (``fcntl.flock``) on it until the end; then a journal lists the folder's
targets by *name* only: ``.slerp-<id>.prepare`` in the first target's folder (the *primary*,
which also lists the other folders), ``.slerp-<id>.member`` in each other folder (naming the
primary). Each file's bytes go to a temporary ``.<name>.slerp-<id>.tmp`` next to its target
(mode as the target has, or ``0666 & ~umask`` for a new file, like any other file the user
writes) and are flushed to disk. Only when all are complete is the primary journal renamed
``.slerp-<id>.journal`` (the commit point: the member journals and it now record, per target,
whether it existed and the identity — device, inode, size, mtime — of the old file and of the
temporary); each target that exists is hard-linked to ``.<name>.slerp-<id>.bak`` and the
temporaries are renamed into place (``os.replace``). Then the temporaries, backups, journals
and owner files are removed.

Any failure before the commit point removes the temporaries and leaves every target as it
was; a failure while renaming puts the old targets back from their backups (and removes new
ones; the primary journal says ``.rollback`` meanwhile) — all files or none.

**Recovery runs on writes only.** A process killed in the middle (SIGKILL, power loss) leaves
its files. The next transaction that writes into a folder first recovers the dead writers'
transactions found there (:func:`recover`): a prepared write is removed, a committed one is
completed, a rolling-back one is undone — in every folder of that transaction — so that no
temporary survives and the targets are all old or all new. A *read* never deletes or renames
anything: :func:`refuse_unfinished` only looks, and refuses (a :class:`FormatError` saying
that the next write into the folder finishes it) a file that a dead writer left part old, part
new; reads of files with only prepared (uncommitted) leftovers go ahead, their targets are the
old ones.

**Nothing it did not write.** A folder's journals come from anyone who could put files there
(an archive, a shared folder), so recovery acts on a journal only when everything in it is
what slerp itself makes: the format and its transaction id; targets given as plain names in
the journal's own folder (no separator, not ``.`` or ``..``, not one of the transaction's own
files), whose temporary and backup are derived here from the name and the id — paths inside a
journal are never used; the other folders only as the ones whose own journals name this one
back; an owner file whose writer is judged dead (below). At the commit point a target is
replaced only if it is still the very file the journal recorded (same identity) and the
temporary is still the one written; a file someone else wrote since (another process, another
host's rerun) is left as it is. Whatever does not pass is left alone and reported once per
process as a :class:`FormatWarning` naming the journal and why (writers that are alive, or on
another machine, are left alone silently).

**Liveness.** A bare PID says little: PIDs are reused, another PID namespace (a container,
where PID 1 always "lives") or another host sharing the folder (a Dask worker) has its own.
The owner file records the host name, ``/etc/machine-id``, the kernel's boot id
(``/proc/sys/kernel/random/boot_id``), the PID namespace (``/proc/self/ns/pid``), the PID and
its start time (``/proc/<pid>/stat`` field 22), and whether the writer holds the lock. A
writer is judged *dead* when

* its boot id is this kernel's (one kernel: any PID namespace, any container on this host),
  and either its lock can be taken now — the kernel releases a ``flock`` when the process
  ends, however it ends, and sees it from every namespace — or, where the file system has no
  ``flock``, its PID namespace is this process's and no process with that PID and start time
  exists; or
* its boot id is another one but its machine id and host name are this machine's: it ran
  before this machine last booted (the power-loss case).

Anything else — another host (another boot id), a writer in another namespace without a lock,
a record that cannot be read, a system without a boot id where the host name differs — is
*not* judged dead, and its files are never touched: a lock alone is not trusted across hosts,
where a network file system may keep ``flock`` local to each client. Machines without
``/proc`` (macOS) use the host name for "same kernel" and the lock; without ``fcntl``
(Windows) no writer is judged dead, and leftovers stay until removed by hand.
"""

from __future__ import annotations

import contextlib
import contextvars
import json
import os
import re
import secrets
import shutil
import socket
import sys
import time
import warnings
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, cast

from slerp.io._model import FormatError, FormatWarning

if sys.platform != "win32":
    import fcntl

_PREFIX = ".slerp-"
#: the format of the journals and owner files this module writes
_VERSION = 2
#: a transaction's own files: .slerp-<pid>-<hex>.<state>, or a journal's temporary (-tmp)
_JOURNAL = re.compile(
    r"\.slerp-(?P<id>[0-9]+-[0-9a-f]{8,32})"
    r"\.(?P<state>prepare|journal|rollback|member|lock)(?P<tmp>-tmp)?"
)
_PRIMARY = ("prepare", "journal", "rollback")
_RANK = {"prepare": 0, "journal": 1, "rollback": 2}


def _umask() -> int:
    m = os.umask(0)
    os.umask(m)
    return m


def _fsync_dir(d: Path) -> None:
    with contextlib.suppress(OSError):
        fd = os.open(d, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)


def _write_file(path: Path, data: bytes, mode: int) -> None:
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_BINARY", 0), 0o600)
    try:
        with contextlib.suppress(OSError):
            os.fchmod(fd, mode)
        view = memoryview(data)
        while view:
            n = os.write(fd, view)
            view = view[n:]
        os.fsync(fd)
    finally:
        os.close(fd)


# --- who is writing ---------------------------------------------------------------------------


def _read_text(path: str) -> str:
    try:
        with open(path, encoding="ascii", errors="replace") as f:
            return f.read(200).strip()
    except OSError:
        return ""


def _start_time(pid: int) -> int | None:
    """Field 22 of ``/proc/<pid>/stat`` (the start time in clock ticks since boot), or None
    when there is no such process (or no ``/proc``)."""
    try:
        with open(f"/proc/{pid}/stat", "rb") as f:
            stat = f.read()
    except OSError:
        return None
    try:  # the command name (field 2) is in parentheses and may hold spaces and ')'
        return int(stat[stat.rindex(b")") + 2 :].split()[19])
    except (ValueError, IndexError):
        return None


def _pid_namespace() -> str:
    try:
        return os.readlink("/proc/self/ns/pid")
    except OSError:
        return ""


@dataclass(frozen=True)
class Owner:
    """Who writes a transaction (see the module's text, *Liveness*)."""

    host: str
    machine: str
    boot: str
    pidns: str
    pid: int
    start: int | None
    lock: bool = False

    def record(self) -> dict[str, Any]:
        return {
            "host": self.host,
            "machine": self.machine,
            "boot": self.boot,
            "pidns": self.pidns,
            "pid": self.pid,
            "start": self.start,
            "lock": self.lock,
        }

    @staticmethod
    def parse(x: Any) -> Owner | None:
        if not isinstance(x, dict):
            return None
        strs = [x.get(k) for k in ("host", "machine", "boot", "pidns")]
        pid, start, lock = x.get("pid"), x.get("start"), x.get("lock")
        if not all(isinstance(s, str) for s in strs):
            return None
        if not isinstance(pid, int) or isinstance(pid, bool) or pid < 0:
            return None
        if start is not None and (not isinstance(start, int) or isinstance(start, bool)):
            return None
        if not isinstance(lock, bool):
            return None
        host, machine, boot, pidns = (str(s) for s in strs)
        return Owner(host, machine, boot, pidns, pid, start, lock)


_me: dict[int, Owner] = {}  # by PID: a forked child is another process
#: the transactions in progress in this process (never judged dead, whatever a lock says)
_LIVE: set[str] = set()


def this_process() -> Owner:
    """This process's identity (``lock`` False: set by the writer once it holds its lock)."""
    pid = os.getpid()
    if pid not in _me:
        machine = _read_text("/etc/machine-id") or _read_text("/var/lib/dbus/machine-id")
        _me.clear()
        _me[pid] = Owner(
            host=socket.gethostname(),
            machine=machine,
            boot=_read_text("/proc/sys/kernel/random/boot_id"),
            pidns=_pid_namespace(),
            pid=pid,
            start=_start_time(pid),
        )
    return _me[pid]


_DEAD, _ALIVE, _FOREIGN = "dead", "alive", "foreign"


def _try_lock(path: Path) -> int | str:
    """An fd holding the exclusive lock of ``path`` (the writer is gone), ``"busy"`` (held),
    or ``"none"`` (no lock to be had: no fcntl, no file, a file system without flock)."""
    if sys.platform == "win32":  # pragma: no cover - no flock
        return "none"
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0))
    except OSError:
        return "none"
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        os.close(fd)
        return "busy"
    except OSError:
        os.close(fd)
        return "none"
    return fd


def _judge(owner: Owner, lock_path: Path, me: Owner) -> tuple[str, int | None]:
    """``(verdict, fd)``: whether ``owner``'s writer is dead, alive, or not ours to judge;
    ``fd`` holds its lock when it was taken (the caller closes it)."""
    if owner.boot and me.boot:
        same_kernel = owner.boot == me.boot
    else:
        same_kernel = not owner.boot and not me.boot and owner.host == me.host
    if not same_kernel:
        earlier_boot = (
            bool(owner.boot and me.boot and owner.machine)
            and owner.machine == me.machine
            and owner.host == me.host
        )
        return (_DEAD, None) if earlier_boot else (_FOREIGN, None)
    if owner.pidns == me.pidns and owner.pid == me.pid and owner.start == me.start:
        return _ALIVE, None  # this very process (a lock emulated per process would not say)
    if owner.lock:
        got = _try_lock(lock_path)
        if got == "busy":
            return _ALIVE, None
        if isinstance(got, int):
            return _DEAD, got
    # no lock to go by: the PID and its start time, in this PID namespace only
    if not (owner.pidns and owner.pidns == me.pidns):
        return _FOREIGN, None
    start = _start_time(owner.pid)
    if start is None or (owner.start is not None and start != owner.start):
        return _DEAD, None
    return _ALIVE, None


# --- the files of one transaction in one folder --------------------------------------------------


def _identity(path: Path) -> list[int] | None:
    try:
        st = os.lstat(path)
    except OSError:
        return None
    return [st.st_dev, st.st_ino, st.st_size, st.st_mtime_ns]


def _tmp_name(name: str, tid: str) -> str:
    return f".{name}{_PREFIX}{tid}.tmp"


def _bak_name(name: str, tid: str) -> str:
    return f".{name}{_PREFIX}{tid}.bak"


def _own_file(folder: Path, tid: str, state: str) -> Path:
    return folder / f"{_PREFIX}{tid}.{state}"


@dataclass
class Entry:
    """One target of a transaction, by name in its folder."""

    name: str
    existed: bool = False
    old: list[int] | None = None  # the target's identity at the commit point
    new: list[int] | None = None  # the temporary's identity at the commit point

    def record(self) -> dict[str, Any]:
        return {"name": self.name, "existed": self.existed, "old": self.old, "new": self.new}


def _bad_name(name: Any, tid: str) -> str | None:
    if not isinstance(name, str):
        return f"a target name that is not a string ({name!r})"
    if name in ("", ".", "..") or "/" in name or "\\" in name or "\0" in name:
        return f"the target {name!r}, which is not a file name in the journal's folder"
    m = _JOURNAL.fullmatch(name)
    if m is not None and m.group("id") == tid:
        return f"the target {name!r}, one of the transaction's own files"
    if name in (_tmp_name(name, tid), _bak_name(name, tid)):  # pragma: no cover - impossible
        return f"the target {name!r}, one of the transaction's own files"
    return None


def _ident(x: Any) -> list[int] | None | str:
    if x is None:
        return None
    if (
        isinstance(x, list)
        and len(x) == 4
        and all(isinstance(v, int) and not isinstance(v, bool) for v in x)
    ):
        return [int(v) for v in x]
    return "bad"


@dataclass
class Journal:
    """A journal as read from its folder, checked (see the module's text)."""

    folder: Path
    tid: str
    state: str  # prepare | journal | rollback | member
    entries: list[Entry]
    members: list[str] = field(default_factory=list)  # primary: the other folders
    primary: str = ""  # member: the primary's folder


def _load(folder: Path, tid: str, state: str) -> Journal | str:
    """The journal ``.slerp-<tid>.<state>`` of ``folder``, or why it is not one to act on."""
    try:
        raw = _own_file(folder, tid, state).read_bytes()
    except FileNotFoundError:
        return "missing"
    except OSError as e:
        return f"it cannot be read ({e.strerror})"
    try:
        j = json.loads(raw.decode("utf-8"))
    except (UnicodeDecodeError, ValueError):
        return "it is not JSON"
    if not isinstance(j, dict) or j.get("slerp-journal") != _VERSION:
        return "it is not in the journal format of this version of slerp"
    if j.get("id") != tid:
        return "its transaction id is not its file name's"
    raw_entries = j.get("entries")
    if not isinstance(raw_entries, list):
        return "it lists no entries"
    entries = []
    for x in raw_entries:
        if not isinstance(x, dict) or set(x) != {"name", "existed", "old", "new"}:
            return "an entry is not in the journal format"
        why = _bad_name(x["name"], tid)
        if why is not None:
            return f"it names {why}"
        old, new = _ident(x["old"]), _ident(x["new"])
        if not isinstance(x["existed"], bool) or isinstance(old, str) or isinstance(new, str):
            return "an entry is not in the journal format"
        entries.append(Entry(x["name"], x["existed"], old, new))
    if len({e.name for e in entries}) != len(entries):
        return "it names one target twice"
    members, primary = j.get("members", []), j.get("primary", "")
    if state == "member":
        if not isinstance(primary, str) or not os.path.isabs(primary):
            return "a member journal without its primary folder"
    elif not isinstance(members, list) or not all(
        isinstance(m, str) and os.path.isabs(m) for m in members
    ):
        return "its other folders are not absolute paths"
    return Journal(folder, tid, state, entries, list(members), primary)


#: an owner file without its record: being made (the record follows the lock at once), or
#: its writer died in between
_UNWRITTEN = "its owner file is empty or cut short"
#: an owner file left that long without its record is an orphan (when its lock can be had)
_ORPHAN_AGE = 10.0


def _load_owner(folder: Path, tid: str) -> Owner | str:
    try:
        raw = _own_file(folder, tid, "lock").read_bytes()
    except FileNotFoundError:
        return "it has no owner file (.lock)"
    except OSError as e:
        return f"its owner file cannot be read ({e.strerror})"
    try:
        j = json.loads(raw.decode("utf-8"))
    except (UnicodeDecodeError, ValueError):
        return _UNWRITTEN
    owner = Owner.parse(j.get("owner")) if isinstance(j, dict) else None
    if owner is None or not isinstance(j, dict) or j.get("slerp-journal") != _VERSION:
        return "its owner file is not in the format of this version of slerp"
    if j.get("id") != tid:
        return "its owner file's transaction id is not its file name's"
    return owner


def _same_folder(a: str | Path, b: str | Path) -> bool:
    try:
        return os.path.samefile(a, b)
    except OSError:
        return False


_reported: set[tuple[str, str]] = set()


def _report(folder: Path, tid: str, why: str) -> None:
    key = (str(folder), tid)
    if key in _reported:
        return
    _reported.add(key)
    warnings.warn(
        FormatWarning(
            f"{folder / f'{_PREFIX}{tid}.*'}: a leftover slerp journal left alone: {why}; "
            f"remove its .slerp-{tid}.* files by hand if no slerp write is running"
        ),
        stacklevel=4,
    )


@dataclass
class _Plan:
    """A dead writer's transaction, checked in all its folders: the primary's decision."""

    decision: str  # prepare | journal | rollback
    journals: list[Journal]  # primary first


def _plan(primary: Path, tid: str) -> _Plan | str:
    """The transaction ``tid`` whose primary journal is in ``primary``, checked in every
    folder it names, or why not."""
    states = [s for s in _PRIMARY if _own_file(primary, tid, s).exists()]
    if not states:
        return "its primary journal is missing"
    decision = max(states, key=_RANK.__getitem__)
    pj = _load(primary, tid, decision)
    if isinstance(pj, str):
        return pj
    journals = [pj]
    for m in pj.members:
        if _same_folder(m, primary):
            return "it names its own folder as another one"
        mj = _load(Path(m), tid, "member")
        if mj == "missing":
            continue  # the writer never got that far there
        if isinstance(mj, str):
            return f"its journal in {m}: {mj}"
        if not _same_folder(mj.primary, primary):
            return f"its journal in {m} names another primary folder"
        mo, po = _load_owner(Path(m), tid), _load_owner(primary, tid)
        if (
            isinstance(mo, Owner)
            and isinstance(po, Owner)
            and mo.record() | {"lock": 0} != po.record() | {"lock": 0}
        ):
            return f"its journal in {m} has another owner"
        journals.append(mj)
    return _Plan(decision, journals)


# --- acting on a dead writer's transaction ----------------------------------------------------


def _unlink(p: Path) -> None:
    with contextlib.suppress(FileNotFoundError):
        os.unlink(p)


def _act(j: Journal, decision: str) -> tuple[list[str], bool]:
    """Finish (``journal``) or undo (``prepare``, ``rollback``) the entries of one folder.
    Returns what was not done, and why; and whether an entry was left alone altogether (then
    the journal stays too)."""
    left, alone = [], False
    for e in j.entries:
        target = j.folder / e.name
        tmp, bak = j.folder / _tmp_name(e.name, j.tid), j.folder / _bak_name(e.name, j.tid)
        now_tmp, now_target = _identity(tmp), _identity(target)
        if decision == "prepare":  # before the commit point: no target was touched
            _unlink(tmp)
            _unlink(bak)
            continue
        if now_tmp is not None and now_tmp != e.new:
            left.append(f"{tmp.name} is not the temporary the journal recorded")
            alone = True
            continue
        if decision == "journal":  # complete it: the new file in place
            if now_tmp is not None:
                if now_target == e.old:  # still the old file (or, new, still absent)
                    os.replace(tmp, target)
                else:  # someone wrote the target since: theirs stays
                    left.append(f"{e.name} changed since the write (kept as it is)")
                    _unlink(tmp)
            _unlink(bak)
        else:  # rollback: the old file back
            if now_tmp is not None:  # never renamed
                _unlink(tmp)
            elif now_target is not None and now_target == e.new:
                if e.existed and _identity(bak) is not None:
                    os.replace(bak, target)
                elif not e.existed:
                    _unlink(target)
                else:
                    left.append(f"{e.name}: its backup {bak.name} is missing")
            elif now_target != e.old:
                left.append(f"{e.name} changed since the write (kept as it is)")
            _unlink(bak)
    return left, alone


def _remove_own(folder: Path, tid: str, states: tuple[str, ...]) -> None:
    for s in states:
        _unlink(_own_file(folder, tid, s))
        _unlink(folder / f"{_PREFIX}{tid}.{s}-tmp")


def _recover_transaction(primary: Path, tid: str, me: Owner) -> None:
    """Recover the transaction ``tid`` (primary journal in ``primary``) if its writer died."""
    first = _plan(primary, tid)
    if isinstance(first, str):
        if first != "its primary journal is missing":  # (finished since the folder was listed)
            _report(primary, tid, first)
        return
    owner = _load_owner(primary, tid)
    if isinstance(owner, str):  # (a journal is written after its owner's record)
        _report(primary, tid, owner)
        return
    verdict, fd = _judge(owner, _own_file(primary, tid, "lock"), me)
    if verdict != _DEAD:
        return
    try:
        plan = _plan(primary, tid)  # read again under the lock: the writer may have finished
        if plan == "its primary journal is missing":  # it did, or died removing its files
            _remove_own(primary, tid, (*_PRIMARY, "lock"))
            return
        if isinstance(plan, str):
            _report(primary, tid, plan)
            return
        left, alone = [], False
        for j in plan.journals[1:] + plan.journals[:1]:  # the primary's record last
            notes, untouched = _act(j, plan.decision)
            left += notes
            alone = alone or untouched
        if left:
            _report(primary, tid, "; ".join(left))
        if alone:  # its journals and files stay as they are
            return
        for j in plan.journals[1:]:
            _remove_own(j.folder, tid, ("member", "lock"))
        _remove_own(primary, tid, (*_PRIMARY, "lock"))
        _fsync_dir(primary)
    except OSError:
        return  # left for a later write (a folder not writable now, ...)
    finally:
        if fd is not None:
            os.close(fd)


def _transactions(folder: Path) -> dict[str, set[str]]:
    """The transaction ids with files in ``folder``, and their states (``-tmp`` included as
    ``<state>-tmp``)."""
    try:
        names = os.listdir(folder)
    except OSError:
        return {}
    out: dict[str, set[str]] = {}
    for name in names:
        if not name.startswith(_PREFIX):
            continue
        m = _JOURNAL.fullmatch(name)
        if m is not None:
            out.setdefault(m.group("id"), set()).add(m.group("state") + (m.group("tmp") or ""))
    return out


def recover(folder: Path) -> None:
    """Finish or undo the transactions with files in ``folder`` whose writer died (see the
    module's text): run at the start of every write into ``folder``, never by a read."""
    folder = Path(os.path.abspath(folder if str(folder) else "."))
    me = this_process()
    for tid, states in _transactions(folder).items():
        if tid in _LIVE:
            continue
        if states & set(_PRIMARY):
            _recover_transaction(folder, tid, me)
        elif "member" in states:
            mj = _load(folder, tid, "member")
            if isinstance(mj, str):
                _report(folder, tid, mj)
                continue
            primary = Path(mj.primary)
            if _transactions(primary).get(tid, set()) & set(_PRIMARY):
                _recover_transaction(primary, tid, me)
            else:
                _report(folder, tid, f"its primary folder {primary} has no journal of it")
        elif "lock" in states:  # an owner file alone: the writer died before its journal
            _orphan_owner(folder, tid, me)  # or after removing it


def _orphan_owner(folder: Path, tid: str, me: Owner) -> None:
    """Remove the owner file (and journal temporaries) of a dead writer that has no journal
    in ``folder``; one without its record only when its lock can be had and it is old."""
    lock = _own_file(folder, tid, "lock")
    owner = _load_owner(folder, tid)
    if isinstance(owner, Owner):
        verdict, fd = _judge(owner, lock, me)
    elif owner == _UNWRITTEN:
        got = _try_lock(lock)
        fd = got if isinstance(got, int) else None
        try:
            old = time.time() - os.lstat(lock).st_mtime > _ORPHAN_AGE
        except OSError:
            old = False
        verdict = _DEAD if fd is not None and old else _ALIVE
    else:
        return
    try:
        if verdict == _DEAD:
            with contextlib.suppress(OSError):
                _remove_own(folder, tid, (*_PRIMARY, "member", "lock"))
    finally:
        if fd is not None:
            os.close(fd)


def refuse_unfinished(path: Path) -> None:
    """Raise :class:`FormatError` when ``path`` is part of a write whose writer died after its
    commit point and that is not finished (some of its files are new, some old). Only looks:
    nothing is renamed or removed (recovery is the next write's)."""
    p = Path(path)
    folder = Path(os.path.abspath(p.parent if str(p.parent) else "."))
    me = None
    for tid, states in _transactions(folder).items():
        primary = folder
        if not states & {"journal", "rollback"}:
            if "member" not in states:
                continue
            mj = _load(folder, tid, "member")
            if isinstance(mj, str):
                continue
            primary = Path(mj.primary)
        plan = _plan(primary, tid)
        if isinstance(plan, str) or plan.decision == "prepare":
            continue
        if not any(
            _same_folder(j.folder, folder) and any(e.name == p.name for e in j.entries)
            for j in plan.journals
        ):
            continue
        owner = _load_owner(primary, tid)
        if not isinstance(owner, Owner):
            continue
        me = me or this_process()
        verdict, fd = _judge(owner, _own_file(primary, tid, "lock"), me)
        if fd is not None:
            os.close(fd)
        if verdict != _DEAD or not any(_pending(j, plan.decision) for j in plan.journals):
            continue
        what = "finished" if plan.decision == "journal" else "undone"
        raise FormatError(
            f"an interrupted slerp write (process {owner.pid} on {owner.host}, no longer "
            f"running) left this file and the others it wrote together part old, part new; "
            f"the next slerp write into {primary} has it {what} first",
            p,
        )


def _pending(j: Journal, decision: str) -> bool:
    """Whether a dead writer's committed entries in ``j`` still need recovery."""
    for e in j.entries:
        tmp = _identity(j.folder / _tmp_name(e.name, j.tid))
        target = _identity(j.folder / e.name)
        if decision == "journal" and tmp is not None and tmp == e.new and target == e.old:
            return True
        if decision == "rollback" and tmp is None and target is not None and target == e.new:
            return True
    return False


# --- the writer ----------------------------------------------------------------------------------


@dataclass
class _Folder:
    path: Path
    lock_fd: int
    entries: list[Entry] = field(default_factory=list)
    journal: Path | None = None  # its current journal file


class Transaction:
    """Files to write together: :meth:`add` stages bytes in a temporary file next to the
    target; :meth:`commit` renames them all into place; :meth:`abort` removes them."""

    def __init__(self) -> None:
        self.id = f"{os.getpid()}-{secrets.token_hex(8)}"
        self._folders: dict[Path, _Folder] = {}  # the first is the primary
        self._owner: Owner | None = None
        self.written: list[Path] = []

    # -- the files of one folder --

    def _open_folder(self, d: Path) -> _Folder:
        """Recover ``d``, then make this transaction's owner file there and hold its lock."""
        recover(d)
        if self._owner is None:
            self._owner = this_process()
        _LIVE.add(self.id)
        lock = _own_file(d, self.id, "lock")
        # readable by all: another user's write into this folder can test the lock
        fd = os.open(lock, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
        locked = False
        if sys.platform != "win32":
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
                locked = True
            except OSError:  # a file system without flock: the PID and start time only
                locked = False
        owner = Owner(**{**self._owner.record(), "lock": locked})
        try:
            body = {"slerp-journal": _VERSION, "id": self.id, "owner": owner.record()}
            view = memoryview(json.dumps(body).encode("utf-8"))
            while view:
                view = view[os.write(fd, view) :]
            os.fsync(fd)
        except BaseException:
            os.close(fd)
            _unlink(lock)
            raise
        f = _Folder(d, fd)
        self._folders[d] = f
        return f

    def _write_journal(self, f: _Folder, state: str) -> None:
        primary = next(iter(self._folders))
        body: dict[str, Any] = {
            "slerp-journal": _VERSION,
            "id": self.id,
            "entries": [e.record() for e in f.entries],
        }
        if f.path == primary:
            body["members"] = [str(p) for p in self._folders if p != primary]
        else:
            body["primary"] = str(primary)
        new = _own_file(f.path, self.id, state)
        tmp = f.path / f"{_PREFIX}{self.id}.{state}-tmp"
        _write_file(tmp, json.dumps(body).encode("utf-8"), 0o600)
        os.replace(tmp, new)
        if f.journal is not None and f.journal != new:
            _unlink(f.journal)
        f.journal = new
        _fsync_dir(f.path)

    def _primary(self) -> _Folder:
        return next(iter(self._folders.values()))

    def add(self, path: Path, data: bytes) -> None:
        path = Path(path)
        d = Path(os.path.abspath(path.parent if str(path.parent) else "."))
        try:
            f = self._folders.get(d)
            if f is None:
                f = self._open_folder(d)
                if len(self._folders) > 1:  # the primary lists it before it holds anything
                    self._write_journal(self._primary(), "prepare")
            if any(e.name == path.name for e in f.entries):
                raise ValueError(f"{path} is written twice in one transaction")
            f.entries.append(Entry(path.name))
            self._write_journal(f, "prepare" if f is self._primary() else "member")
            st = (d / path.name).stat() if (d / path.name).exists() else None
            mode = (st.st_mode & 0o7777) if st is not None else (0o666 & ~_umask())
            _write_file(d / _tmp_name(path.name, self.id), data, mode)
        except OSError as err:  # name the file the user asked for, not the temporary one
            self.abort()
            raise OSError(err.errno, err.strerror, str(path)) from None
        except BaseException:
            self.abort()
            raise

    def _staged(self) -> Iterator[tuple[_Folder, Entry, Path, Path, Path]]:
        for f in self._folders.values():
            for e in f.entries:
                yield (
                    f,
                    e,
                    f.path / e.name,
                    f.path / _tmp_name(e.name, self.id),
                    f.path / _bak_name(e.name, self.id),
                )

    def commit(self) -> None:
        if not self._folders:
            return
        try:
            for _, e, target, tmp, _ in self._staged():
                e.existed = os.path.lexists(target)
                e.old, e.new = _identity(target), _identity(tmp)
            for f in list(self._folders.values())[1:]:
                self._write_journal(f, "member")
            self._write_journal(self._primary(), "journal")  # the commit point
        except BaseException:
            self.abort()
            raise
        try:
            for _, e, target, _, bak in self._staged():
                if e.existed:
                    _backup(target, bak)
            for _, _, target, tmp, _ in self._staged():
                try:
                    os.replace(tmp, target)
                except OSError as err:
                    raise OSError(err.errno, err.strerror, str(target)) from None
        except BaseException:
            self._write_journal(self._primary(), "rollback")
            self._roll_back()
            self._finish()
            raise
        for f in self._folders.values():
            _fsync_dir(f.path)
        self.written = [target for _, _, target, _, _ in self._staged()]
        for _, _, _, tmp, bak in self._staged():
            _unlink(tmp)
            _unlink(bak)
        self._finish()

    def _roll_back(self) -> None:
        """Every target as it was: old ones back from their backups, new ones removed."""
        for _, e, target, tmp, bak in self._staged():
            if os.path.lexists(tmp):  # never renamed
                os.unlink(tmp)
                if e.existed:
                    _unlink(bak)
            elif e.existed:
                if os.path.lexists(bak):
                    os.replace(bak, target)
            else:
                _unlink(target)

    def _finish(self) -> None:
        """Remove the journals (the other folders' first), then the owner files."""
        folders = list(self._folders.values())
        for f in folders[1:] + folders[:1]:
            if f.journal is not None:
                _unlink(f.journal)
                f.journal = None
        for f in folders:
            _unlink(_own_file(f.path, self.id, "lock"))
            os.close(f.lock_fd)
        self._folders = {}
        _LIVE.discard(self.id)

    def abort(self) -> None:
        for _, _, _, tmp, bak in self._staged():
            _unlink(tmp)
            _unlink(bak)
        self._finish()


def _backup(target: Path, bak: Path) -> None:
    """``bak``: the old ``target`` — a hard link, or a copy where links are not supported."""
    try:
        os.link(target, bak, follow_symlinks=False)
    except OSError:
        shutil.copy2(target, bak, follow_symlinks=False)


class _Recorder:
    """A transaction that records its files instead of writing them (see :func:`capture`):
    they join the capture when it commits, so a write that fails midway records nothing."""

    def __init__(self, into: list[tuple[Path, bytes]]) -> None:
        self._into = into
        self._files: list[tuple[Path, bytes]] = []
        self.written: list[Path] = []

    def add(self, path: Path, data: bytes) -> None:
        p = Path(path)
        self._files.append((p, bytes(data)))
        self.written.append(p)

    def commit(self) -> None:
        self._into.extend(self._files)
        self._files = []


_CAPTURE: contextvars.ContextVar[list[tuple[Path, bytes]] | None] = contextvars.ContextVar(
    "slerp_io_capture", default=None
)


def capturing() -> _Recorder | None:
    """The recorder a write made now must use instead of writing (:func:`capture`), or None.
    :func:`transaction` asks it."""
    into = _CAPTURE.get()
    return None if into is None else _Recorder(into)


@contextlib.contextmanager
def capture() -> Iterator[list[tuple[Path, bytes]]]:
    """Inside ``with capture() as files:``, every write of :mod:`slerp.io` in this thread
    (:func:`slerp.io.write`, :func:`slerp.io.write_positions`, :func:`slerp.io.transaction`)
    records its files, ``(path, bytes)`` in the order they would be written, in ``files``
    instead of writing them; the writers return the paths as if written. Nothing on disk
    changes (but for a companion's folder a writer may create). The batch runner
    (:mod:`slerp.batch`) runs each file's operation so, checks every file it would write
    (:class:`slerp.batch.outputs.OutputPlan`) and only then writes them, in one transaction.

    >>> import os, tempfile, numpy as np, slerp.io
    >>> t = slerp.io.RotationTrack("hip", [0.0, 1.0], np.array([[0, 0, 0, 1.0]] * 2))
    >>> d = tempfile.mkdtemp()
    >>> with capture() as files:
    ...     written = slerp.io.write(os.path.join(d, "hip.json"), [t])
    >>> [p.name for p in written], [p.name for p, _ in files], os.listdir(d)
    (['hip.json'], ['hip.json'], [])
    >>> os.rmdir(d)
    """
    files: list[tuple[Path, bytes]] = []
    token = _CAPTURE.set(files)
    try:
        yield files
    finally:
        _CAPTURE.reset(token)


@contextlib.contextmanager
def transaction() -> Iterator[Transaction]:
    """``with transaction() as tx: tx.add(path, data)`` — all files land, or none."""
    if (rec := capturing()) is not None:  # record the files instead of writing them
        yield cast(Transaction, rec)
        rec.commit()
        return
    tx = Transaction()
    try:
        yield tx
    except BaseException:
        tx.abort()
        raise
    tx.commit()


def write_atomic(path: Path, data: bytes) -> None:
    """One file, atomically, with the mode a plain write would give it."""
    with transaction() as tx:
        tx.add(Path(path), data)


__all__ = ["Owner", "Transaction", "recover", "refuse_unfinished", "transaction", "write_atomic"]
