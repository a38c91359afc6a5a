"""The project's version: the installed package's, else (a source tree on the path, not installed) pyproject.toml's."""

import tomllib
from importlib import metadata
from pathlib import Path

__all__ = ["__version__"]


def _version() -> str:
    try:
        return metadata.version("reproduction")
    except metadata.PackageNotFoundError:
        with open(Path(__file__).resolve().parent.parent / "pyproject.toml", "rb") as f:
            return tomllib.load(f)["project"]["version"]


__version__ = _version()
