"""The validation report: HTML pages, SVG plots and JSON from validation results.

``write_report(validations, DIR, wall_time=...)`` writes the report of finished
validations; ``dynlab validate --report DIR`` opens ``labs.report.writer.staged_report``
before validating, so that the validation's workers make each page's parts right after
its run. The figures are drawn by the report's own SVG writer (labs/report/svgplot.py).
"""

from labs.report.writer import write_report

__all__ = ["write_report"]
