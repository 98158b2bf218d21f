"""What students hand in and grading a class: notebooks, exercise names, `dynlab grade` on a
folder of right, wrong, broken and malicious submissions, Gradescope's document, and the
wheel without the reference solutions."""

from __future__ import annotations

import csv
import json
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import nbformat
from checkout import SOLUTIONS

import labs.exercises as exercises
from labs.exercises.checker import check_file
from labs.exercises.submission import notebook_cells, script_cells

ROOT = Path(__file__).resolve().parents[1]
SOLUTION = SOLUTIONS / "pendulum.py"

WRONG = SOLUTION.read_text().replace(
    "return 4 * math.sqrt(length / g) * ellipk(k * k)",
    "return 2 * math.pi * math.sqrt(length / g)",  # the small-angle formula
)
BROKEN = "import math\ndef period(length, g, amplitude)\n    return 1\n"
MALICIOUS = """
import os
for _ in range(20):
    try:
        if os.fork() == 0:
            os.execvp("sleep", ["sleep", "777.25"])
    except OSError:
        break
while True:
    pass
"""


def strict_json(text: str):
    def refuse(constant: str):
        raise AssertionError(f"{constant} in a JSON document")

    return json.loads(text, parse_constant=refuse)


def pendulum_notebook(*, extra_cells: list[str] = (), wrong: bool = False):
    """The pendulum worksheet as a notebook with the reference answers in its task cells."""
    from test_exercises import worksheet_with_solutions

    notebook = worksheet_with_solutions("pendulum")
    notebook.cells.pop()  # the in-notebook self-check the test helper appends
    if wrong:
        for cell in notebook.cells:
            if cell.source.startswith("import") and "def period(" in cell.source:
                cell.source = cell.source.replace(
                    "ellipk(k * k)", "ellipk(k)"
                )  # modulus for parameter
    for source in extra_cells:
        notebook.cells.insert(2, nbformat.v4.new_code_cell(source))
    return notebook


def test_a_worksheet_handed_in_as_a_notebook_is_graded(tmp_path):
    """It used to fail every task with "NameError: name 'null' is not defined"."""
    notebook = pendulum_notebook(
        extra_cells=[
            "%matplotlib inline\n!pip install nothing-at-all\nimport math",
            "%%capture\nthis cell is a cell magic, not Python",
        ]
    )
    path = tmp_path / "ada.ipynb"
    nbformat.write(notebook, path)
    assert "null" in path.read_text()  # a real notebook: JSON with nulls in it
    reports = check_file(exercises.get("pendulum"), path)
    assert all(r.passed for r in reports), [(r.task, r.message) for r in reports]


def test_a_wrong_notebook_gets_its_hint_and_the_cell_of_an_error(tmp_path):
    notebook = pendulum_notebook(wrong=True)
    notebook.cells.append(
        nbformat.v4.new_code_cell("def center_of_percussion(bar_length, pivot_offset):\n  1/0")
    )
    path = tmp_path / "bob.ipynb"
    nbformat.write(notebook, path)
    reports = {r.task: r for r in check_file(exercises.get("pendulum"), path)}
    assert reports["period"].status == "wrong" and "parameter m = k^2" in reports["period"].hint
    message = reports["center_of_percussion"].message
    assert "ZeroDivisionError" in message and f"cell {len(notebook.cells)}, line 2" in message
    assert reports["small_angle_period"].passed


def test_magics_and_markdown_are_not_run():
    cells = notebook_cells(
        json.dumps(
            {
                "cells": [
                    {"cell_type": "markdown", "source": ["# title"]},
                    {"cell_type": "code", "source": ["%time x = 1\n", "y = 2\n"]},
                    {"cell_type": "code", "source": "%%bash\necho hi"},
                ],
                "nbformat": 4,
            }
        )
    )
    assert [(c.label, c.source) for c in cells] == [("cell 2", "\ny = 2")]
    script = script_cells("# %%\nx = 1\n# %% [markdown]\n# text\n# %%\n!ls\ny = 2\n")
    assert [(c.label, c.source, c.first_line) for c in script] == [
        ("cell 1", "x = 1", 2),
        ("cell 3", "\ny = 2", 6),
    ]


def test_not_a_notebook_is_refused(dynlab, tmp_path):
    path = tmp_path / "x.ipynb"
    path.write_text("{not json")
    result = dynlab("check", "pendulum", str(path))
    assert result.code == 2 and "not a Jupyter notebook" in result.stderr
    other = tmp_path / "x.txt"
    other.write_text("")
    result = dynlab("check", "pendulum", str(other))
    assert result.code == 2 and ".py or .ipynb" in result.stderr


def test_exercise_names_are_listed_and_a_near_miss_is_suggested(dynlab, tmp_path):
    listed = dynlab("check", "--list", "--json").json()
    assert {e["name"] for e in listed["exercises"]} == set(exercises.names())
    text = dynlab("check", "--list")
    assert text.code == 0 and "rolling_disk" in text.stdout
    miss = dynlab("check", "rolling", str(SOLUTION))
    assert miss.code == 2 and "did you mean 'rolling_disk'?" in miss.stderr
    assert miss.stdout == ""


