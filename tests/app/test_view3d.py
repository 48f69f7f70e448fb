"""The 3D view: a clear label without OpenGL; with it (under Xvfb), a rendered robot that
animates and follows the time cursor."""
import numpy as np
import pytest
from PySide6.QtWidgets import QLabel

from mbmap.app.gl_support import gl_available
from mbmap.app.widgets.module_icon import module_pixmap
from mbmap.module_library import RobotSpec, all_types


def test_module_pictures_are_drawn():
    for name in all_types():
        image = module_pixmap(name).toImage()
        colours = {image.pixel(x, y) for x in range(0, image.width(), 3) for y in range(0, image.height(), 3)}
        assert len(colours) > 3, name


def test_without_gl_the_view_says_so_and_scrubs(make_window):
    w = make_window(RobotSpec.from_sequence("2 3"))
    if gl_available():
        pytest.skip("OpenGL is available here")
    assert not w.view3d.has_gl and isinstance(w.view3d.canvas, QLabel)
    assert "3D view unavailable" in w.view3d.canvas.text()
    w.view3d.slider.setValue(w.view3d.slider.maximum())
    assert abs(w.plots.cursors[0].value() - w.outcome.result["time"][-1]) < 1e-9


needs_gl = pytest.mark.skipif("not gl_available()", reason="no OpenGL context (run under xvfb-run)")


@needs_gl
def test_view_renders_robot_and_animates(make_window, qtbot):
    w = make_window(RobotSpec.from_sequence("2 8 5"))
    v = w.view3d
    assert v.has_gl and v._meshes
    qtbot.wait(50)
    img = v.grab_image()
    arr = np.frombuffer(img.constBits(), np.uint8).reshape(img.height(), img.bytesPerLine())
    assert arr.std() > 5                     # not a blank frame
    first = v._meshes[-1][0].transform().data()
    v.play.click()
    qtbot.waitUntil(lambda: v.time > 0.2, timeout=5000)
    v.play.click()
    assert abs(w.plots.cursors[0].value() - v.time) < 1e-9
    assert v._meshes[-1][0].transform().data() != first


@needs_gl
def test_view_updates_live_with_parameters(make_window, wait_shown):
    w = make_window(RobotSpec.from_sequence("2 3"))
    n = len(w.view3d._meshes)
    w.insert_module("wrist")
    wait_shown(w)
    assert len(w.view3d._meshes) > n


@needs_gl
def test_stewart_platform_draws_every_leg_and_its_ball_cuts(make_window):
    """Six cylinders, six pistons and the platform are drawn; the five cut balls sit at the
    platform joints of legs 2–6 (the drawn pins at the result's piston tips, float32: 1e-6 m)."""
    w = make_window(RobotSpec.from_sequence("11"))
    v = w.view3d
    drawn = {w.outcome.model.body_names[b] for _, b, _ in v._meshes}
    for i in range(1, 7):
        assert {f"1_stewart_platform/cylinder {i}", f"1_stewart_platform/piston {i}"} <= drawn
    assert "1_stewart_platform/platform" in drawn
    res = w.outcome.result
    k = v.index
    pins = v._extra["pins"].pos
    assert pins.shape == (5, 3)
    names = list(w.outcome.model.body_names)
    pistons = [names.index(f"1_stewart_platform/piston {i}") for i in range(2, 7)]
    assert np.abs(pins - res["body_position"][k, pistons]).max() <= 1e-6    # float32 drawing
