"""Math in the labs' text: TeX between ``$...$`` in descriptions, notes and reasons.

The report typesets each span as MathML (labs/report/pages.py); a terminal shows the TeX
as written with the dollars dropped (:func:`plain`). One pattern for both, so the two
never disagree about where a formula starts and ends.
"""

from __future__ import annotations

import re
from typing import Any

#: one ``$...$`` span (no nesting; a lone dollar is left as it is)
MATH = re.compile(r"\$([^$]+)\$")


def plain(value: Any) -> str:
    """``value`` as text for a terminal: each ``$...$`` span's TeX kept, the dollars dropped."""
    return MATH.sub(lambda m: m.group(1), str(value))
