"""Batch runs: many cases, or one case over a sweep of values, run in parallel worker processes
(or on a Dask cluster), with one progress display and one table of their summaries.

Three steps, each usable on its own: :func:`plan` validates every case of the batch before any
runs and decides what each output folder needs (run, skip, start over); :func:`execute` runs the
jobs and never stops at a failed one; :func:`rows` and :func:`write_tables` gather the summaries
into ``DIR/batch.csv`` and ``DIR/batch.md``. This package's namespace is that API
(``from sphflume import batch; batch.plan(...)``); the modules are planning, runner and table.
"""

from sphflume.batch.planning import (
    Job,
    Outcome,
    PlanError,
    parse_sweep,
    plan,
    read_summary,
    with_threads,
)
from sphflume.batch.runner import default_threads, execute, pass_stop_on, run_job, stopping_signals
from sphflume.batch.table import (
    COLUMNS,
    MARKDOWN_HEADERS,
    format_cell,
    markdown_table,
    read_table,
    rows,
    write_tables,
)

__all__ = [
    "COLUMNS",
    "MARKDOWN_HEADERS",
    "Job",
    "Outcome",
    "PlanError",
    "default_threads",
    "execute",
    "format_cell",
    "markdown_table",
    "parse_sweep",
    "pass_stop_on",
    "plan",
    "read_summary",
    "read_table",
    "rows",
    "run_job",
    "stopping_signals",
    "write_tables",
    "with_threads",
]
