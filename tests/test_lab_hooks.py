"""A fault in a lab's own hooks is one line naming the system and the hook, exit 4.

A test-only lab, a subclass of the real ``fall`` lab that is never registered, carries a
real bug in one hook (a string written into a mass through MuJoCo's spec: the bindings
raise TypeError; a comparison of a parameter with None in ``check()``). The engine and
the CLI must report it as the lab's fault (:class:`MeasurementFailed`, exit 4), naming the
system, the hook and the line, and never print a traceback; an ``InputError`` a
``check()`` raises on purpose still means bad input (exit 2).
"""

from __future__ import annotations

import pytest

import labs.cli
from labs.engine import compare
from labs.engine.errors import InputError, MeasurementFailed
from labs.engine.system import Registry
from labs.particles.fall import Fall


class BrokenEdit(Fall):
    name = "broken_edit"

    def edit(self, spec, p):  # noqa: ANN001 - the hook's signature
        super().edit(spec, p)
        spec.body("linear").mass = "heavy"  # a bug: MuJoCo's bindings raise TypeError


class BrokenCheck(Fall):
    name = "broken_check"

    def check(self, p):  # noqa: ANN001
        if p.mass > None:  # a bug: TypeError, '>' between float and None
            raise InputError("never reached")


class RefusingCheck(Fall):
    name = "refusing_check"

    def check(self, p):  # noqa: ANN001
        raise InputError("mass = 1 kg is refused by this test lab: give another mass")


def test_the_real_lab_runs():
    """The subclasses differ from a working lab only in the broken hook."""
    assert compare.run(Fall(), {"at_time": 0.5}).passed


@pytest.mark.parametrize(("lab", "hook"), [(BrokenEdit(), "edit"), (BrokenCheck(), "check")])
def test_a_broken_hook_is_the_labs_fault(lab, hook):
    with pytest.raises(MeasurementFailed) as caught:
        compare.run(lab)
    message = str(caught.value)
    assert message.startswith(f"{lab.name}: the lab's {hook}() hook failed")
    assert "TypeError" in message
    assert "tests/test_lab_hooks.py line" in message
    assert "\n" not in message
    assert caught.value.exit_code == 4


def test_validate_names_the_hook_too():
    with pytest.raises(MeasurementFailed, match=r"broken_edit: the lab's edit\(\) hook failed"):
        compare.validate(BrokenEdit())


def test_an_input_error_from_check_is_still_bad_input():
    with pytest.raises(InputError, match="refused by this test lab"):
        compare.run(RefusingCheck())


def _cli(monkeypatch, capsys, lab, *args):
    registry = Registry()
    registry.add(lab)
    monkeypatch.setattr(labs.cli, "_registry", lambda: registry)
    code = labs.cli.main(["run", lab.name, *args])
    return code, capsys.readouterr()


@pytest.mark.parametrize(("lab", "hook"), [(BrokenEdit(), "edit"), (BrokenCheck(), "check")])
def test_the_cli_prints_one_line_and_exits_4(monkeypatch, capsys, lab, hook):
    code, out = _cli(monkeypatch, capsys, lab)
    assert code == 4
    assert out.err.startswith(f"dynlab: {lab.name}: the lab's {hook}() hook failed")
    assert out.err.count("\n") == 1
    assert "Traceback" not in out.err
    assert out.out == ""


def test_the_cli_refusal_is_exit_2(monkeypatch, capsys):
    code, out = _cli(monkeypatch, capsys, RefusingCheck())
    assert code == 2
    assert "refused by this test lab" in out.err
