"""The package as a user installs it: a wheel built from the source tree holds one top-level
package `mbmap` with every subpackage, the examples as package data, py.typed and the licence;
installed (non-editable, no dependencies: those of this environment are visible to it, as
with --system-site-packages; a .pth file adds the running virtualenv's, since .pth-added
folders are not scanned for the editable install's finder) into a throwaway environment it
runs from another directory:
`python -m mbmap --version`, `mbmap run` on a copy of a bundled example, and `mbmap gui
--screenshot` on the bundled T3-776 example (no project argument)."""
import os
import shutil
import subprocess
import sys
import sysconfig
import venv
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SUBPACKAGES = ["mbmap", "mbmap/engine", "mbmap/module_library", "mbmap/projects", "mbmap/app",
               "mbmap/app/widgets", "mbmap/examples"]
SKIP = shutil.ignore_patterns(".git", "build", "dist", "*.egg-info", "__pycache__", "tests",
                              "benchmarks", ".pytest_cache", "out")


def run_in(*argv, **kw):
    return _run(argv, **kw)


def _run(argv, **kw):
    r = subprocess.run([str(a) for a in argv], capture_output=True, text=True, timeout=120, **kw)
    assert r.returncode == 0, f"{argv}: {r.stdout}\n{r.stderr}"
    return r


@pytest.fixture(scope="module")
def wheel(tmp_path_factory):
    """A wheel built from a copy of the source tree (so the build writes nothing here)."""
    work = tmp_path_factory.mktemp("wheel")
    src = work / "src"
    shutil.copytree(ROOT, src, ignore=SKIP)
    env = dict(os.environ)
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    _run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q",
          "-w", work / "dist", src], env=env)
    (path,) = (work / "dist").glob("mbmap-*.whl")
    return path


def test_wheel_contents(wheel):
    names = zipfile.ZipFile(wheel).namelist()
    tops = {n.split("/")[0] for n in names if not n.split("/")[0].endswith(".dist-info")}
    assert tops == {"mbmap"}
    for package in SUBPACKAGES:
        assert f"{package}/__init__.py" in names, package
    for example in ("t3_776.h5", "puma560.h5", "scara.h5", "five_bar_arm.h5", "t3_776_sweep.json"):
        assert f"mbmap/examples/{example}" in names, example
    assert "mbmap/py.typed" in names
    info = next(n for n in names if n.endswith(".dist-info/METADATA"))
    meta = zipfile.ZipFile(wheel).read(info).decode()
    assert "License-Expression: MIT" in meta and "Requires-Dist: numpy>=2.0" in meta
    assert any(n.endswith(".dist-info/licenses/LICENSE") for n in names)
    points = zipfile.ZipFile(wheel).read(info.replace("METADATA", "entry_points.txt")).decode()
    assert "[mbmap.modules]" in points and "seven_bar = mbmap.module_library.closed:SevenBar" in points


def test_installed_wheel_runs_from_another_directory(wheel, tmp_path):
    env_dir = tmp_path / "env"
    venv.EnvBuilder(system_site_packages=True, with_pip=False).create(env_dir)
    python = env_dir / "bin" / "python"
    if sys.prefix != sys.base_prefix:         # the dependencies of the environment running this
        site = run_in(python, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])")
        outer = {sysconfig.get_paths()[k] for k in ("purelib", "platlib")}
        Path(site.stdout.strip(), "outer-dependencies.pth").write_text("\n".join(sorted(outer)) + "\n")
    _run([sys.executable, "-m", "pip", "--python", python, "install", "-q", "--no-deps", wheel])
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH",)}
    env["QT_QPA_PLATFORM"] = env.get("QT_QPA_PLATFORM", "offscreen")
    run = lambda *a: _run(a, cwd=elsewhere, env=env)  # noqa: E731

    where = run(python, "-c", "import mbmap, mbmap.examples as e; print(mbmap.__file__); "
                "print(e.example_path('scara.h5')); from mbmap.app.main import EXAMPLE; "
                "print(EXAMPLE)").stdout.split()
    assert all(Path(p).is_relative_to(env_dir) for p in where), where     # not this source tree
    assert Path(where[2]).name == "t3_776.h5" and Path(where[2]).is_file()   # what gui opens
    assert run(python, "-m", "mbmap", "--version").stdout.strip().startswith("mbmap 0.")

    mbmap = env_dir / "bin" / "mbmap"
    shutil.copy(where[1], elsewhere / "scara.h5")
    out = run(mbmap, "run", "scara.h5").stdout
    assert "'default':" in out and "samples" in out

    shot = elsewhere / "shot.png"
    run(mbmap, "gui", "--screenshot", shot)
    assert shot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and shot.stat().st_size > 20_000
