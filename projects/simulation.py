"""Forward-dynamics runs stored in the project: the simulated motion becomes a sampled
trajectory (kind "samples", with the simulated velocities and accelerations), whose results
the runner then computes like any other's — efforts (which equal the applied ones), loads,
energies and sizing figures."""
from __future__ import annotations

import numpy as np

from mbmap.engine.errors import MBMAPError
from mbmap.engine.simulate import (ActiveDynamics, computed_torque_controller, simulate,
                             trajectory_reference)

from .h5file import load_project, open_file, save_project
from .runner import run_trajectory
from .trajectory_spec import TrajectorySpec


def simulate_into_project(path, name: str, duration: float, *, track: str | None = None,
                          bandwidth: float = 10.0, rate: float = 500.0, progress=None,
                          sim_progress=None):
    """Simulate the project's robot for `duration` [s] and store the motion as trajectory
    `name` with its results. Free motion from the first pose of the default (or tracked)
    trajectory at rest; with `track`, a computed-torque controller (bandwidth [rad/s],
    critically damped) follows that trajectory.

    A simulation that stops at an event (a joint limit, a loop's near-singular pose; see
    engine.simulate.simulate) stores what was simulated up to there, and the result keeps the
    reason as its "note" (`stop_note`). sim_progress(t, duration) [s] follows the integration,
    progress(done, total) [samples] the results' computation. Returns (Simulation, ResultInfo)."""
    project = load_project(path)
    if not (np.isfinite(duration) and duration > 0):
        raise MBMAPError(f"simulation duration must be > 0 s, got {duration}")
    model = project.robot.build()
    source = track or ("default" if "default" in project.trajectories else next(iter(project.trajectories), None))
    if source is None or source not in project.trajectories:
        raise MBMAPError(project.missing_message(source or "default"))
    ref_traj = project.trajectories[source].generate(model, source)
    q0 = ref_traj.q[0]
    effort = None
    if track is not None:
        dyn = ActiveDynamics(model)
        ref = trajectory_reference(ref_traj.t, ref_traj.q, ref_traj.qd, ref_traj.qdd)
        k = np.ones(model.n_active)
        effort = computed_torque_controller(dyn, ref, bandwidth ** 2 * k, 2 * bandwidth * k)
    sim = simulate(model, duration, q0, ref_traj.qd[0] if track else None, effort=effort,
                   rate=rate, rtol=1e-7, atol=1e-9, progress=sim_progress)
    project.add_trajectory(name, TrajectorySpec("samples", {"t": sim.t, "q": sim.q, "qd": sim.qd,
                                                            "qdd": sim.qdd}))
    save_project(project, path)
    info = run_trajectory(path, name, progress, note=sim.stop_reason)
    return sim, info


def stop_note(path, name: str) -> str:
    """Why the stored simulation `name` stopped early ("" if it ran its whole duration)."""
    with open_file(path) as f:
        group = f["results"][name]
        note = group.attrs.get("note", "")
    return note.decode() if isinstance(note, bytes) else str(note)
