"""`mbmap size`: the choice printed and stored (checksummed, with the drives' identity), kept
by runs, stale when the robot or a trajectory changes; a catalogue where nothing fits a joint
says which joint and rating, and stores nothing."""
from dataclasses import replace

import h5py
import pytest
import numpy as np

from mbmap.projects import drive_store
from mbmap.projects.drive_catalog import EXAMPLE_GEARBOXES, EXAMPLE_MOTORS, read_catalog
from mbmap.projects.h5file import load_project, save_project
from mbmap.projects.project import TrajectorySpec

from .conftest import file_hashes


def test_size_prints_stores_and_goes_stale(t3_file, cli):
    code, out, err = cli("size", t3_file, "--motors", EXAMPLE_MOTORS, "--gearboxes",
                         EXAMPLE_GEARBOXES, "--candidates", "2")
    assert code == 0, err
    assert "fixed point after 2 passes" in out and "2_seven_bar/A" in out and "margin" in out
    assert "stored as analysis 'drive_selection'" in out
    stored = drive_store.read_selection(t3_file)
    assert stored["stale"] == []
    attrs = stored["attrs"]
    assert len(attrs["motors"]) == len(attrs["gearboxes"]) == 6 and attrs["objective"] == "mass"
    assert attrs["passes"] == 2
    ratios = {g.name: g.ratio for g in read_catalog(EXAMPLE_GEARBOXES, "gearboxes")}
    assert list(stored["ratio"]) == [ratios[name] for name in attrs["gearboxes"]]
    project = load_project(t3_file)
    traj = project.trajectories["default"].generate(project.robot.build())
    series = stored["trajectories"]["default"]
    assert series["motor_speed"] == pytest.approx(traj.qd * stored["ratio"], rel=1e-14)
    assert series["motor_torque"].shape == (traj.n_samples, 6)
    with h5py.File(t3_file, "r") as f:
        g = f["analysis/drive_selection"]
        datasets = []
        g.visititems(lambda name, obj: datasets.append(obj) if isinstance(obj, h5py.Dataset) else None)
        assert datasets and all(d.fletcher32 for d in datasets)
    assert cli("run", t3_file, "-q")[0] == 0                   # a run keeps the selection
    assert drive_store.read_selection(t3_file)["stale"] == []
    assert "drive_selection: current" in cli("info", t3_file)[1]

    project = load_project(t3_file)          # as the run left it (a save of an older read is refused)
    spec = project.trajectories["default"]
    changed = replace(project, trajectories={**project.trajectories,
                                             "default": TrajectorySpec(spec.kind, spec.params, rate=50.0)})
    save_project(changed, str(t3_file))
    assert drive_store.read_selection(t3_file)["stale"] == ["trajectory 'default' changed"]
    assert "drive_selection: STALE (robot or trajectory changed since; re-run mbmap size)" in cli("info", t3_file)[1]
    moved = replace(changed, robot=changed.robot.with_param(1, "l1", 0.5))
    save_project(moved, str(t3_file))
    assert "the robot changed" in drive_store.read_selection(t3_file)["stale"]


def test_nothing_fits_names_joint_and_rating_and_stores_nothing(t3_file, tmp_path, cli):
    motors = tmp_path / "tiny.csv"
    motors.write_text("name, rated_torque [N m], peak_torque [N m], no_load_speed [rpm], "
                      "max_speed [rpm], rotor_inertia [kg cm^2], torque_constant [N m/A], "
                      "resistance [ohm], mass [kg]\nTiny, 0.01, 0.03, 8000, 8000, 0.005, 0.012, 1.2, 0.05\n")
    before = file_hashes(tmp_path)
    code, out, err = cli("size", t3_file, "--motors", motors, "--gearboxes", EXAMPLE_GEARBOXES)
    assert code == 2
    assert "no motor + gearbox of the catalogues fits joint 1 (1_base_revolute/turn)" in err
    assert "nothing stored" in err and "NO DRIVE FITS joint 2 (2_seven_bar/A)" in out
    line = out.split("NO DRIVE FITS joint 1")[1].splitlines()[1]
    assert ">" in line and "%" in line and "on 'default'" in line
    assert file_hashes(tmp_path) == before
    assert drive_store.read_selection(t3_file) is None


def test_objectives_change_the_choice(t3_file, cli):
    picks = {}
    for objective in ("mass", "price", "margin"):
        code, _, err = cli("size", t3_file, "--motors", EXAMPLE_MOTORS, "--gearboxes",
                           EXAMPLE_GEARBOXES, "--objective", objective)
        assert code == 0, err
        stored = drive_store.read_selection(t3_file)
        picks[objective] = list(zip(stored["attrs"]["motors"], stored["attrs"]["gearboxes"]))
        assert stored["attrs"]["objective"] == objective
        if objective == "mass":
            mass = stored["mass"].sum()
    assert picks["margin"] != picks["mass"]
    assert drive_store.read_selection(t3_file)["mass"].sum() >= mass
    assert np.all(drive_store.read_selection(t3_file)["candidate_worst"] >= 0)


