"""Every file the tool writes: an unwritable output path is exit 2 naming the path and why,
before any simulation; special files are never replaced; one run at a time per report.

The tool is run as a user would (the ``dynlab`` fixture). Each refusal is checked to come
before any work: stderr is the one refusal line (``validate`` prints a line per validated
system when stderr is not a terminal, as here) and nothing was written. Cheap systems only.
"""

from __future__ import annotations

import fcntl
import os
import stat
import subprocess
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest

from labs.output import lock_file

DIAGRAM = "rolling_disk_stability"  # the system with a diagram
SLOW = ("simple_pendulum", "spherical_pendulum", "double_pendulum")


def _writers(path: str) -> dict[str, list[str]]:
    """The four writing commands, each aimed at ``path`` (a file, or the report folder)."""
    return {
        "view --html": ["view", "simple_pendulum", "--html", path],
        "sweep --plot": ["sweep", "simple_pendulum", "--vary", "amplitude=0.1:1:2", "--plot", path],
        "diagram --out": ["diagram", DIAGRAM, "--out", path],
        "validate --report": ["validate", "simple_pendulum", "--report", path],
    }


def _refused(result, *needles: str) -> None:
    assert result.code == 2, (result.code, result.stdout, result.stderr)
    assert result.stdout == ""
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr  # the refusal only: no progress, no traceback
    for needle in needles:
        assert needle in lines[0], lines[0]


def _suffixed(command: str, folder: Path, stem: str) -> str:
    """A path in ``folder`` with the suffix ``command`` wants."""
    if command == "validate --report":
        return str(folder / stem)
    return str(folder / f"{stem}.{'html' if command == 'view --html' else 'svg'}")


@pytest.mark.parametrize("command", list(_writers("x")))
def test_an_empty_path_is_refused(dynlab, command):
    _refused(dynlab(*_writers("")[command]), "empty path")


@pytest.mark.parametrize("command", list(_writers("x")))
def test_a_missing_parent_is_refused(dynlab, tmp_path, command):
    path = _suffixed(command, tmp_path / "missing", "out")
    _refused(dynlab(*_writers(path)[command]), repr(path), "does not exist")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("command", list(_writers("x")))
def test_a_parent_that_is_a_file_is_refused(dynlab, tmp_path, command):
    (tmp_path / "notes.txt").write_text("keep")
    path = _suffixed(command, tmp_path / "notes.txt", "out")
    _refused(dynlab(*_writers(path)[command]), "is a file, not a folder")
    assert (tmp_path / "notes.txt").read_text() == "keep"


@pytest.mark.parametrize("command", ["view --html", "sweep --plot", "diagram --out"])
def test_a_directory_where_a_file_is_wanted_is_refused(dynlab, tmp_path, command):
    folder = Path(_suffixed(command, tmp_path, "out"))
    folder.mkdir()
    _refused(dynlab(*_writers(str(folder))[command]), "is a directory; a file is wanted")
    assert folder.is_dir() and list(folder.iterdir()) == []


def test_a_file_where_the_report_folder_is_wanted_is_refused(dynlab, tmp_path):
    (tmp_path / "report").write_text("keep")
    _refused(dynlab(*_writers(str(tmp_path / "report"))["validate --report"]), "not a folder")
    assert (tmp_path / "report").read_text() == "keep"


@pytest.mark.parametrize("command", list(_writers("x")))
def test_a_loop_of_symbolic_links_is_refused(dynlab, tmp_path, command):
    a, b = tmp_path / "a", tmp_path / "b"
    a.symlink_to(b)
    b.symlink_to(a)
    path = str(a)
    if command != "validate --report":  # the suffix the command wants, on the link
        a.unlink()
        a = Path(_suffixed(command, tmp_path, "a"))
        a.symlink_to(b)
        b.unlink()
        b.symlink_to(a)
        path = str(a)
    _refused(dynlab(*_writers(path)[command]), "loop of symbolic links")


@pytest.mark.parametrize("command", list(_writers("x")))
def test_proc_is_refused(dynlab, command):
    path = _suffixed(command, Path("/proc"), "dynlab-out")
    _refused(dynlab(*_writers(path)[command]), "cannot create a file in '/proc'")


@contextmanager
def _read_only_folder(tmp_path: Path) -> Iterator[tuple[Path, str]]:
    """A folder no file can be created in, and the reason the system gives. Root ignores
    permission bits, so as root it is a read-only tmpfs mounted there (or, where mounting
    is not allowed, an immutable folder, chattr +i)."""
    folder = tmp_path / "read-only"
    folder.mkdir()
    if os.geteuid() != 0:
        folder.chmod(0o555)
        try:
            yield folder, "Permission denied"
        finally:
            folder.chmod(0o755)
        return
    mount = subprocess.run(
        ["mount", "-t", "tmpfs", "-o", "ro,size=64k", "tmpfs", str(folder)], capture_output=True
    )
    if mount.returncode == 0:
        try:
            yield folder, "Read-only file system"
        finally:
            subprocess.run(["umount", str(folder)], check=True)
        return
    if subprocess.run(["chattr", "+i", str(folder)], capture_output=True).returncode != 0:
        pytest.skip("as root, without mount or chattr no folder is read-only")
    try:
        yield folder, "Operation not permitted"
    finally:
        subprocess.run(["chattr", "-i", str(folder)], check=True)


