"""Scene files: TOML or JSON text to and from the plain data of `Scene.to_dict` / `Scene.from_dict` (docs/scenes.md).
Text that does not parse is an `InputError` that says which language and where."""

from __future__ import annotations

import json
import tomllib
from typing import Any

from reproduction.errors import InputError

#: How each language is read, and the error its reader raises.
READERS = {"JSON": (json.loads, json.JSONDecodeError), "TOML": (tomllib.loads, tomllib.TOMLDecodeError)}


def parse(text: str, language: str) -> Any:
    """The plain data of a scene written in `language` ("TOML" or "JSON")."""
    loads, error = READERS[language]
    try:
        return loads(text)
    except error as err:
        raise InputError(f"scene is not valid {language}: {err}") from None


def read(path: str) -> Any:
    """The plain data of a scene file (.toml, else JSON)."""
    try:
        with open(path, encoding="utf-8") as f:
            text = f.read()
    except OSError as err:
        raise InputError(f"cannot read the scene {path}: {err.strerror}") from None
    return parse(text, "TOML" if str(path).endswith(".toml") else "JSON")


def toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    return json.dumps(v)


def toml_text(data: dict) -> str:
    """A scene's plain data (`Scene.to_dict`: name, asks, then one table per part) as TOML."""
    d = dict(data)
    lines = [f"name = {toml_value(d.pop('name'))}", f"asks = {toml_value(d.pop('asks'))}"]
    for section, entries in d.items():
        lines.append(f"\n[{section}]")
        lines += [f"{k} = {toml_value(v)}" for k, v in entries.items()]
    return "\n".join(lines) + "\n"
