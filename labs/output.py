"""Output paths the tool can write, checked before any simulation, and the report's lock.

Every file the CLI writes (``validate --report DIR``, ``view --html FILE``,
``sweep --plot FILE``, ``diagram --out FILE``) goes through :func:`file_target` or
:func:`directory_target` first, so an unwritable path is exit 2 naming the path and why
in milliseconds, not a traceback after a minute of validation. The rules:

* an empty path is refused (it names no file; ``view --html ""`` used to start a server);
* a stream is refused, named as such: ``-``, ``/dev/stdout`` (``stdin``, ``stderr``),
  ``/dev/fd/N``, ``/proc/<pid>/fd/N``, or a link to one. Through such a path a
  redirected stdout's file was replaced behind the shell's back (and the "written"
  message, printed to the replaced file, was lost) and a pipe was refused naming
  ``/proc/<pid>/fd``; every file is named, so the message can say where it went;
* the parent must be an existing folder (not missing, not a file) in which a file can be
  created: a probe file is made and removed, which catches a read-only folder or file
  system, ``/proc`` and ``/sys``, and a folder without write permission for the user;
* a file target that exists must be a regular file: a folder, a device (``/dev/full``,
  ``/dev/null``), a FIFO or a socket is never replaced;
* a symlinked file target is written **through** the link: the file it points to is
  replaced (atomically, beside itself) and the link is kept; a dangling link or a loop
  of links is refused;
* a symlinked report folder keeps its link and the folder it points to is replaced.

Files are then written atomically (:mod:`labs.atomic`: a temporary file beside the
target, renamed over it). Two runs on one report folder are kept apart by
:func:`report_lock`: an ``fcntl`` lock on ``.<DIR>.lock`` beside it; the second run is
refused at once with the holder's process id.
"""

from __future__ import annotations

import errno
import fcntl
import os
import re
import stat
import tempfile
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path

from labs.engine.errors import InputError

_KINDS = {
    stat.S_IFCHR: "a character device",
    stat.S_IFBLK: "a block device",
    stat.S_IFIFO: "a FIFO (named pipe)",
    stat.S_IFSOCK: "a socket",
    stat.S_IFDIR: "a directory",
    stat.S_IFREG: "a file",
}


def _kind(mode: int) -> str:
    return _KINDS.get(stat.S_IFMT(mode), "not a regular file")


def _refuse(option: str, path: str, why: str) -> InputError:
    return InputError(f"{option} {path!r}: {why}")


def _why(error: OSError) -> str:
    return os.strerror(error.errno) if error.errno else str(error)


#: a path that names one of the process's open files rather than a file of its own
_STREAM = re.compile(
    r"/dev/(?:(stdin|stdout|stderr)|fd/(\d+))|/proc/(?:self|thread-self|\d+)"
    r"(?:/task/\d+)?/fd/(\d+)"
)
_STANDARD = {"0": "standard input", "1": "standard output", "2": "standard error"}


def _stream(path: str) -> str | None:
    """What ``path`` names if it is a stream of the process (``"standard output"``,
    ``"file descriptor 5"``), itself or through any link of its chain; else None."""
    if path == "-":
        return "standard output"
    current = os.path.normpath(os.path.abspath(path))
    for _ in range(40):  # the kernel's own limit on a chain of links
        found = _STREAM.fullmatch(current)
        if found:
            name, fd, proc_fd = found.groups()
            if name:
                return "standard " + {"stdin": "input", "stdout": "output", "stderr": "error"}[name]
            number = fd or proc_fd
            return _STANDARD.get(number, f"file descriptor {number}")
        try:
            link = os.readlink(current)
        except OSError:  # not a link (or missing): the chain ends here
            return None
        current = os.path.normpath(os.path.join(os.path.dirname(current), link))
    return None


def refuse_stream(path: str, option: str, example: str, *, wanted: str = "file") -> None:
    """InputError (exit 2) if ``path``, given as ``option``, names a stream of the process
    (:func:`_stream`), with ``example`` (a name to give instead) in the message. Every
    writer calls it: these, and ``record --out``, ``check --gradescope``, ``grade --out``."""
    stream = _stream(path)
    if stream is not None:
        raise _refuse(
            option,
            path,
            f"names {stream}, not a {wanted}; dynlab writes to a {wanted} it names "
            f"(e.g. {option} {example})",
        )


def _check_parent(option: str, shown: str, parent: Path) -> None:
    """``parent`` exists, is a folder, and a file can be created in it."""
    try:
        info = os.stat(parent)
    except FileNotFoundError:
        raise _refuse(option, shown, f"its folder {str(parent)!r} does not exist") from None
    except NotADirectoryError:
        raise _refuse(option, shown, f"a part of {str(parent)!r} is a file, not a folder") from None
    except OSError as error:
        raise _refuse(option, shown, f"its folder {str(parent)!r}: {_why(error)}") from None
    if not stat.S_ISDIR(info.st_mode):
        raise _refuse(option, shown, f"{str(parent)!r} is {_kind(info.st_mode)}, not a folder")
    try:  # the honest test of writability: root ignores permission bits, not a read-only fs
        fd, probe = tempfile.mkstemp(dir=parent, prefix=".dynlab-probe.", suffix=".tmp")
    except OSError as error:
        raise _refuse(
            option, shown, f"cannot create a file in {str(parent)!r}: {_why(error)}"
        ) from None
    os.close(fd)
    os.unlink(probe)


