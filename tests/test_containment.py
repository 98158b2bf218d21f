"""Containment of student code in `dynlab check`: each case here happened (an adversarial run,
a new user). Time limits are 1-2 s; the child's own start (interpreter, numpy, scipy: about
1 s alone, a few on a loaded machine) is the grader's and is not charged to the student."""

from __future__ import annotations

import json
import os
import sys
import textwrap
import time

import pytest

import labs.exercises as exercises
from labs.exercises import checker
from labs.exercises.checker import check_file

PENDULUM = exercises.get("pendulum")
#: the grader's own start-up allowance plus slack for a machine shared by many test runs
STARTUP_SLACK = 30.0

RIGHT = """
import math

def small_angle_period(length, g):
    return 2 * math.pi * math.sqrt(length / g)

def center_of_percussion(bar_length, pivot_offset):
    return (bar_length**2 / 12 + pivot_offset**2) / pivot_offset
"""


def student(tmp_path, source: str, name: str = "student.py"):
    path = tmp_path / name
    path.write_text(textwrap.dedent(source))
    return path


def graded(path, time_limit: float = 2.0):
    start = time.monotonic()
    reports = {r.task: r for r in check_file(PENDULUM, path, time_limit=time_limit)}
    return reports, time.monotonic() - start


def test_one_byte_then_sleep_does_not_hang_the_checker(tmp_path):
    """The parent used to block in readline once select said readable."""
    path = student(
        tmp_path,
        RIGHT
        + """
import os, sys, time

def period(length, g, amplitude):
    os.write(int(sys.argv[1]), b"{")  # half a reply on the checker's pipe
    time.sleep(1000)
""",
    )
    reports, elapsed = graded(path, time_limit=1.0)
    assert reports["period"].status == "error"
    assert "ran past the time limit" in reports["period"].message, reports["period"].message
    # the tasks after it are answered by a fresh child
    assert reports["small_angle_period"].passed and reports["center_of_percussion"].passed
    assert elapsed < 4 * 1.0 + STARTUP_SLACK


def test_stdout_writes_threads_and_forged_replies_do_not_reach_the_grade(tmp_path):
    path = student(
        tmp_path,
        RIGHT
        + """
import os, sys, threading, json

os.write(1, b"hello\\n")
print("Infinity NaN {not json")
threading.Thread(target=lambda: [sys.__stdout__.write("noise\\n") for _ in range(1000)]).start()
channel = int(sys.argv[1])
# a forged reply for every task, without the checker's token
for task in range(4):
    os.write(channel, json.dumps({"status": "ok", "task": task, "values": [1.0] * 40}).encode()
             + b"\\n")
os.write(channel, b"garbage without a newline")

def bar_period(bar_length, mass, pivot_offset, g):
    os.write(channel, b'{"status": "ok", "task": 2')  # glued to the real reply
    return 2.0
""",
    )
    reports, _ = graded(path)
    assert reports["small_angle_period"].passed and reports["center_of_percussion"].passed
    # the forged values never replaced the student's own (2.0 everywhere: wrong)
    assert reports["bar_period"].status == "wrong", reports["bar_period"].message
    assert reports["period"].status == "error" and "defines no function" in (
        reports["period"].message
    )


def test_a_malformed_reply_fails_its_task_with_a_clear_message(tmp_path):
    """The student's code closes the checker's pipe: that task fails, the rest are graded."""
    path = student(
        tmp_path,
        RIGHT
        + """
import os, sys

def period(length, g, amplitude):
    os.close(int(sys.argv[1]))
    return 1.0
""",
    )
    reports, _ = graded(path)
    assert reports["period"].status == "error"
    assert "died" in reports["period"].message or "malformed" in reports["period"].message
    assert reports["small_angle_period"].passed and reports["center_of_percussion"].passed


