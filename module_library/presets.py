"""Module parameter presets as small JSON files (SI units), so a designer can keep and share
the parameter set of one module: {"format": "mbmap-module-preset", "version": 1,
"module": TYPE, "params": {NAME: VALUE}}. Saves are atomic."""
from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path

from mbmap.engine.errors import ModelError, ProjectFileError

from .registry import lookup

FORMAT, VERSION = "mbmap-module-preset", 1


def save_preset(path, module_type: str, params: dict) -> None:
    """Write the parameters of one module (validated first) to `path`, atomically."""
    cls = lookup(module_type)
    values = cls.validate(params)
    doc = {"format": FORMAT, "version": VERSION, "module": cls.name,
           "params": {k: values[k] for k in sorted(values)}}
    path = Path(path)
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent or ".")
    except OSError as exc:
        raise ProjectFileError(f"{path}: cannot write the preset ({exc.strerror or exc})") from None
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            json.dump(doc, f, indent=2, sort_keys=True)
            f.write("\n")
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except OSError as exc:
        Path(tmp).unlink(missing_ok=True)
        raise ProjectFileError(f"{path}: cannot write the preset ({exc.strerror or exc})") from None


def load_preset(path, module_type: str | None = None) -> tuple[str, dict]:
    """(module type name, validated parameters) from a preset file; with `module_type`, the
    preset must be for that type."""
    path = Path(path)
    try:
        doc = json.loads(path.read_text(encoding="utf-8"), parse_constant=_reject_constant)
    except OSError as exc:
        raise ProjectFileError(f"{path}: cannot read the preset ({exc.strerror or exc})") from None
    except (ValueError, UnicodeDecodeError) as exc:
        raise ProjectFileError(f"{path}: not a valid JSON preset ({' '.join(str(exc).split()[:12])})") from None
    except RecursionError:
        raise ProjectFileError(f"{path}: not a valid JSON preset (nested too deeply)") from None
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        raise ProjectFileError(f"{path}: not an MBMAP module preset (format '{FORMAT}' expected)")
    if doc.get("version") != VERSION:
        raise ProjectFileError(f"{path}: preset version {doc.get('version')!r} is not supported "
                               f"(this MBMAP reads version {VERSION})")
    name = doc.get("module")
    params = doc.get("params")
    if not isinstance(params, dict):
        raise ProjectFileError(f"{path}: 'params' must be an object of parameter values")
    try:
        cls = lookup(name)
        if module_type is not None and lookup(module_type) is not cls:
            raise ProjectFileError(f"{path}: the preset is for module type '{cls.name}', "
                                   f"not '{lookup(module_type).name}'")
        return cls.name, cls.validate(params, f"preset {path} ({cls.name})")
    except ModelError as exc:
        raise ProjectFileError(str(exc) if str(path) in str(exc) else f"{path}: {exc}") from None


def _reject_constant(token):
    raise ValueError(f"{token} is not a number MBMAP accepts")


__all__ = ["save_preset", "load_preset"]
