"""The MBMAP version recorded in every file this package writes.

From the installed distribution's metadata when MBMAP is installed; otherwise (running from a
source tree) from the repository's pyproject.toml; "unknown" when neither can be read.
"""
from __future__ import annotations

import tomllib
from importlib import metadata
from pathlib import Path


def _version() -> str:
    pyproject = Path(__file__).resolve().parent.parent / "pyproject.toml"
    try:
        with open(pyproject, "rb") as fh:
            data = tomllib.load(fh)
        if data.get("project", {}).get("name") == "mbmap":
            return str(data["project"]["version"])
    except (OSError, tomllib.TOMLDecodeError, KeyError):
        pass
    try:
        return metadata.version("mbmap")
    except metadata.PackageNotFoundError:
        return "unknown"


MBMAP_VERSION: str = _version()
