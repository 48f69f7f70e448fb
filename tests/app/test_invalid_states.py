"""While the robot cannot be evaluated the results on screen are greyed and headed "Last valid
result"; a refused value is in Problems like any other; no problem text is cut off for good."""
from PySide6.QtCore import Qt

from mbmap.module_library import RobotSpec

from .test_units import type_into


def test_negative_mass_is_refused_and_listed_in_problems(make_window, qtbot, wait_shown):
    w = make_window(RobotSpec.from_sequence("2 3"))
    w.assembly.select("module", 0)
    before = w.doc.robot
    type_into(qtbot, w.param_form.fields["rotor_mass"].spin, "-2")
    assert w.doc.robot == before
    refused = [p for p in w.problems.problems if p.parameter == "rotor_mass"]
    assert refused and refused[0].severity == "error" and refused[0].module == 0
    assert "rotor_mass" in refused[0].message
    assert "error" in w.status.problems.text()
    item = w.problems.tree.topLevelItem(w.problems.problems.index(refused[0]))
    assert item.text(2) == "module 1, rotor_mass"
    type_into(qtbot, w.param_form.fields["rotor_mass"].spin, "2")     # corrected
    wait_shown(w)
    assert not [p for p in w.problems.problems if p.parameter == "rotor_mass"]


def test_results_of_a_robot_that_does_not_build_are_greyed_last_valid(make_window, qtbot,
                                                                        wait_shown):
    w = make_window(RobotSpec.from_sequence("2 3"))
    assert w.plots.current and w.summary.current and w.view3d.current
    w.assembly.select("module", 0)
    type_into(qtbot, w.param_form.fields["q_min"].spin, "175")    # above q_max = 170°
    out = wait_shown(w)
    assert not out.ok
    for panel in (w.plots, w.summary, w.view3d):
        assert not panel.current
        assert panel.stale.banner.isVisibleTo(panel)
        assert panel.stale.banner.text().startswith("Last valid result: default: Preview")
    assert w.plots.stale.greyed and not w.summary.tree.isEnabled()   # greyed
    assert "last valid result" in w.status.info.text()
    w.act["undo"].trigger()
    wait_shown(w)
    for panel in (w.plots, w.summary, w.view3d):
        assert panel.current and not panel.stale.banner.isVisibleTo(panel)


def test_a_long_problem_is_readable_whole(make_window, qtbot, wait_shown):
    w = make_window(RobotSpec.from_sequence("2 3"))
    w.assembly.select("module", 0)
    type_into(qtbot, w.param_form.fields["q_min"].spin, "175")
    wait_shown(w)
    problem = next(p for p in w.problems.problems if p.severity == "error")
    item = w.problems.tree.topLevelItem(w.problems.problems.index(problem))
    w.problems.tree.setCurrentItem(item)
    assert w.problems.detail.text() == problem.message
    assert w.problems.detail.wordWrap() and w.problems.detail.isVisibleTo(w.problems)
    assert "white-space: pre-wrap" in item.toolTip(3)


def test_a_non_finite_evaluation_is_a_problem_not_a_curve(monkeypatch):
    """Whatever makes an evaluation overflow, the window reports the quantity, joint and time
    instead of plotting NaN (the same check as the project file's writer)."""
    import numpy as np

    from mbmap.app import analysis
    from mbmap.app.bridge import default_spec
    from mbmap.module_library import RobotSpec as Spec

    real = analysis.iter_evaluate

    def overflowing(*args, **kwargs):
        for sl, part in real(*args, **kwargs):
            if sl.start <= 3 < sl.stop:
                part["effort"][3 - sl.start, 1] = np.inf
            yield sl, part
    monkeypatch.setattr(analysis, "iter_evaluate", overflowing)
    model = Spec.from_sequence("2 3").build()
    traj = default_spec(model).generate(model)
    problems = []
    assert analysis.evaluate_with_progress(model, traj, problems=problems) is None
    (p,) = problems
    assert p.stage == "evaluation" and "effort of 2_elbow_revolute" in p.message
    assert f"t = {traj.t[3]:.6g} s" in p.message
