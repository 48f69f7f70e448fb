"""docs/modules.md is the generated module reference (frames tables included) and every module
has its generated figure."""
from pathlib import Path

from mbmap.module_library import all_types, lookup
from mbmap.module_library.reference import markdown

DOCS = Path(__file__).resolve().parents[2] / "docs"


def test_modules_md_is_current():
    assert (DOCS / "modules.md").read_text(encoding="utf-8").rstrip("\n") == markdown().rstrip("\n")


def test_every_module_has_its_figure_and_frames_table():
    text = markdown()
    for name in all_types():
        cls = lookup(name)
        png = DOCS / "figures" / f"module_{cls.number}_{cls.name}.png"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", png
        assert f"(figures/{png.name})" in text
    assert "| arm | pitch | active revolute | input frame I | (0, 0, 0.1) | (0, 1, 0) | h_j, d_axis |" in text
    assert "Cut `E` (planar): side a = coupler DE, side b = bell-crank" in text
