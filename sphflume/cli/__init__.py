"""The `sphflume` command line: one module per subcommand, wired here. No physics lives here.

Each subcommand module defines one typer function of the subcommand's name and keeps its heavy
imports (numba, the solver) inside it, so that ``sphflume --help`` starts at once. A new
subcommand is a new module here and one ``app.command()(module.function)`` line below; a group
of subcommands (``sphflume export openfoam``) is a module with its own ``typer.Typer()`` added
with ``app.add_typer(module.app, name=...)``.
"""

from __future__ import annotations

import typer

from sphflume.cli import batch, export, init, reanalyse, report, run, study, validate

app = typer.Typer(
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    help="sphflume: a numerical wave flume (2D weakly-compressible SPH).",
)
# in the order `sphflume --help` lists them
app.command()(validate.validate)
app.command()(init.init)
app.command()(run.run)
app.command()(batch.batch)
app.command()(study.study)
app.command()(report.report)
app.command()(reanalyse.reanalyse)
app.add_typer(export.app, name="export")


def main() -> None:  # pragma: no cover - console entry point
    app()
