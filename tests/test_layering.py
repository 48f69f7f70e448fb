"""The layering contract of docs/architecture.md: engine/ and module_library/ never import Qt,
pyqtgraph or h5py; projects/ never imports Qt. Checked on the source (every import statement)
and at run time (importing the layer pulls none of them in)."""
import ast
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
FORBIDDEN = {"engine": {"PySide6", "pyqtgraph", "h5py", "OpenGL"},
             "module_library": {"PySide6", "pyqtgraph", "h5py", "OpenGL", "projects", "app"},
             "projects": {"PySide6", "pyqtgraph", "OpenGL"}}


def imports(path: Path):
    tree = ast.parse(path.read_text(encoding="utf-8"))
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            yield from (_layer_of(a.name) for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            yield _layer_of(node.module)


def _layer_of(module: str) -> str:
    """The top-level name an import reaches: `mbmap.engine.tree` -> `engine`, `h5py.h5f` -> `h5py`."""
    parts = module.split(".")
    return parts[1] if parts[0] == "mbmap" and len(parts) > 1 else parts[0]


@pytest.mark.parametrize("layer", sorted(FORBIDDEN))
def test_source_imports(layer):
    bad = [(p.relative_to(ROOT), m) for p in (ROOT / layer).rglob("*.py") for m in imports(p)
           if m in FORBIDDEN[layer]]
    if layer == "projects":   # the CLI's `gui` command imports the app lazily, inside a function
        bad = [b for b in bad if b[1] != "app"]
    assert not bad, f"{layer} imports {bad}"


def test_engine_import_pulls_in_no_gui_or_hdf5():
    code = ("import sys, mbmap.engine.evaluate, mbmap.engine.actuator_space, mbmap.module_library.catalog; "
            "print(sorted(m for m in ('PySide6', 'pyqtgraph', 'h5py') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == "[]"
