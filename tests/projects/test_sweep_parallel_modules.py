"""Design sweeps over the Stewart platform's and the four-legged shoulder's parameters: every
candidate evaluated, its figures equal to the engine's on the robot built by hand."""
import numpy as np
import pytest

from mbmap.engine.evaluate import evaluate
from mbmap.engine.sizing import sizing_figures
from mbmap.projects import h5file
from mbmap.projects.cli import main
from mbmap.projects.sweep_run import define_sweep, run_sweep
from mbmap.projects.sweep_store import read_sweep


@pytest.mark.parametrize("modules, parameter, values", [
    ("11", "r_base", [0.12, 0.15, 0.18]),
    ("2 12", "platform_com_z", [0.01, 0.03, 0.05]),
], ids=["stewart r_base", "shoulder platform_com_z"])
def test_sweep_over_a_parallel_module_parameter(tmp_path, modules, parameter, values):
    path = tmp_path / "p.h5"
    assert main(["new", str(path), "--modules", modules, "-q"]) == 0
    index = len(modules.split())          # the parallel module is the last one (1-based)
    # no "reach" figure: the shoulder's random-pose reach estimate needs loops that follow from
    # home to scattered poses, which continuation does not do yet (as for module 9)
    define_sweep(path, {"name": "geometry", "grid": {f"{index}.{parameter}": values},
                        "figures": ["peak_effort", "rms_effort", "peak_pin_force"]})
    run_sweep(path, serial=True)
    table = read_sweep(path)
    assert table.complete and list(table.status) == ["ok"] * 3
    project = h5file.load_project(path)
    for i, value in enumerate(values):
        model = project.robot.with_param(index - 1, parameter, value).build()
        traj = project.trajectories["default"].generate(model)
        fig = sizing_figures(evaluate(model, traj.t, traj.q, traj.qd, traj.qdd))
        assert table.figure("peak_effort")[i] == pytest.approx(fig["peak_effort"].max(), rel=1e-12)
    if modules == "11":                   # ball cuts: forces
        assert len(set(np.round(table.figure("peak_pin_force"), 9))) == 3   # the parameter matters
    else:                                 # axis cuts only: moments (pin_moment), no cut force
        assert not np.any(table.figure("peak_pin_force"))
        assert len(set(np.round(table.figure("rms_effort"), 9))) == 3
