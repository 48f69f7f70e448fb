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


def test_figures_draw_the_positive_sense_of_every_length_offset():
    """The figure script's offset arrows: where a joint goes as its length parameter grows, in
    the parent body's frame (the seven-bar's bell-crank pivot F = (f_x, f_y, 0) in the arm)."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("figures", DOCS / "make_module_figures.py")
    figures = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(figures)
    from mbmap.module_library.reference import _moved_by

    cls = lookup("seven_bar")
    st = cls.build()
    senses = figures.offset_senses(cls, st, _moved_by(cls, st))
    f = [j.name for j in st.joints].index("F")
    got = dict(senses[f])
    assert set(got) == {"f_x", "f_y"}
    assert abs(got["f_x"] @ [1.0, 0.0, 0.0] - 1.0) < 1e-9
    assert abs(got["f_y"] @ [0.0, 1.0, 0.0] - 1.0) < 1e-9
