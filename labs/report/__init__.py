"""The validation report: HTML pages, SVG plots and JSON from validation results.

``write_report(validations, DIR, wall_time=...)`` is what ``dynlab validate --report DIR``
calls. Its figures are drawn by its own SVG writer (labs/report/svgplot.py): no matplotlib.
"""

from labs.report.writer import write_report

__all__ = ["write_report"]
