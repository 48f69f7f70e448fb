"""`mbmap export --urdf --ros`: joint limits from the actuator data — position limits from the
joints, effort and velocity limits from the project's stored drive selection (mbmap size)."""
import csv
import math
import xml.etree.ElementTree as ET
from pathlib import Path

import mbmap
import mbmap.projects.urdf as urdf

CATALOGUES = Path(__file__).resolve().parents[2] / "resources" / "catalogues"
RPM = 2 * math.pi / 60


def _rows(path):
    lines = [ln for ln in path.read_text().splitlines() if ln.strip() and not ln.startswith("#")]
    reader = csv.reader(lines, skipinitialspace=True)
    header = [h.split(" [")[0].strip() for h in next(reader)]
    return {r[0].strip(): dict(zip(header, (c.strip() for c in r))) for r in reader}


def _limits(urdf_path):
    root = ET.parse(urdf_path).getroot()
    return {j.get("name"): j.find("limit").attrib for j in root.iter("joint")
            if j.find("limit") is not None}


def test_effort_and_velocity_limits_come_from_the_chosen_drives(cli, t3_file, tmp_path):
    motors, gearboxes = CATALOGUES / "motors_illustrative.csv", CATALOGUES / "gearboxes_illustrative.csv"
    code, _, err = cli("size", t3_file, "--motors", motors, "--gearboxes", gearboxes, "-q")
    assert code == 0, err
    out = tmp_path / "t3.urdf"
    code, stdout, err = cli("export", t3_file, "--urdf", out, "--ros")
    assert code == 0, err
    assert "limits from the stored drive selection" in stdout

    import h5py
    with h5py.File(t3_file, "r") as f:
        chosen = f["analysis/drive_selection"].attrs
        pairs = list(zip(chosen["joints"], chosen["motors"], chosen["gearboxes"]))
    model = mbmap.load_project(t3_file).robot.build()
    m_rows, g_rows = _rows(motors), _rows(gearboxes)
    limits = _limits(out)
    for i, (joint, motor, gearbox) in enumerate(pairs):
        assert joint == model.active_names[i]
        motor, gearbox = m_rows[str(motor)], g_rows[str(gearbox)]
        ratio = float(gearbox["ratio"])
        effort = min(float(motor["peak_torque"]) * ratio, float(gearbox["peak_torque"]))
        speed = min(float(motor["max_speed"]), float(gearbox["max_input_speed"])) * RPM / ratio
        lim = limits[urdf.ros_name(model.body_names[model.coord_body[i]]) + "_joint"]
        assert math.isclose(float(lim["effort"]), effort, rel_tol=1e-5), joint
        assert math.isclose(float(lim["velocity"]), speed, rel_tol=1e-5), joint
        assert "lower" in lim and "upper" in lim                 # position limits kept


def test_without_a_drive_selection_the_limits_are_placeholders(cli, t3_file, tmp_path):
    out = tmp_path / "t3.urdf"
    code, stdout, err = cli("export", t3_file, "--urdf", out, "--ros")
    assert code == 0, err
    assert "no stored drive selection" in stdout
    efforts = {float(v["effort"]) for v in _limits(out).values()}
    assert efforts == {urdf.JOINT_EFFORT}
