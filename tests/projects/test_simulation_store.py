"""Forward-dynamics runs stored in the project: free motion's stored efforts are zero (the
results are computed back from the simulated motion by inverse dynamics), and a tracking run
follows its trajectory."""
import numpy as np

from mbmap.engine.dynamics import inverse_dynamics
from mbmap.projects.cli import main
from mbmap.projects.h5file import load_project, read_result


def test_free_motion_round_trip(tmp_path, capsys):
    path = tmp_path / "arm.h5"
    assert main(["new", str(path), "--modules", "2 7", "-q"]) == 0
    assert main(["simulate", str(path), "--duration", "0.3", "--name", "fall"]) == 0
    assert "into trajectory 'fall'" in capsys.readouterr().out
    res = read_result(str(path), "fall")
    model = load_project(str(path)).robot.build()
    z = np.zeros_like(res["q"])
    scale = np.abs(inverse_dynamics(model, res["q"], z, z)).max()     # gravity efforts
    assert np.abs(res["effort"]).max() <= 1e-8 * scale
    assert res["closure_residual"].max() <= 1e-10


def test_tracking_run(tmp_path):
    path = tmp_path / "arm.h5"
    assert main(["new", str(path), "--modules", "2 8 5", "-q"]) == 0
    assert main(["simulate", str(path), "--duration", "0.4", "--track", "default"]) == 0
    project = load_project(str(path))
    sim = read_result(str(path), "simulation")
    ref = project.trajectories["default"].generate(project.robot.build())
    i = np.searchsorted(ref.t, sim["time"][-1])
    assert np.abs(sim["q"][-1] - ref.q[i]).max() < 0.05          # within the PD's lag
    assert main(["simulate", str(path), "--duration", "-1"]) == 2


def test_a_run_that_stops_early_is_stored_with_its_reason(tmp_path, capsys):
    from mbmap.projects.simulation import stop_note
    path = tmp_path / "arm.h5"
    assert main(["new", str(path), "--modules", "2 8 5", "-q"]) == 0
    assert main(["simulate", str(path), "--duration", "1", "--name", "fall"]) == 0
    out = capsys.readouterr().out
    note = stop_note(str(path), "fall")
    assert "near-singular pose" in note and f"stopped early: {note}" in out
    res = read_result(str(path), "fall")
    assert 0.1 < res["time"][-1] < 1.0 and f"t = {res['time'][-1]:.6g} s" in note
    assert f"simulated {res['time'][-1]:.6g} s of 1 s" in out


def test_help_states_the_default(capsys):
    assert main(["simulate", "--help"]) == 0
    text = " ".join(capsys.readouterr().out.split())
    assert "default, without --track: free motion under gravity" in text
