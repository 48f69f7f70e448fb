"""Plugins through the `mbmap.modules` entry points, as installed distributions (dist-info
folders on the path of a subprocess): the worked example of docs/plugins.md registers and
builds; a plugin that fails to import, or whose module number clashes with a built-in, is
skipped with one warning naming its distribution, and every other command keeps working."""
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "docs" / "plugin-example"

BROKEN = '''raise ImportError("the gripper driver library libgrip.so is not installed")\n'''
CLASH = '''from mbmap.module_library.serial import ConstantLink


class MySevenBar(ConstantLink):
    number, name, title = 8, "my_seven_bar", "Not really a seven-bar"
'''


def _distribution(site: Path, name: str, version: str, entry_points: dict) -> None:
    info = site / f"{name.replace('-', '_')}-{version}.dist-info"
    info.mkdir()
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {name}\nVersion: {version}\n")
    lines = ["[mbmap.modules]", *(f"{k} = {v}" for k, v in entry_points.items())]
    (info / "entry_points.txt").write_text("\n".join(lines) + "\n")


@pytest.fixture
def site(tmp_path):
    """A folder holding three installed plugins: the guide's example, a broken one, a clash."""
    site = tmp_path / "site"
    site.mkdir()
    shutil.copytree(EXAMPLE / "mbmap_bracket", site / "mbmap_bracket")
    project = tomllib.loads((EXAMPLE / "pyproject.toml").read_text())["project"]
    _distribution(site, project["name"], project["version"], project["entry-points"]["mbmap.modules"])
    (site / "broken_plugin.py").write_text(BROKEN)
    _distribution(site, "broken-plugin", "0.1", {"gripper": "broken_plugin:Gripper"})
    (site / "clash_plugin.py").write_text(CLASH)
    _distribution(site, "clash-plugin", "2.0", {"my_seven_bar": "clash_plugin:MySevenBar"})
    return site


def mbmap(site, *argv, cwd):
    import os
    env = dict(os.environ, PYTHONPATH=str(site))
    return subprocess.run([sys.executable, "-m", "mbmap", *map(str, argv)], capture_output=True,
                          text=True, timeout=120, cwd=cwd, env=env)


def test_bad_plugins_are_skipped_with_one_warning_each(site, tmp_path):
    r = mbmap(site, "modules", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert " 42  right_angle_bracket" in r.stdout and "  8  seven_bar" in r.stdout
    assert "gripper" not in r.stdout and "my_seven_bar" not in r.stdout
    warnings = r.stderr.strip().splitlines()
    assert len(warnings) == 2, r.stderr
    broken = next(w for w in warnings if "gripper" in w)
    clash = next(w for w in warnings if "my_seven_bar" in w)
    assert "plugin 'broken-plugin 0.1'" in broken and "libgrip.so is not installed" in broken
    assert "plugin 'clash-plugin 2.0'" in clash and "module number 8" in clash


def test_other_commands_keep_working_and_the_example_builds(site, tmp_path):
    shutil.copy(ROOT / "resources" / "examples" / "t3_776.h5", tmp_path / "t3.h5")
    r = mbmap(site, "info", "t3.h5", cwd=tmp_path)
    assert r.returncode == 0 and "T3-776" in r.stdout, r.stderr
    r = mbmap(site, "new", "arm.h5", "--modules", "2 42 3", "--run", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    r = mbmap(site, "new", "bad.h5", "--modules", "2 gripper", cwd=tmp_path)
    assert r.returncode == 2 and not (tmp_path / "bad.h5").exists()
    assert "module type 'gripper' is not available: plugin 'broken-plugin 0.1'" in r.stderr


def test_example_bracket_is_a_turned_constant_link(site, tmp_path):
    """The bracket places the next module as a constant link 0.15 m long turned 90° about y
    does: the same tool path on a turntable."""
    code = ("import math, numpy as np; from mbmap.module_library.robot import RobotSpec, ModuleSpec;"
            "from mbmap.engine.measures import tool_kinematics;"
            "a = RobotSpec.from_sequence('2 42 0').build();"
            "b = RobotSpec(modules=(ModuleSpec('base_revolute'), ModuleSpec('constant_link',"
            " {'out_z': 0.15, 'out_b': math.pi / 2}), ModuleSpec('constant_link')),"
            " connections=((0, 0, 0), (0, 0, 0))).build();"
            "q = np.linspace(-1, 1, 5)[:, None];"
            "pa, pb = (tool_kinematics(m, q)['position'] for m in (a, b));"
            "print(np.abs(pa - pb).max(), np.ptp(pa[:, 0]))")
    import os
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60,
                       cwd=tmp_path, env=dict(os.environ, PYTHONPATH=str(site)))
    assert r.returncode == 0, r.stderr
    difference, spread = map(float, r.stdout.split())
    assert difference < 1e-12 and spread > 0.1
