"""Containing student code: what the checker's child process may use, and cleaning up after it.

The child (:mod:`labs.exercises.runner`) runs in its own session and process group and,
before the student's code runs, calls :func:`enter` with the limits the parent chose:

- resource limits (``setrlimit``): address space, CPU seconds, processes, file size, open
  files (:data:`LIMITS`; measured needs below);
- a private temporary directory as the working directory, ``HOME`` and ``TMPDIR``;
- as root, the submissions' folder covered by an empty read-only tmpfs (the source comes
  on stdin), so a submission cannot read or run a classmate's;
- where the OS allows it, no network (a new network namespace: Linux as root, or an
  unprivileged user namespace) and, as root, a uid of its own (:data:`UID_BASE` + a slot)
  so that it cannot act as the grader's user, its process limit is its own, and every
  process it leaves behind can be killed by uid.

Elsewhere (not Linux, no user namespaces) the limits still hold, but the child runs as the
grader's user with the network: the checker limits resources, it is not a sandbox.

Measured on the project's machine (Linux, Python 3.11, numpy, scipy, MuJoCo 4.1, one BLAS
thread): importing numpy, scipy.special/integrate/optimize, mujoco and the lab catalog
peaks at 0.27 GiB of address space (0.35 GiB with three BLAS threads), 0.11 GiB resident,
6 open files; a whole worksheet run as a script (its simulations included) peaks at
0.16 GiB resident and takes 6-7 s. The limits below are several times those needs (the
address space more: see :class:`Limits`).
"""

from __future__ import annotations

import ctypes
import os
import signal
import subprocess
import sys
import threading
from dataclasses import asdict, dataclass

#: first uid given to a child when the grader runs as root (one per concurrent child)
UID_BASE = 61000
#: how many children may run at once with uids of their own (over every grader)
UID_SLOTS = 64
#: where a grader running as root leases its children's uids (one locked file per uid)
UID_LEASES = "/run/dynlab-uids"

_CLONE_NEWNS = 0x00020000
_CLONE_NEWUSER = 0x10000000
_CLONE_NEWNET = 0x40000000
_MS_RDONLY = 1
_MS_BIND = 4096
_MS_REC = 16384
_MS_PRIVATE = 1 << 18


@dataclass(frozen=True)
class Limits:
    #: address space, bytes. The imports (numpy, scipy, mujoco) peak at 0.27 GiB, but a
    #: notebook's simulation cells run MuJoCo's rollout on threads, each with its stack and
    #: a malloc arena reserved: at 1 GiB such a run died now and then in a failed allocation
    #: ("libc++abi: terminating", 1 to 2 runs of 6); at 2 GiB, with malloc's arenas held to
    #: two (MALLOC_ARENA_MAX in the child's environment), 8 of 8 passed. Still far below the
    #: 3 GiB a student's array was once allowed to touch.
    address_space: int = 2 << 30
    #: processes (threads count) of the child's uid: BLAS is held to one thread; a student
    #: may use a few; a fork bomb stops here
    processes: int = 32
    #: the largest file the child may write, bytes (a worksheet writes none)
    file_size: int = 16 << 20
    #: open files: the imports need 6; 64 leaves room for a student's own files
    open_files: int = 64
    #: CPU seconds, the backstop to the parent's wall-clock deadline (set per child)
    cpu_seconds: int = 60


LIMITS = Limits()


def can_isolate() -> bool:
    """Whether the child can get no network and a uid of its own (Linux as root), or at
    least no network (an unprivileged user namespace)."""
    return sys.platform.startswith("linux")


def describe() -> str:
    """One line on what containment this machine gives (for --help and reports)."""
    if sys.platform.startswith("linux") and os.geteuid() == 0:
        return (
            "student code runs in its own process group under resource limits, as a uid of "
            "its own, with no network and a private temporary directory"
        )
    if sys.platform.startswith("linux"):
        return (
            "student code runs in its own process group under resource limits, with no "
            "network where user namespaces are enabled, in a private temporary directory; "
            "it runs as your user: the checker limits resources but is not a sandbox"
        )
    return (
        "student code runs in its own process group under resource limits, in a private "
        "temporary directory, as your user and with the network: the checker limits "
        "resources but is not a sandbox"
    )


# ---- in the child, before the student's code --------------------------------------------