def test_massless_ideal_drives_reproduce_the_runs_sizing_figures(t3_file):
    """The drive check's output torque is the rigid-body effort the runner computed: with
    massless drives of efficiency 1, its RMS and peak equal the stored result's sizing figures
    (another code path: the chunked runner and engine.sizing)."""
    from mbmap.engine.drive_selection import check_drives
    from mbmap.engine.drives import Drive
    from mbmap.projects.h5file import open_file
    from mbmap.projects import h5sizing
    from tests.engine.test_drives import gearbox, motor
    project = load_project(t3_file)
    model, motions = drive_store.project_motions(project.robot, project.trajectories)
    ideal = [Drive(motor("M", 1e3, mass=0.0), gearbox("G", 10.0, mass=0.0))] * model.n_active
    checks = check_drives(model, ideal, motions)["default"]["checks"]
    with open_file(t3_file) as f:
        sizing = h5sizing.read(f["results/default"])
    assert checks["gearbox_rated_torque"]["demand"] == pytest.approx(sizing["rms_effort"], rel=1e-12)
    assert checks["gearbox_peak_torque"]["demand"] == pytest.approx(sizing["peak_effort"], rel=1e-12)
    assert checks["gearbox_peak_torque"]["time"] == pytest.approx(sizing["peak_effort_time"])


def test_damaged_stored_bytes_are_found_by_the_checksum(t3_file, cli):
    from mbmap.engine.errors import ProjectFileError
    assert cli("size", t3_file, "--motors", EXAMPLE_MOTORS, "--gearboxes", EXAMPLE_GEARBOXES)[0] == 0
    with h5py.File(t3_file, "r") as f:
        info = f["analysis/drive_selection/trajectories/default/motor_torque"].id.get_chunk_info(0)
    with open(t3_file, "r+b") as fh:
        fh.seek(info.byte_offset + info.size // 2)
        byte = fh.read(1)
        fh.seek(info.byte_offset + info.size // 2)
        fh.write(bytes([byte[0] ^ 0xFF]))
    with pytest.raises(ProjectFileError, match=r"t3\.h5:/analysis/drive_selection: cannot read the "
                       r"stored selection, the file is damaged"):
        drive_store.read_selection(t3_file)


def test_check_given_drives_names_every_violation_with_its_time(t3_file, cli):
    drives = "ILL-M60+ILL-G50,ILL-M60+ILL-G50,ILL-M40+ILL-G50," + ",".join(["ILL-M20+ILL-G10"] * 3)
    code, out, err = cli("size", t3_file, "--motors", EXAMPLE_MOTORS, "--gearboxes",
                         EXAMPLE_GEARBOXES, "--check", drives)
    assert code == 0, err
    assert "given drives, their masses on the robot" in out
    lines = [line for line in out.splitlines() if line.startswith("VIOLATION")]
    assert ("VIOLATION joint 2 (2_seven_bar/A), gearbox rated output torque (RMS): 30.15 > 20 N m "
            "(+50.7 %) on 'default' over the whole trajectory (RMS)") in lines
    peak = [line for line in lines if "joint 3" in line and "motor peak torque" in line and "'default'" in line]
    assert len(peak) == 1 and " > 0.5 N m " in peak[0] and "at t = " in peak[0]
    stored = drive_store.read_selection(t3_file)
    assert stored["attrs"]["objective"] == "given" and "candidate_worst" not in stored
    res = stored["trajectories"]["default"]
    j, t = 2, float(peak[0].split("at t = ")[1].split(" s")[0])
    i = int(np.argmax(np.abs(res["motor_torque"][:, j])))
    assert res["motor_peak_torque_time"][j] == res["time"][i] and round(res["time"][i], 2) == round(t, 2)
    assert res["motor_peak_torque_utilisation"][j] > 1


def test_check_refuses_unknown_names_and_wrong_counts(t3_file, cli, tmp_path):
    before = file_hashes(tmp_path)
    code, _, err = cli("size", t3_file, "--motors", EXAMPLE_MOTORS, "--gearboxes",
                       EXAMPLE_GEARBOXES, "--check", ",".join(["ILL-M60+ILL-G7"] * 6))
    assert code == 2 and f"{EXAMPLE_GEARBOXES}: no item named 'ILL-G7'" in err
    code, _, err = cli("size", t3_file, "--motors", EXAMPLE_MOTORS, "--gearboxes",
                       EXAMPLE_GEARBOXES, "--check", "ILL-M60")
    assert code == 2 and "the robot has 6 active joints" in err
    assert file_hashes(tmp_path) == before