@pytest.mark.parametrize("command", list(_writers("x")))
def test_a_read_only_parent_is_refused(dynlab, tmp_path, command):
    with _read_only_folder(tmp_path) as (folder, why):
        path = _suffixed(command, folder, "out")
        _refused(dynlab(*_writers(path)[command]), f"cannot create a file in '{folder}'", why)
        assert list(folder.iterdir()) == []


@pytest.mark.parametrize("command", ["view --html", "sweep --plot", "diagram --out"])
def test_a_special_file_is_never_replaced(dynlab, tmp_path, command):
    """/dev/full as root was turned into a 962 kB HTML file; a FIFO the same."""
    fifo = Path(_suffixed(command, tmp_path, "pipe"))
    os.mkfifo(fifo)
    _refused(dynlab(*_writers(str(fifo))[command]), "FIFO", "never replaces")
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)
    if command == "view --html":
        _refused(dynlab(*_writers("/dev/full")[command]), "character device")
        assert stat.S_ISCHR(os.lstat("/dev/full").st_mode)


def test_a_symlinked_file_is_written_through_the_link(dynlab, tmp_path):
    real = tmp_path / "pages" / "real.svg"
    real.parent.mkdir()
    real.write_text("old")
    link = tmp_path / "link.svg"
    link.symlink_to(real)
    result = dynlab(*_writers(str(link))["sweep --plot"])
    assert result.code == 0, result.stderr
    assert link.is_symlink() and link.resolve() == real.resolve()
    assert "<svg" in real.read_text()
    assert f"through the symbolic link, to {real}" in result.stdout
    assert sorted(p.name for p in real.parent.iterdir()) == ["real.svg"]  # no temporary


def test_a_dangling_link_is_refused(dynlab, tmp_path):
    link = tmp_path / "view.html"
    link.symlink_to(tmp_path / "nowhere" / "view.html")
    _refused(dynlab(*_writers(str(link))["view --html"]), "dangling link")
    assert not (tmp_path / "nowhere").exists()


def test_a_second_run_on_a_locked_report_is_refused(dynlab, tmp_path):
    """The lock is an fcntl lock on .report.lock beside the folder: held here as another
    run would hold it, the tool is refused before validating, naming the holder."""
    target = tmp_path / "report"
    lock = lock_file(target)
    with open(lock, "w") as handle:
        handle.write("4242\n")
        handle.flush()
        fcntl.flock(handle, fcntl.LOCK_EX)
        _refused(
            dynlab(*_writers(str(target))["validate --report"]),
            "another dynlab run (process 4242)",
            str(target),
        )
    assert not target.exists()
    result = dynlab(*_writers(str(target))["validate --report"])
    assert result.code == 0, result.stderr
    assert (target / "index.html").is_file()
    assert not lock.exists()  # removed when the run ends
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report"]


