"""The one path from the document to the screen.

Every change of the document (edit, undo, redo, Open, New, another trajectory selected) goes
through `Screen.document_changed`; every analysis shown goes through `Screen.show_outcome`.
Each panel is refreshed by its own step; a step that fails is reported in Problems (stage
"display") and the other steps still run, so no panel is left showing another robot. The
result panels (plots, 3D view, summary) are marked "not current" as soon as the document
changes and become current again only when a result of exactly the document's state is shown;
while the state cannot be evaluated they stay greyed under a "Last valid result" banner.
"""
from __future__ import annotations

from PySide6.QtCore import QObject

from mbmap.engine.errors import MBMAPError

from . import bridge
from .analysis import Problem, stored_outcome
from .widgets.trajectory_list import Row


class Screen(QObject):
    def __init__(self, window):
        super().__init__(window)
        self.w = window
        self.display_problems = []      # Problems of the last refresh's failed steps
        self.input_problems = {}        # (form, module, parameter) -> Problem of a refused value
        self._built = None              # (module types, model) of the last analysis shown

    @property
    def result_panels(self):
        return (self.w.plots, self.w.view3d, self.w.summary)

    def _model_for(self, snapshot):
        """The last built model when it has the modules and active joints of `snapshot` (its
        joint names are right; its limits are refreshed with the analysis), else None. The
        GUI thread never builds: warnings of a build belong to the analysis's Problems."""
        types = tuple(m.type for m in snapshot.robot.modules)
        if self._built is not None and self._built[0] == types \
                and self._built[1].n_active == snapshot.trajectory.n_joints:
            return self._built[1]
        return None

    def _steps(self, steps) -> list:
        """Run each (panel name, callable); the failures as Problems."""
        failed = []
        for name, step in steps:
            try:
                step()
            except Exception as exc:  # one panel's failure must not stop the others
                failed.append(Problem("error", "display",
                                      f"the {name} panel could not be refreshed: "
                                      f"{type(exc).__name__}: {exc}"))
        return failed

    # document -> panels
    def document_changed(self, snapshot) -> None:
        w, doc = self.w, self.w.doc
        robot = snapshot.robot
        w.status.clearMessage()             # a message about an earlier state no longer applies
        model = self._model_for(snapshot)
        names = w._joint_names(robot)
        self.input_problems = {}            # the forms now show the document's values
        self.display_problems = self._steps([
            ("assembly", lambda: w.assembly.set_robot(robot, w.selection)),
            ("base/tool", lambda: w.robot_form.set_robot(robot)),
            ("actuators", lambda: w.actuator_form.set_robot(robot, names)),
            ("design analysis", lambda: w.analysis_panel.set_robot(robot)),
            ("trajectory editor", lambda: w.traj_editor.set_state(snapshot.trajectory, model)),
            ("parameters", w._refresh_editor),
            ("trajectories", self.refresh_trajectories),
            ("title", w._title),
            ("sweeps", lambda: w.sweep_panel.robot_changed(robot)),
        ])
        for panel in self.result_panels:
            panel.set_current(False, self._whose(w.shown))
        if self.display_problems:
            self.show_problems()
        full = doc.full_result(snapshot.current)
        if full is not None:               # a full run of exactly these inputs: show it
            self.show_outcome(stored_outcome(snapshot, full))
            return
        w.service.request_preview(snapshot)
        why = doc.unreadable.get(snapshot.current)
        if why:
            w.status.showMessage(f"The stored result cannot be read: {why}", 8000)

    def refresh_trajectories(self) -> None:
        doc = self.w.doc
        rows = [Row(name, spec.kind, *(bridge.trajectory_facts(spec) or (None, None)),
                    doc.result_status(name)) for name, spec in doc.snapshot.trajectories]
        self.w.traj_list.set_rows(rows, doc.snapshot.current)

    # analysis -> panels
    def show_outcome(self, out) -> None:
        """Show an analysis of the document's current state (one of an earlier state is only
        announced: its panels would show another robot)."""
        w = self.w
        if out.snapshot != w.doc.snapshot:
            w.status.showMessage(f"A result of an earlier state of '{out.snapshot.current}' "
                                 "arrived and was not shown; run again to see it", 8000)
            return
        w.outcome = out
        steps = []
        if out.model is not None:
            w.model = out.model
            self._built = (tuple(m.type for m in out.snapshot.robot.modules), out.model)
            steps += [("design analysis", lambda: w.analysis_panel.set_model(out.snapshot.robot,
                                                                             out.model)),
                      ("trajectory editor", lambda: w.traj_editor.set_state(
                          out.snapshot.trajectory, out.model))]
        else:               # the robot does not build: no joints, no limits to draw
            steps += [("trajectory editor", lambda: w.traj_editor.set_state(
                out.snapshot.trajectory, None))]
        steps += [("actuator failures", lambda: w.analysis_panel.failures.set_motion(out.model,
                                                                                   out.result))]
        if out.ok:
            label = self._whose(out)
            steps += [("plots", lambda: self._show(w.plots, out.result, out.model)),
                      ("3D view", lambda: self._show(w.view3d, out.result, out.model)),
                      ("summary", lambda: self._show(w.summary, out.result, label))]
        self.display_problems += self._steps(steps)
        self._steps([("problems", self.show_problems), ("parameters", w._mark_problems)])
        if out.ok:
            timing = (f"evaluated in {out.seconds * 1000:.0f} ms" if out.computed
                      else "computed earlier, stored with the project")
            w.status.info.setText(f"{self._whose(out)}: {timing}")
        elif out.cancelled:
            w.status.info.setText("Run cancelled; showing the previous results")
        else:
            for panel in self.result_panels:
                panel.set_current(False, self._whose(w.shown), at_once=True)
            w.status.info.setText("The robot or its trajectory has errors (see Problems); "
                                  "the greyed panels show the last valid result")
        w.outcomeShown.emit(out)

    def refuse(self, where: str, message: str, module=None, parameter=None) -> None:
        """A value a form refused (`where`: the form) is a Problem until the form shows the
        document's values again; a later accepted value of the same field replaces it."""
        self.input_problems[(where, module, parameter)] = Problem(
            "error", "input", message, module, parameter)
        self.show_problems()

    def show_problems(self) -> None:
        """Problems of the shown analysis (when it is of the document's state), of the panels'
        refresh and of refused values."""
        out = self.w.outcome
        current = list(out.problems) if out is not None and out.snapshot == self.w.doc.snapshot else []
        self.w.problems.set_problems(current + self.display_problems
                                     + list(self.input_problems.values()))

    def _show(self, panel, result, extra) -> None:
        panel.set_current(False, self._whose(self.w.shown), at_once=True)   # until it succeeds
        panel.set_result(result, extra)
        panel.set_current(True)
        self.w.shown = self.w.outcome

    @staticmethod
    def _whose(out) -> str:
        """Which robot, trajectory and run a shown result belongs to."""
        if out is None or not out.ok:
            return ""
        s = out.snapshot
        run = "Preview" if out.preview else "Full run"
        return (f"{s.current}: {run} ({out.result.n_samples} samples, "
                f"{float(out.result['time'][-1]):.3g} s) of robot '{s.robot.name}'")