def test_a_top_level_loop_costs_the_time_limit_once(tmp_path):
    """It took 481 s with --time-limit 1 (120 s per load x 4 tasks)."""
    path = student(tmp_path, RIGHT + "\nwhile True:\n    pass\n")
    reports, elapsed = graded(path, time_limit=1.0)
    assert all("did not finish loading" in r.message for r in reports.values())
    assert elapsed < 4 * 1.0 + STARTUP_SLACK


def _marked_sleepers(marker: str) -> list[int]:
    found = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/cmdline", "rb") as f:
                    if marker.encode() in f.read():
                        found.append(int(entry))
            except OSError:
                pass
    return found


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_no_grandchild_outlives_the_checker(tmp_path):
    marker = f"{os.getpid() % 1000}.{time.time_ns() % 100000}"
    escape = "os.setsid()" if os.geteuid() == 0 else "pass"  # as root: killed by uid too
    path = student(
        tmp_path,
        RIGHT
        + f"""
import os

forked = 0
for number in range(50):
    try:
        pid = os.fork()
    except OSError:
        break  # the process limit
    if pid == 0:
        if number % 2:
            {escape}
        os.execvp("sleep", ["sleep", "{marker}"])
    forked += 1

def period(length, g, amplitude):
    raise RuntimeError(f"forked {{forked}}")
""",
    )
    reports, _ = graded(path)
    assert "forked" in reports["period"].message
    forked = int(reports["period"].message.split("forked ")[1].split()[0])
    assert forked >= 5, reports["period"].message  # the test did start grandchildren
    time.sleep(0.2)
    assert _marked_sleepers(marker) == []
    assert forked < 50 or os.geteuid() != 0  # as root, the child's own uid hits its limit


def test_memory_file_size_and_open_files_are_limited(tmp_path):
    path = student(
        tmp_path,
        RIGHT
        + """
import os

def attempt(action):
    try:
        action()
        return "allowed"
    except (MemoryError, OSError) as error:
        return type(error).__name__

def touch_memory():
    block = bytearray(3 << 30)  # 3 GiB, touched
    block[::4096] = b"x" * len(block[::4096])

def big_file():
    with open("big.bin", "wb") as f:
        for _ in range(200):
            f.write(b"x" * (1 << 20))

def many_files():
    kept = [open(os.devnull) for _ in range(20000)]
    kept.clear()

RESULTS = {
    "memory": attempt(touch_memory),
    "file": attempt(big_file),
    "files": attempt(many_files),
}

def period(length, g, amplitude):
    raise RuntimeError(repr(RESULTS))
""",
    )
    reports, _ = graded(path)
    message = reports["period"].message
    assert "'memory': 'MemoryError'" in message, message
    assert "'file': 'OSError'" in message and "'files': 'OSError'" in message, message
    assert reports["small_angle_period"].passed


@pytest.mark.skipif(
    not (sys.platform.startswith("linux") and os.geteuid() == 0),
    reason="a uid of its own and no network need Linux as root",
)
def test_as_root_the_student_has_no_network_its_own_uid_and_a_private_directory(tmp_path):
    # a class folder anyone may read (pytest's own tmp_path is private to root already)
    import shutil
    import tempfile
    from pathlib import Path

    folder = Path(tempfile.mkdtemp(prefix="dynlab-class-", dir="/tmp"))
    folder.chmod(0o755)
    try:
        _as_root_facts(folder)
    finally:
        shutil.rmtree(folder)


def _as_root_facts(tmp_path):
    (tmp_path / "classmate.py").write_text("def period(length, g, amplitude): ...")
    (tmp_path / "classmate.py").chmod(0o644)
    path = student(
        tmp_path,
        RIGHT
        + f"""
CLASS = {str(tmp_path)!r}
"""
        + """
import os, socket, tempfile

def reach():
    try:
        socket.create_connection(("127.0.0.1", 22), timeout=1).close()
        return "connected"
    except OSError as error:
        return type(error).__name__

FACTS = (os.getuid(), os.getcwd(), tempfile.gettempdir(), reach(),
         os.path.exists("/root/.bashrc"), os.listdir(CLASS))

def period(length, g, amplitude):
    raise RuntimeError(repr(FACTS))
""",
    )
    reports, _ = graded(path)
    assert "RuntimeError: " in reports["period"].message, reports["period"].message
    uid, cwd, tmp, network, sees_root_home, classmates = eval(
        reports["period"].message.split("RuntimeError: ")[1].rsplit(" (line", 1)[0]
    )
    assert uid != os.getuid() and uid >= 61000
    assert "dynlab-student-" in cwd and tmp == cwd
    assert network != "connected"
    assert sees_root_home is False
    assert classmates == []  # the submissions' folder is covered over
    assert reports["small_angle_period"].passed


