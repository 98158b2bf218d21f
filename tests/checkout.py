"""Paths in this source checkout that the installed package does not carry.

The tests run against the installed package (CI installs it with `pip install '.[test]'`,
not in editable mode), so anything outside the package, such as the instructors' reference
solutions, is found from this file's place in the checkout, never from ``labs.__file__``.
"""

from pathlib import Path

CHECKOUT = Path(__file__).resolve().parent.parent
#: the instructors' reference solutions, one ``<exercise>.py`` each (not in the wheel)
SOLUTIONS = CHECKOUT / "instructors" / "solutions"
