"""The case-file reference, generated from the pydantic models of ``sphflume.case.schema``.

Every key of a case file with its type, allowed values, default, unit and description comes from
``Case.model_json_schema()`` and the models' own defaults, so the page cannot drift from what
``sphflume validate`` accepts. The Sphinx extension writes the tables to
``docs/reference/_generated/case_file_keys.md`` when a build starts; ``docs/reference/case-file.md``
includes that file. ``python docs/_ext/case_reference.py`` prints the tables.
"""

from __future__ import annotations

import importlib
import json
import re
from pathlib import Path
from typing import Any

from generated_page import extension, write_if_changed

SCHEMA_MODULE = "sphflume.case.schema"
DOCS = Path(__file__).resolve().parent.parent
GENERATED = DOCS / "reference" / "_generated" / "case_file_keys.md"

# The unit is the description's parenthesised SI unit, "(m)", "(kg/m^3)", "(-)" for a ratio.
_UNIT = re.compile(r"\((-|[a-zA-Z]+(?:\^\d)?(?:/[a-zA-Z]+(?:\^\d)?)?)\)")
_UNITS = {"m", "s", "-", "m^2/s", "m/s^2", "kg/m^3", "m/s", "Pa", "m^2", "Hz", "rad", "kg"}


def _models() -> tuple[Any, dict[str, Any]]:
    module = importlib.import_module(SCHEMA_MODULE)
    return module, module.Case.model_json_schema()


def _case_models() -> dict[str, Any]:
    """Every pydantic model of ``sphflume.case`` by class name (the schema's sections are
    defined over several modules of it)."""
    from pydantic import BaseModel

    importlib.import_module(SCHEMA_MODULE)
    found, stack = {}, [BaseModel]
    while stack:
        for sub in stack.pop().__subclasses__():
            stack.append(sub)
            if sub.__module__.startswith("sphflume.case"):
                found[sub.__name__] = sub
    return found


def _escape(text: str) -> str:
    """Table-cell text: no pipes, no emphasis by '*', no math by '$', one line."""
    text = " ".join(str(text).split())
    return text.replace("|", "\\|").replace("*", "\\*").replace("$", "\\$").replace("<", "&lt;")


def _unit(description: str) -> str:
    for match in _UNIT.finditer(description):
        if match.group(1) in _UNITS:
            return match.group(1)
    return ""


def _ref_name(node: dict[str, Any]) -> str | None:
    ref = node.get("$ref")
    return ref.rsplit("/", 1)[-1] if ref else None


def _toml(value: Any) -> str:
    """A default as it would be written in TOML."""
    if value is None:
        return "not set"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k} = {_toml(v)}" for k, v in value.items()) + "}"
    if hasattr(value, "model_dump"):
        kind = getattr(value, "kind", None)
        if kind is not None:
            return "{kind = " + json.dumps(kind) + "}"
        return "the table's defaults"
    return repr(value)


def _type(node: dict[str, Any], defs: dict[str, Any]) -> str:
    """Type and allowed values of one property, in words."""
    if "const" in node:
        return f"`{json.dumps(node['const'])}`"
    if "enum" in node:
        return "one of " + ", ".join(f"`{json.dumps(v)}`" for v in node["enum"])
    if "discriminator" in node:
        kinds = sorted(node["discriminator"]["mapping"])
        return "table, `kind` one of " + ", ".join(f"`{json.dumps(k)}`" for k in kinds)
    name = _ref_name(node)
    if name:
        return "table"
    if "anyOf" in node:
        parts = [p for p in node["anyOf"] if p.get("type") != "null"]
        text = " or ".join(_type(p, defs) for p in parts)
        return text + " (may be left out)" if len(parts) < len(node["anyOf"]) else text
    kind = node.get("type")
    if kind == "array":
        if "prefixItems" in node:
            return "[" + ", ".join(_type(p, defs) for p in node["prefixItems"]) + "]"
        items = node.get("items", {})
        if _ref_name(items):
            return "array of tables"
        inner = _type(items, defs)
        text = f"list of {inner}"
        if "minItems" in node:
            text += f", at least {node['minItems']}"
        return text
    words = {"number": "number", "integer": "integer", "string": "string", "boolean": "boolean"}
    text = words.get(kind, kind or "any")
    limits = []
    for key, sign in (
        ("exclusiveMinimum", ">"),
        ("minimum", ">="),
        ("exclusiveMaximum", "<"),
        ("maximum", "<="),
    ):
        if key in node:
            value = node[key]
            limits.append(f"{sign} {value:g}" if isinstance(value, float) else f"{sign} {value}")
    if "minLength" in node:
        limits.append(f"at least {node['minLength']} character(s)")
    if "pattern" in node:
        limits.append(f"matching `{node['pattern']}`")
    return text + (" (" + ", ".join(limits) + ")" if limits else "")