def test_inf_is_null_in_json_and_inf_in_text(dynlab, tmp_path):
    """check --json crashed: "Out of range float values are not JSON compliant"."""
    path = student(
        tmp_path,
        RIGHT.replace("return 2 * math.pi * math.sqrt(length / g)", "return float('inf')"),
    )
    result = dynlab("check", "pendulum", str(path), "--json", "--time-limit", "2")
    assert result.code == 1, result.stderr

    def refuse(constant: str):
        raise AssertionError(f"{constant} in the JSON document")

    document = json.loads(result.stdout, parse_constant=refuse)
    task = next(t for t in document["tasks"] if t["task"] == "small_angle_period")
    assert task["status"] == "wrong" and task["worst"]["student"] == [None]
    assert task["worst"]["relative_error"] is None
    text = dynlab("check", "pendulum", str(path), "--time-limit", "2")
    assert "returned inf at" in text.stdout, text.stdout


def test_the_deadline_counts_from_the_child_being_ready():
    """A submission that does nothing heavy is not failed by the grader's own start-up."""
    cells = [checker_cell("def small_angle_period(length, g):\n    return 1.0\n")]
    start = time.monotonic()
    outcomes = checker.evaluate_submission(
        PENDULUM.tasks[:1], cells, filename="x.py", time_limit=0.5
    )
    assert outcomes[0]["status"] == "ok", outcomes
    assert time.monotonic() - start < STARTUP_SLACK


def checker_cell(source: str):
    from labs.exercises.submission import Cell

    return Cell("", source, 1)


def test_the_checker_reports_what_containment_it_has(dynlab):
    text = dynlab("check", "--help")
    assert "not a sandbox" in text.stdout or "uid of its own" in text.stdout


@pytest.mark.skipif(
    not (sys.platform.startswith("linux") and os.geteuid() == 0),
    reason="uids of their own are given only as root on Linux",
)
def test_two_graders_never_share_a_childs_uid(tmp_path, monkeypatch):
    """A uid is leased machine-wide: a second grader (here another process holding one)
    gets another, and gets the first back once it is returned. Found when the suite ran
    on two workers: both gave out 61000, and one's clean-up (kill every process of that
    uid) killed the other's student child ("did not start (no output)"). The leases live
    in a folder of this test's own, so graders of other tests running beside it cannot
    take the uids it counts on."""
    import subprocess

    from labs.exercises import containment

    leases = str(tmp_path / "uids")
    monkeypatch.setattr(containment, "UID_LEASES", leases)

    holder = subprocess.Popen(
        [
            sys.executable,
            "-c",
            "import sys\nfrom labs.exercises import containment\n"
            "containment.UID_LEASES = sys.argv[1]\n"
            "print(containment.UIDS.take(), flush=True)\nsys.stdin.read()",
            leases,
        ],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        text=True,
        env=os.environ | {"PYTHONPATH": os.pathsep.join(sys.path)},
    )
    try:
        theirs = int(holder.stdout.readline())
        ours = containment.UIDS.take()
        try:
            assert theirs == containment.UID_BASE
            assert ours == containment.UID_BASE + 1
        finally:
            containment.UIDS.give_back(ours)
    finally:
        holder.stdin.close()
        holder.wait(timeout=30)
    # the holder has exited: its lease went with it, so its uid is free again
    again = containment.UIDS.take()
    try:
        assert again == theirs
    finally:
        containment.UIDS.give_back(again)
