"""The validation report: HTML pages, SVG plots and JSON from validation results.

``write_report(validations, DIR, wall_time=...)`` is what ``dynlab validate --report DIR``
calls. matplotlib is imported only inside this package (Agg backend).
"""

from labs.report.writer import write_report

__all__ = ["write_report"]