def test_two_concurrent_runs_one_is_refused_and_the_other_writes(tmp_path):
    """Two real runs on one folder: the second is refused while the first holds the lock;
    before the lock it deleted the first's staging folder (FileNotFoundError)."""
    target = tmp_path / "report"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    # three systems: the first run holds the lock for seconds, the second starts in one
    command = [sys.executable, "-m", "labs.cli", "validate", *SLOW]
    first = subprocess.Popen(
        [*command, "--report", str(target)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
    )
    lock = lock_file(target)
    for _ in range(600):  # the first run takes the lock before it validates
        if lock.exists() or first.poll() is not None:
            break
        subprocess.run(["sleep", "0.05"], check=True)
    second = subprocess.run(
        [*command, "--report", str(target)], capture_output=True, text=True, env=env
    )
    out, err = first.communicate(timeout=300)
    assert first.returncode == 0, err
    assert second.returncode == 2 and "another dynlab run" in second.stderr, second.stderr
    assert (target / "index.html").is_file()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report"]


@pytest.mark.parametrize("command", list(_writers("x")))
@pytest.mark.parametrize("device", ["/dev/full", "/dev/null"])
def test_a_device_is_never_replaced_even_through_a_link(dynlab, tmp_path, command, device):
    """Every writer, aimed at a device through a link that carries the suffix it wants
    (``--plot`` and ``--out`` refuse ``/dev/full`` itself for its missing suffix), is
    refused naming the device's kind; the device is still a device."""
    link = Path(_suffixed(command, tmp_path, "device"))
    link.symlink_to(device)
    why = "not a folder" if command == "validate --report" else "never replaces"
    _refused(dynlab(*_writers(str(link))[command]), "character device", why)
    assert stat.S_ISCHR(os.stat(device).st_mode) and link.is_symlink()
    if command in ("view --html", "validate --report"):  # the device named directly
        _refused(dynlab(*_writers(device)[command]), "character device")
        assert stat.S_ISCHR(os.stat(device).st_mode)


@pytest.mark.parametrize("command", ["view --html", "diagram --out"])
def test_every_file_writer_writes_through_a_symlinked_file(dynlab, tmp_path, command):
    """As ``sweep --plot`` above: the file the link points to is replaced, the link kept,
    and the tool says it wrote through the link."""
    real = Path(_suffixed(command, tmp_path / "pages", "real"))
    real.parent.mkdir()
    real.write_text("old")
    link = Path(_suffixed(command, tmp_path, "link"))
    link.symlink_to(real)
    result = dynlab(*_writers(str(link))[command])
    assert result.code == 0, result.stderr
    assert link.is_symlink() and link.resolve() == real.resolve()
    assert real.read_text() != "old" and ("<svg" in real.read_text() or "<html" in real.read_text())
    assert f"through the symbolic link, to {real}" in result.stdout
    assert sorted(p.name for p in real.parent.iterdir()) == [real.name]  # no temporary


def test_a_report_folder_that_is_a_link_to_a_file_or_to_nothing_is_refused(dynlab, tmp_path):
    (tmp_path / "notes.txt").write_text("keep")
    to_file, dangling = tmp_path / "to-file", tmp_path / "dangling"
    to_file.symlink_to(tmp_path / "notes.txt")
    dangling.symlink_to(tmp_path / "nowhere" / "report")
    _refused(dynlab(*_writers(str(to_file))["validate --report"]), "is a file, not a folder")
    _refused(dynlab(*_writers(str(dangling))["validate --report"]), "dangling link")
    assert (tmp_path / "notes.txt").read_text() == "keep" and not (tmp_path / "nowhere").exists()


#: paths that name a stream of the process rather than a file, and the stream
STREAMS = {
    "/dev/stdout": "standard output",
    "/dev/fd/1": "standard output",
    "/proc/self/fd/1": "standard output",
    "-": "standard output",
    "/dev/stderr": "standard error",
}


@pytest.mark.parametrize(
    ("command", "path"),
    [(command, "/dev/stdout") for command in _writers("x")]
    + [("view --html", path) for path in STREAMS if path != "/dev/stdout"],
)
def test_a_stream_is_refused_naming_it(dynlab, command, path):
    """``/dev/stdout`` into a pipe (the fixture's stdout) was refused naming
    ``/proc/<pid>/fd``; now every writer says which stream the path names (the suffix a
    writer wants is not asked first), whichever way the stream is spelled."""
    _refused(dynlab(*_writers(path)[command]), repr(path), f"names {STREAMS[path]}, not a")


@pytest.mark.parametrize("command", list(_writers("x")))
def test_stdout_redirected_to_a_file_is_not_replaced(tmp_path, command):
    """With stdout redirected to a file, ``--html /dev/stdout`` wrote the page through the
    link over that file (renamed over it, so the "written" line went to the replaced
    file and was lost); now it is refused and the file is as the shell left it."""
    redirected = tmp_path / "out.txt"
    redirected.write_text("kept\n")
    with redirected.open("a") as stdout:
        completed = subprocess.run(
            [sys.executable, "-m", "labs.cli", *_writers("/dev/stdout")[command]],
            stdout=stdout,
            stderr=subprocess.PIPE,
            text=True,
            timeout=300,
            cwd=tmp_path,
            env={**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)},
        )
    assert completed.returncode == 2, completed.stderr
    assert "'/dev/stdout': names standard output" in completed.stderr
    assert redirected.read_text() == "kept\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.txt"]


@pytest.mark.parametrize("command", list(_writers("x")))
def test_a_link_to_a_stream_is_refused(dynlab, tmp_path, command):
    link = Path(_suffixed(command, tmp_path, "stream"))
    link.symlink_to("/dev/stdout")
    _refused(dynlab(*_writers(str(link))[command]), "names standard output")
    assert link.is_symlink() and os.readlink(link) == "/dev/stdout"


@pytest.mark.parametrize(
    ("args", "option"),
    [
        (["record", "simple_pendulum", "--out", "/dev/stdout"], "--out"),
        (["check", "projectile", "{tmp}", "--gradescope", "/dev/stdout"], "--gradescope"),
        (["grade", "projectile", "{tmp}", "--out", "/dev/stdout"], "--out"),
    ],
)
def test_the_other_writers_refuse_a_stream(dynlab, tmp_path, args, option):
    """``record``, ``check --gradescope`` and ``grade --out`` refuse a stream the same way."""
    (tmp_path / "student.py").write_text("x = 1\n")
    result = dynlab(*[a.replace("{tmp}", str(tmp_path)) for a in args])
    assert result.code == 2, (result.stdout, result.stderr)
    assert f"{option} '/dev/stdout': names standard output" in result.stderr, result.stderr
    assert "Traceback" not in result.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["student.py"]