def _resolved_link(option: str, shown: str, path: Path) -> Path:
    """The file a symlink points to (through every link), or a refusal."""
    try:
        os.stat(path)
    except OSError as error:
        if error.errno == errno.ELOOP:
            raise _refuse(option, shown, "a loop of symbolic links") from None
        if isinstance(error, FileNotFoundError):
            raise _refuse(
                option,
                shown,
                f"a symbolic link to {os.readlink(path)!r}, which does not exist "
                "(a dangling link is not followed)",
            ) from None
        raise _refuse(option, shown, _why(error)) from None
    return Path(os.path.realpath(path))


def file_target(path: str, option: str, *, suffixes: Sequence[str] = ()) -> Path:
    """The file to write for ``path`` (given as ``option``), or InputError (exit 2).

    Returns the path to replace: ``path`` itself, or for a symlink the file it points to
    (written through the link). ``suffixes``: the accepted endings (case-insensitive).
    """
    if not path or not path.strip():
        raise InputError(f"{option} needs a file name; an empty path names no file")
    refuse_stream(path, option, "out" + (suffixes[0] if suffixes else ".html"))
    if suffixes and not path.lower().endswith(tuple(suffixes)):
        raise InputError(f"{option} must end in {' or '.join(suffixes)}, got {path!r}")
    target = Path(path).absolute()
    if target.is_symlink():
        target = _resolved_link(option, path, target)
    try:
        info = os.stat(target)
    except FileNotFoundError:
        info = None
    except OSError as error:
        if error.errno == errno.ENOTDIR:
            info = None  # a part of the parent is a file: named by _check_parent below
        else:
            raise _refuse(option, path, _why(error)) from None
    if info is not None and not stat.S_ISREG(info.st_mode):
        what = _kind(info.st_mode)
        raise _refuse(
            option,
            path,
            f"is {what}; a file is wanted"
            if stat.S_ISDIR(info.st_mode)
            else f"is {what}; dynlab writes regular files only and never replaces {what}",
        )
    _check_parent(option, path, target.parent)
    return target


def directory_target(path: str, option: str) -> Path:
    """The report folder to write for ``path``, or InputError (exit 2).

    A symlink to a folder gives the folder (the link is kept); the folder may be missing
    (it is created) or hold a previous report; its parent must be a writable folder.
    """
    if not path or not path.strip():
        raise InputError(f"{option} needs a folder name; an empty path names no folder")
    refuse_stream(path, option, "report", wanted="folder")
    target = Path(path).absolute()
    if target.is_symlink():
        target = _resolved_link(option, path, target)
    try:
        info = os.stat(target)
    except FileNotFoundError:
        info = None
    except OSError as error:
        if error.errno == errno.ENOTDIR:
            info = None
        else:
            raise _refuse(option, path, _why(error)) from None
    if info is not None and not stat.S_ISDIR(info.st_mode):
        raise _refuse(option, path, f"is {_kind(info.st_mode)}, not a folder")
    if target.parent == target:
        raise _refuse(option, path, "the root folder cannot be replaced by a report")
    _check_parent(option, path, target.parent)
    return target


# ---- one run per report folder -------------------------------------------------------------

_HELD: dict[Path, int] = {}  # report folder -> depth, for the process holding its lock


def lock_file(target: Path) -> Path:
    """The lock file of report folder ``target``: ``.<name>.lock`` beside it."""
    return target.parent / f".{target.name}.lock"


@contextmanager
def report_lock(target: Path) -> Iterator[None]:
    """Hold the lock of report folder ``target`` (resolved) for the block.

    Re-entrant within a process (the CLI takes it before validating, ``write_report``
    again). A second process is refused at once with InputError naming the holder; the
    lock file is removed on release (after checking that the file locked is still the
    one at the path, so a run that opened it just before the removal retries).
    """
    if target in _HELD:
        _HELD[target] += 1
        try:
            yield
        finally:
            _HELD[target] -= 1
        return
    path = lock_file(target)
    while True:
        try:
            fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
        except OSError as error:
            raise InputError(
                f"cannot create the report's lock file {str(path)!r}: {_why(error)}"
            ) from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.pread(fd, 32, 0).decode("ascii", "replace").strip()
            os.close(fd)
            raise InputError(
                f"another dynlab run (process {holder or 'unknown'}) is writing the report "
                f"{str(target)!r} (lock {str(path)!r}); wait for it to finish and run again"
            ) from None
        try:
            same = os.fstat(fd).st_ino == os.stat(path).st_ino
        except FileNotFoundError:
            same = False
        if same:
            break
        os.close(fd)  # the holder removed it as we opened it: lock the new one
    os.ftruncate(fd, 0)
    os.pwrite(fd, f"{os.getpid()}\n".encode("ascii"), 0)
    _HELD[target] = 1
    try:
        yield
    finally:
        del _HELD[target]
        try:
            os.unlink(path)
        finally:
            os.close(fd)
