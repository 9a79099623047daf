"""The command reference, generated from the ``sphflume`` command itself.

The commands, their arguments, options, defaults and help come from the typer application that
``pyproject.toml``'s ``[project.scripts]`` names, so the page follows the command as it is. The
Sphinx extension writes ``docs/reference/_generated/cli_commands.md`` when a build starts;
``docs/reference/cli.md`` includes it. ``python docs/_ext/cli_reference.py`` prints it.
"""

from __future__ import annotations

import importlib
import inspect
import tomllib
from pathlib import Path
from typing import Any

from generated_page import extension, write_if_changed

ROOT = Path(__file__).resolve().parents[2]
GENERATED = ROOT / "docs" / "reference" / "_generated" / "cli_commands.md"


def _application() -> Any:
    """The typer application of the ``sphflume`` console script, as a click group."""
    import typer

    scripts = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["scripts"]
    module_name, _, attribute = scripts["sphflume"].partition(":")
    app = getattr(importlib.import_module(module_name), attribute)
    return typer.main.get_command(app)


def _cell(text: Any) -> str:
    text = " ".join(str(text).split())
    return text.replace("|", "\\|").replace("*", "\\*").replace("$", "\\$").replace("<", "&lt;")


def _parameter_row(param: Any) -> str:
    if param.param_type_name == "argument":
        name = f"`{(param.metavar or param.name).upper()}`"
        if getattr(param, "nargs", 1) == -1:
            name += " ..."
    else:
        names = list(param.opts) + list(getattr(param, "secondary_opts", []) or [])
        name = " / ".join(f"`{n}`" for n in names)
    required = "yes" if param.required else ""
    default = param.default
    if param.required or default is None or default == () or default == []:
        shown = ""
    elif isinstance(default, bool):
        secondary = list(getattr(param, "secondary_opts", []) or [])
        shown = f"`{param.opts[0]}`" if default else (f"`{secondary[0]}`" if secondary else "off")
    else:
        shown = f"`{default}`"
    help_text = getattr(param, "help", "") or ""
    if getattr(param, "multiple", False):
        help_text += " May be given more than once."
    return f"| {name} | {required} | {shown} | {_cell(help_text)} |"


def cli_reference_markdown() -> str:
    """Every command with its help, arguments and options, as MyST Markdown (headings from level 1;
    the page includes it with ``:heading-offset: 1``)."""
    group = _application()
    out = [
        "<!-- Generated from the sphflume command by docs/_ext/cli_reference.py; do not edit. -->",
        "",
    ]
    for name, command in group.commands.items():
        if getattr(command, "hidden", False):
            continue
        out.append(f"# `sphflume {name}`")
        out.append("")
        help_text = inspect.cleandoc(command.help or "")
        paragraphs = [" ".join(p.split()) for p in help_text.split("\n\n") if p.strip()]
        for paragraph in paragraphs:
            out.append(_cell(paragraph).replace("\\|", "|"))
            out.append("")
        params = [p for p in command.params if p.name != "help"]
        if params:
            out.append("| argument or option | required | default | what it does |")
            out.append("|---|---|---|---|")
            out.extend(_parameter_row(p) for p in params)
            out.append("")
    return "\n".join(out).rstrip() + "\n"


def command_names() -> list[str]:
    """The subcommands of ``sphflume`` (for the tests)."""
    return [n for n, c in _application().commands.items() if not getattr(c, "hidden", False)]


def write_generated(_app: Any = None) -> Path:
    return write_if_changed(GENERATED, cli_reference_markdown())


def setup(app: Any) -> dict[str, Any]:
    return extension(app, write_generated)


if __name__ == "__main__":
    print(cli_reference_markdown())
