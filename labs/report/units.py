"""Units as users write them: ``m/s²`` for ``m/s^2``, nothing for a dimensionless ``1``."""

from __future__ import annotations

import re

_SUPERSCRIPT = str.maketrans("0123456789-", "⁰¹²³⁴⁵⁶⁷⁸⁹⁻")
_POWER = re.compile(r"\^\(?(-?\d+)\)?")


def unit_text(unit: str) -> str:
    """``unit`` for display: powers as superscripts; "" for a dimensionless quantity
    (declared as "1" or "-")."""
    unit = (unit or "").strip()
    if unit in ("1", "-", ""):
        return ""
    return _POWER.sub(lambda m: m.group(1).translate(_SUPERSCRIPT), unit)


def axis_label(name: str, unit: str) -> str:
    """An axis label: the quantity and its unit, "(dimensionless)" for a ratio."""
    shown = unit_text(unit)
    return f"{name} ({shown})" if shown else f"{name} (dimensionless)"