def test_gradescope_document(dynlab, tmp_path):
    path = tmp_path / "student.py"
    path.write_text(WRONG)
    results = tmp_path / "results" / "results.json"
    run = dynlab("check", "pendulum", str(path), "--gradescope", str(results))
    assert run.code == 1, run.stderr
    document = strict_json(results.read_text())
    assert {"score", "max_score", "tests", "output"} <= set(document)
    assert document["max_score"] == 4.0 and document["score"] == 3.0
    assert len(document["tests"]) == 4
    for test in document["tests"]:
        assert {"name", "score", "max_score", "output", "status"} <= set(test)
        assert test["status"] == ("passed" if test["score"] == test["max_score"] else "failed")
    period = next(t for t in document["tests"] if t["name"].startswith("period("))
    assert period["score"] == 0.0 and "small-angle formula" in period["output"]
    assert sum(t["score"] for t in document["tests"]) == document["score"]
    # Gradescope's upload folder holds the one file: the folder is accepted too
    upload = tmp_path / "submission"
    upload.mkdir()
    shutil.copy(SOLUTION, upload / "answers.py")
    run = dynlab("check", "pendulum", str(upload), "--gradescope", str(results))
    assert run.code == 0 and strict_json(results.read_text())["score"] == 4.0
    # nothing to grade: the student still gets a document saying why, with 0 points
    (upload / "notes.py").write_text("")
    run = dynlab("check", "pendulum", str(upload), "--gradescope", str(results))
    assert run.code == 2 and "hand in one" in run.stderr
    document = strict_json(results.read_text())
    assert document["score"] == 0.0 and document["max_score"] == 4.0
    assert all("hand in one" in t["output"] for t in document["tests"])


def test_unwritable_outputs_are_refused_before_grading(dynlab, tmp_path):
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    result = dynlab("check", "pendulum", str(SOLUTION), "--gradescope", f"{blocker}/r.json")
    assert result.code == 2 and "cannot write" in result.stderr and result.stdout == ""
    folder = tmp_path / "class"
    folder.mkdir()
    shutil.copy(SOLUTION, folder / "ada.py")
    result = dynlab("grade", "pendulum", str(folder), "--out", f"{blocker}/grades")
    assert result.code == 2 and "cannot write the output folder" in result.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a_file", "class"]


def test_grade_a_class_of_right_wrong_broken_and_malicious_submissions(dynlab, tmp_path):
    folder = tmp_path / "class"
    folder.mkdir()
    shutil.copy(SOLUTION, folder / "ada.py")
    (folder / "bob.py").write_text(WRONG)
    (folder / "cy.py").write_text(BROKEN)
    (folder / "dee.py").write_text(MALICIOUS)
    (folder / "eve").mkdir()
    nbformat.write(pendulum_notebook(wrong=True), folder / "eve" / "lab.ipynb")
    (folder / "eve" / ".ipynb_checkpoints").mkdir()
    (folder / "eve" / ".ipynb_checkpoints" / "lab-checkpoint.ipynb").write_text("{}")
    (folder / "fay").mkdir()
    (folder / "fay" / "one.py").write_text("")
    (folder / "fay" / "two.py").write_text("")
    out = tmp_path / "grades"
    result = dynlab(
        "grade", "pendulum", str(folder), "--jobs", "2", "--time-limit", "5", "--out", str(out)
    )
    assert result.code == 0, result.stderr
    with open(out / "scores.csv") as f:
        rows = {row["student"]: row for row in csv.DictReader(f)}
    assert set(rows) == {"ada", "bob", "cy", "dee", "eve", "fay"}
    assert {s: int(r["score"]) for s, r in rows.items()} == {
        "ada": 4,
        "bob": 3,
        "cy": 0,
        "dee": 0,
        "eve": 3,
        "fay": 0,
    }
    assert rows["bob"]["period"] == "0" and rows["bob"]["bar_period"] == "1"
    assert "2 files" in rows["fay"]["problem"]
    feedback = {p.stem: p.read_text() for p in (out / "feedback").iterdir()}
    assert set(feedback) == set(rows)
    assert "small-angle formula" in feedback["bob"]
    assert "parameter m = k^2" in feedback["eve"]
    assert "does not run: SyntaxError" in feedback["cy"]
    assert "did not finish loading" in feedback["dee"]
    summary = strict_json((out / "summary.json").read_text())
    most_missed = summary["tasks"][0]
    assert most_missed["task"] == "period" and most_missed["missed"] == 5
    assert summary["students"] == 6 and summary["all_right"] == 1
    assert "period: missed by 5 of 6" in (out / "summary.txt").read_text()
    # the malicious submission's grandchildren did not outlive the grading
    sleepers = subprocess.run(["pgrep", "-f", "sleep 777.25"], capture_output=True, text=True)
    assert sleepers.stdout == ""


def test_the_wheel_carries_no_solutions(tmp_path):
    build = tmp_path / "src"
    shutil.copytree(ROOT, build, ignore=shutil.ignore_patterns(".git", "*.egg-info", "build"))
    subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "wheel",
            "--no-deps",
            "--no-build-isolation",
            "-q",
            str(build),
            "-w",
            str(tmp_path / "w"),
        ],
        check=True,
        capture_output=True,
    )
    (wheel,) = (tmp_path / "w").glob("dynlab-*.whl")  # what `unzip -l` lists
    names = zipfile.ZipFile(wheel).namelist()
    assert any(n.startswith("labs/exercises/worksheets/pendulum.py") for n in names)
    assert "labs/exercises/checker.py" in names
    assert not [n for n in names if "solutions" in n or n.startswith("instructors")], names