def _default(model: Any, key: str) -> str:
    field = model.model_fields[key]
    if field.is_required():
        return "**required**"
    return f"`{_toml(field.get_default(call_default_factory=True))}`"


def _section(
    path: str,
    header: str,
    def_name: str,
    defs: dict[str, Any],
    module: Any,
    out: list[str],
    level: int,
    note: str = "",
) -> None:
    """One table of keys, then its sub-tables."""
    node = defs[def_name]
    model = _case_models()[def_name]
    out.append(f"{'#' * level} `{header}`")
    out.append("")
    doc = (model.__doc__ or "").strip()
    if doc and not doc.startswith("A case-file table"):
        out.append(_escape(doc.split("\n\n")[0]))
        out.append("")
    if note:
        out.append(note)
        out.append("")
    rows = []
    nested: list[tuple[str, dict[str, Any]]] = []
    properties = node.get("properties", {})
    order = sorted(properties, key=lambda k: k != "kind")  # kind first, then the model's order
    for key in order:
        prop = properties[key]
        description = prop.get("description", "")
        rows.append(
            f"| `{key}` | {_escape(_type(prop, defs))} | {_default(model, key)} | "
            f"{_unit(description)} | {_escape(description)} |"
        )
        is_array_of_tables = prop.get("type") == "array" and _ref_name(prop.get("items", {}))
        if _ref_name(prop) or "discriminator" in prop or is_array_of_tables:
            nested.append((key, prop))
    if rows:
        out.append("| key | type and allowed values | default | unit | description |")
        out.append("|---|---|---|---|---|")
        out.extend(rows)
    else:
        out.append("No keys besides `kind`.")
    out.append("")
    for key, prop in nested:
        _property(f"{path}.{key}", prop, defs, module, out, level + 1)


def _property(
    path: str,
    prop: dict[str, Any],
    defs: dict[str, Any],
    module: Any,
    out: list[str],
    level: int,
    lead: str = "",
) -> None:
    """A property whose value is a table: one model, an array of them, or a choice by ``kind``."""
    name = _ref_name(prop)
    if name is None and "anyOf" in prop:  # optional table
        for part in prop["anyOf"]:
            if _ref_name(part):
                name = _ref_name(part)
    if name:
        _section(path, f"[{path}]", name, defs, module, out, level, note=lead)
        return
    if prop.get("type") == "array":
        item = _ref_name(prop["items"])
        note = f"An array of tables: write `[[{path}]]` once per item. {lead}".strip()
        _section(path, f"[[{path}]]", item, defs, module, out, level, note=note)
        return
    mapping = prop["discriminator"]["mapping"]
    kinds = ", ".join(f"`{json.dumps(k)}`" for k in sorted(mapping))
    out.append(f"{'#' * level} `[{path}]`")
    out.append("")
    out.append(f"A choice by `kind`: {kinds}. {lead}".strip())
    out.append("")
    level += 1
    for kind in sorted(mapping):
        def_name = mapping[kind].rsplit("/", 1)[-1]
        _section(
            path,
            f"[{path}] kind = {json.dumps(kind)}",
            def_name,
            defs,
            module,
            out,
            level,
        )


def case_reference_markdown() -> str:
    """The reference tables of every case-file key, as MyST Markdown (headings from level 1;
    the page includes it with ``:heading-offset: 1``)."""
    module, schema = _models()
    defs = schema["$defs"]
    out = [
        "<!-- Generated from sphflume.case.schema by docs/_ext/case_reference.py; do not edit. -->",
        "",
    ]
    required = set(schema.get("required", []))
    for key, prop in schema["properties"].items():
        if key in required:
            state = "Required."
        elif "anyOf" in prop:
            state = "Optional: a case without it has none."
        elif prop.get("type") == "array":
            state = "Optional: none by default."
        else:
            default = module.Case.model_fields[key].get_default(call_default_factory=True)
            if getattr(default, "kind", None) is None:
                state = "Optional: left out, every key takes its default."
            else:
                state = f"Optional: default `{_toml(default)}`."
        description = prop.get("description")
        lead = state + (" " + _escape(description) if description else "")
        _property(key, prop, defs, module, out, 1, lead=lead)
    return "\n".join(out).rstrip() + "\n"


def schema_keys() -> set[str]:
    """Every key name of every table of the schema (for the tests)."""
    _, schema = _models()
    keys = set(schema["properties"])
    for node in schema["$defs"].values():
        keys.update(node.get("properties", {}))
    return keys


def write_generated(_app: Any = None) -> Path:
    """Write the tables where ``case-file.md`` includes them, only if they changed."""
    return write_if_changed(GENERATED, case_reference_markdown())


def setup(app: Any) -> dict[str, Any]:
    return extension(app, write_generated)


if __name__ == "__main__":
    print(case_reference_markdown())
