"""Messages in the window's units, composed from the facts the engine's exceptions carry."""
import math

import pytest

from mbmap.app import bridge, units
from mbmap.app.messages import display_message
from mbmap.engine.errors import ModelError, TrajectoryError
from mbmap.module_library import RobotSpec

from .test_units import restore_units, type_into  # noqa: F401  (fixture)


def test_exceptions_carry_facts_and_keep_their_text():
    robot = RobotSpec.from_sequence("2 3").with_param(0, "q_min", 3.0)
    with pytest.raises(ModelError) as info:
        robot.build()
    e = info.value
    assert (e.module, e.parameter, e.quantity, e.unit) == (0, "q_min", "parameter", "rad")
    assert e.value == 3.0 and math.isclose(e.limit, math.radians(170)) and e.limit_of == "q_max"
    assert display_message(e) == "module 1: parameter 'q_min' = 171.887° exceeds 'q_max' = 170°"
    assert str(e) == ("module '1_base_revolute' (base_revolute): parameter 'q_min' (3) exceeds "
                      "'q_max' (2.96706)")
    model = RobotSpec.from_sequence("2 3").build()
    spec = bridge.default_spec(model)
    spec = bridge.spec_with(spec, params={**spec.params, "amplitude": [3.0, 1.0]})
    with pytest.raises(TrajectoryError) as info:
        spec.generate(model)
    e = info.value
    assert (e.joint, e.quantity, e.unit, e.time) == ("1_base_revolute/turn", "position", "rad", 0.0)
    assert e.value == pytest.approx(-3.0) and e.limit == pytest.approx(-math.radians(170))


def test_window_shows_limits_in_degrees_and_names_the_sample_time(make_window, qtbot,
                                                                    wait_shown):
    w = make_window(RobotSpec.from_sequence("2 3"))
    w.docks["trajectory"].raise_()
    table = w.traj_editor.table
    table.item(0, 1).setText("190")          # amplitude 190° > the 170° limit
    out = wait_shown(w)
    problem = next(p for p in out.problems if p.stage == "trajectory")
    assert "°" in problem.message and " rad" not in problem.message
    assert "is below the lower limit -170°" in problem.message      # the sinusoid starts at -190°
    assert problem.time is not None and f"t = {problem.time:.6g} s" in problem.message
    assert "°" in w.traj_editor.message.text() and " rad" not in w.traj_editor.message.text()


def test_refused_parameter_message_in_display_units(make_window, qtbot, restore_units):  # noqa: F811
    w = make_window(RobotSpec.from_sequence("2 3"))
    w.assembly.select("module", 0)
    type_into(qtbot, w.param_form.fields["h_j"].spin, "6000")          # mm; bound 5 m
    text = w.param_form.error_text("h_j")
    assert "6000 mm" in text and "5000 mm" in text
    problem = next(p for p in w.problems.problems if p.parameter == "h_j")
    assert problem.module == 0 and problem.message == text
    w.units_actions[("length", "m")].trigger()
    w.assembly.select("module", 0)
    type_into(qtbot, w.param_form.fields["h_j"].spin, "7")
    assert "7 m" in w.param_form.error_text("h_j") and "5 m" in w.param_form.error_text("h_j")


def test_display_message_without_facts_is_the_message():
    assert display_message(ModelError("plain text")) == "plain text"
    units.set_preference(angle="rad")
    try:
        e = TrajectoryError("x", joint="j", quantity="velocity", value=-2.0, limit=-1.0,
                            unit="rad/s", time=0.5)
        assert display_message(e) == "joint 'j': velocity -2 rad/s exceeds the limit -1 rad/s at t = 0.5 s"
    finally:
        units.set_preference(**units.DEFAULT)


def test_loop_that_cannot_close_names_module_time_and_residual_in_display_units():
    import numpy as np

    from mbmap.engine.errors import AssemblyError
    from mbmap.engine.evaluate import evaluate

    # a four-bar whose crank outgrows its coupler: the loop opens between 0.6 and 1 rad
    model = RobotSpec.from_sequence("6").with_param(0, "r2", 0.2).with_param(0, "r1", 0.14).build()
    t = np.linspace(0.0, 1.0, 11)
    q = np.linspace(0.0, 1.0, 11)[:, None]
    with pytest.raises(AssemblyError) as info:
        evaluate(model, t, q, 0 * q, 0 * q)
    e = info.value
    assert (e.module, e.quantity, e.unit, e.time) == (0, "closure residual", "m", 0.9)
    assert f"closure residual {e.value:.3g} m" in str(e)
    shown = display_message(e)
    assert shown.startswith("module 1: the loop cannot close at t = 0.9 s")
    assert f"{e.value * 1000:.3g} mm" in shown
