"""Whether every panel of a MainWindow shows what the document holds: the active joint names,
the curve keys and the number of samples, read from the panels' widgets."""
import warnings

from mbmap.app.curves import curves
from mbmap.engine.errors import MBMAPError


def _joints_of_curves(keys):
    return tuple(k.split("/", 1)[1] for k in keys if k.startswith("q/"))


def assert_consistent(w):
    """Each result panel shows the document's current result (or is marked not current); the
    editors follow the document's robot and trajectories."""
    doc = w.doc
    try:
        with warnings.catch_warnings():      # the window shows them; here only names matter
            warnings.simplefilter("ignore")
            names = tuple(doc.robot.build().active_names)
    except MBMAPError:
        names = None
    out = w.outcome
    assert out is not None and out.snapshot == doc.snapshot
    current = [p for p in (w.plots, w.view3d, w.summary) if getattr(p, "current", True)]
    if out.ok:
        keys = tuple(c.key for c in curves(out.result))
        n = out.result.n_samples
        assert current == [w.plots, w.view3d, w.summary]
        assert (_joints_of_curves(w.plots.curves), tuple(w.plots.curves), len(w.plots.t)) \
            == (names, keys, n)
        v = w.view3d
        assert (tuple(v.model.active_names), v.slider.maximum() + 1) == (names, n)
        s = w.summary.summary
        assert (tuple(a[0] for a in s.actuators), s.n_samples) == (names, n)
        assert not [p for p in w.problems.problems        # a refused typed value may be
                    if p.severity == "error" and p.stage != "input"]   # listed: not in the doc
    else:
        assert not current
        assert [p for p in w.problems.problems if p.severity == "error"]
    assert w.traj_editor.spec == doc.snapshot.trajectory
    if names is not None and doc.snapshot.trajectory.n_joints == len(names):
        assert tuple(w.traj_editor.model.active_names) == names
        assert tuple(w.actuator_form.names) == names
    else:
        assert w.traj_editor.model is None
    assert [r.name for r in w.traj_list.rows] == list(doc.snapshot.names)
    assert w.traj_list.current == doc.snapshot.current