def enter(settings: dict) -> dict:
    """Apply the containment ``settings`` (from :func:`child_settings`) to this process.
    Returns what was achieved: {"network": bool (cut), "uid": int | None}."""
    import resource

    achieved: dict = {"network_cut": False, "uid": None, "hidden": []}
    uid = settings.get("uid")
    # RLIMIT_NPROC counts every process of the real user: count them before a user
    # namespace makes this process see itself as someone else
    existing = 0 if os.geteuid() == 0 else _processes_of(os.getuid())
    if sys.platform.startswith("linux") and os.geteuid() == 0:
        # root: a network namespace, and a mount namespace in which the interpreter stays
        # readable once the uid is dropped (and the rest of a private home is hidden)
        achieved["network_cut"] = _unshare(_CLONE_NEWNET | _CLONE_NEWNS)
        # mounts made from here on stay in this namespace
        private = achieved["network_cut"] and _mount(None, "/", None, _MS_REC | _MS_PRIVATE, None)
        if private:
            achieved["hidden"] = _hide(settings.get("hide", []), settings["directory"])
        if uid is not None and private and _expose_interpreter(settings["directory"]):
            os.setgroups([])
            os.setgid(uid)
            os.setuid(uid)
            achieved["uid"] = uid
    elif sys.platform.startswith("linux"):
        achieved["network_cut"] = _unshare(_CLONE_NEWUSER | _CLONE_NEWNET)
    directory = settings["directory"]
    os.chdir(directory)
    os.environ.update(HOME=directory, TMPDIR=directory, TMP=directory, TEMP=directory)
    limits = Limits(**settings["limits"])
    processes = limits.processes
    if achieved["uid"] is None:
        # shared with every process of this user: those that exist already do not count
        processes += existing
    for name, value in (
        ("RLIMIT_AS", limits.address_space),
        ("RLIMIT_NPROC", processes),
        ("RLIMIT_FSIZE", limits.file_size),
        ("RLIMIT_NOFILE", limits.open_files),
        ("RLIMIT_CPU", limits.cpu_seconds),
        ("RLIMIT_CORE", 0),
    ):
        which = getattr(resource, name, None)
        if which is not None:
            hard = value + 5 if name == "RLIMIT_CPU" else value
            resource.setrlimit(which, (value, hard))
    # a write past the file-size limit fails with EFBIG instead of killing the process
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    return achieved


def _libc() -> ctypes.CDLL:
    return ctypes.CDLL(None, use_errno=True)


def _unshare(flags: int) -> bool:
    return _libc().unshare(flags) == 0


def _bytes(text: str | None) -> bytes | None:
    return text.encode() if text is not None else None


def _mount(
    source: str | None, target: str, fstype: str | None, flags: int, data: str | None
) -> bool:
    encode = _bytes
    return _libc().mount(encode(source), encode(target), encode(fstype), flags, encode(data)) == 0


def _blocked_ancestor(path: str) -> str | None:
    """The highest directory above ``path`` that others may not enter (None if all may)."""
    import stat

    parts = os.path.abspath(path).split(os.sep)[1:]
    for depth in range(1, len(parts)):
        ancestor = os.sep + os.sep.join(parts[:depth])
        try:
            if not os.stat(ancestor).st_mode & stat.S_IXOTH:
                return ancestor
        except OSError:
            return None
    return None


def _expose_interpreter(staging: str) -> bool:
    """In this (private) mount namespace, make the interpreter, its standard library and
    the import path readable by any uid: a directory others may not enter (a pyenv under a
    0700 /root) is covered by an empty tmpfs into which only the needed trees are bound
    back. Returns False if that cannot be done (the uid is then not dropped)."""
    needed = _needed_paths()
    blocked: dict[str, list[str]] = {}
    kept: list[str] = []
    for path in sorted(needed):  # a parent sorts before its children: bind only the parent
        if any(path.startswith(k + os.sep) for k in kept):
            continue
        ancestor = _blocked_ancestor(path)
        if ancestor is not None:
            blocked.setdefault(ancestor, []).append(path)
            kept.append(path)
    if not blocked:
        return True
    staged = []
    for number, path in enumerate(p for paths in blocked.values() for p in paths):
        stage = os.path.join(staging, f".interpreter-{number}")
        os.mkdir(stage)
        if not _mount(path, stage, None, _MS_BIND | _MS_REC, None):
            return False
        staged.append((path, stage))
    for ancestor in blocked:
        if not _mount("tmpfs", ancestor, "tmpfs", 0, "mode=755,size=1m"):
            return False
    for path, stage in staged:
        os.makedirs(path, mode=0o755, exist_ok=True)
        if not _mount(stage, path, None, _MS_BIND | _MS_REC, None):
            return False
        _libc().umount2(stage.encode(), 2)  # MNT_DETACH: the staging point goes away
        os.rmdir(stage)
    return True


