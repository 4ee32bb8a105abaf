"""Reports of a run: ``report.json``, ``junit.xml`` and PNG plots, in one directory.

Writers are functions over the plain results of :mod:`bench.report.results`; the runner uses a
:class:`ReportWriter`, which rewrites the files atomically after every scenario.
"""

from bench.report.files import atomic_write_bytes, atomic_write_text
from bench.report.json_report import (
    REPORT_JSON,
    Report,
    read_report,
    report_dict,
    write_report_json,
)
from bench.report.junit import JUNIT_XML, failure_message, junit_xml, write_junit
from bench.report.results import CheckResult, Ending, ScenarioResult, SideSeries, Timeseries
from bench.report.show import exit_code, format_table
from bench.report.writer import ReportWriter, slug

__all__ = [
    "JUNIT_XML",
    "REPORT_JSON",
    "CheckResult",
    "Ending",
    "Report",
    "ReportWriter",
    "ScenarioResult",
    "SideSeries",
    "Timeseries",
    "atomic_write_bytes",
    "atomic_write_text",
    "exit_code",
    "failure_message",
    "format_table",
    "junit_xml",
    "read_report",
    "report_dict",
    "slug",
    "write_junit",
    "write_report_json",
]