def _needed_paths() -> set[str]:
    return {
        os.path.realpath(p)
        for p in (sys.base_prefix, sys.prefix, sys.exec_prefix, *sys.path)
        if p and os.path.isdir(p)
    }


def _hide(paths: list[str], private: str) -> list[str]:
    """Cover each folder in ``paths`` (the class's submissions) with an empty read-only
    tmpfs, so student code cannot read the other students' files (it gets its own source
    on stdin). A folder holding the interpreter, the import path or the private
    directory is left alone. Returns the folders hidden."""
    keep = [*_needed_paths(), os.path.realpath(private)]
    hidden = []
    for path in paths:
        path = os.path.realpath(path)
        if not os.path.isdir(path) or any(k == path or k.startswith(path + os.sep) for k in keep):
            continue
        if _mount("tmpfs", path, "tmpfs", _MS_RDONLY, "mode=555,size=16k"):
            hidden.append(path)
    return hidden


def _processes_of(uid: int) -> int:
    """Threads of all processes of ``uid`` (what RLIMIT_NPROC counts), 0 if unknown."""
    count = 0
    try:
        entries = os.listdir("/proc")
    except OSError:
        return 0
    for entry in entries:
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/status") as status:
                fields = dict(line.split(":", 1) for line in status if ":" in line)
        except OSError:
            continue
        if int(fields.get("Uid", "-1").split()[0]) == uid:
            count += int(fields.get("Threads", "1"))
    return count


# ---- in the parent -----------------------------------------------------------------------


class UidPool:
    """Uids for concurrent children when the grader is root (none otherwise).

    A uid is leased machine-wide, not per process: each is held by an exclusive ``flock``
    on its own file in :data:`UID_LEASES`, kept while the child runs and dropped by the
    kernel if the grader dies. Two graders at once (two ``dynlab grade`` commands, or the
    test suite on two workers) would otherwise both give out 61000, and one's clean-up
    (kill every process of that uid) would kill the other's student."""

    def __init__(self) -> None:
        self._held: dict[int, int] = {}
        self._lock = threading.Lock()

    def take(self) -> int | None:
        if not (sys.platform.startswith("linux") and os.geteuid() == 0):
            return None
        import fcntl

        os.makedirs(UID_LEASES, mode=0o700, exist_ok=True)
        with self._lock:
            for uid in range(UID_BASE, UID_BASE + UID_SLOTS):
                if uid in self._held:
                    continue
                fd = os.open(os.path.join(UID_LEASES, str(uid)), os.O_RDWR | os.O_CREAT, 0o600)
                try:
                    fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
                except OSError:
                    os.close(fd)
                    continue
                self._held[uid] = fd
                return uid
        return None

    def give_back(self, uid: int | None) -> None:
        if uid is None:
            return
        with self._lock:
            fd = self._held.pop(uid, None)
        if fd is not None:
            os.close(fd)  # closing the only descriptor releases the flock


UIDS = UidPool()


def child_settings(
    directory: str, uid: int | None, cpu_seconds: int, hide: list[str] | None = None
) -> dict:
    limits = asdict(LIMITS) | {"cpu_seconds": cpu_seconds}
    return {"directory": directory, "uid": uid, "limits": limits, "hide": hide or []}


def private_directory(uid: int | None) -> str:
    """A fresh directory only the child (and the grader) may use."""
    import tempfile

    directory = tempfile.mkdtemp(prefix="dynlab-student-")
    if uid is not None:
        os.chown(directory, uid, uid)
    os.chmod(directory, 0o700)
    return directory


def kill_everything(process: subprocess.Popen, uid: int | None) -> None:
    """Kill the child's process group and, with a uid of its own, every process of that uid
    (grandchildren that started sessions of their own too)."""
    try:
        os.killpg(process.pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass
    if process.poll() is None:
        process.kill()
    process.wait()
    if uid is not None:
        # kill(-1) from a process of that uid reaches every process of that uid, at once:
        # no race with a process that forks while it is being hunted
        for _ in range(3):
            subprocess.run(
                [
                    sys.executable,
                    "-I",
                    "-S",
                    "-c",
                    f"import os\nos.setgid({uid})\nos.setuid({uid})\n"
                    "try:\n os.kill(-1, 9)\nexcept ProcessLookupError:\n pass",
                ],
                check=False,
            )
            if not _processes_of(uid):
                break
