"""Drive checks and drive selection against hand-derived figures: one joint with a known load
(reflected torque, RMS, speed, I²R), the drive-mass feedback on a two-joint arm held still,
and a catalogue whose right answer is known by construction."""
import math

import numpy as np
import pytest

from mbmap.engine.drive_selection import Motion, check_drives, select_drives
from mbmap.engine.drives import Drive, Gearbox, Motor, envelope_torque, with_drives
from mbmap.engine.model import assemble
from mbmap.engine.structure import Body, Frame, Joint, ModuleStructure

REL = 1e-12


def motor(name, rated, *, peak=None, mass=1.0, price=None, inertia=0.0, kt=0.5, R=0.5,
          w0=500.0, wmax=None):
    return Motor(name, rated, peak or 1.5 * rated, w0, wmax or w0, inertia, kt, R, mass, price)


def gearbox(name, ratio, *, rated=1e6, peak=None, eta=1.0, speed=1e6, inertia=0.0, mass=0.0,
            price=None):
    return Gearbox(name, ratio, eta, rated, peak or rated, speed, inertia, mass, price)


def one_joint(I_axis):
    """A single revolute joint about z, its body's COM on the axis: tau = I_axis qdd."""
    body = Body("rotor", 3.0, np.zeros(3), np.diag([0.7, 0.9, I_axis]))
    st = ModuleStructure("m", [body], [Joint("j", "revolute", -1, active=True)],
                         Frame(0, np.zeros(3), np.eye(3)))
    return assemble([st], gravity=(0.0, 0.0, 0.0))


def test_one_joint_by_hand():
    I, A, T, N = 0.37, 0.8, 1.3, 201           # N odd: no sample where the power changes sign
    w = 2 * math.pi / T
    t = np.arange(N) * T / N
    q, qd, qdd = A * np.sin(w * t), A * w * np.cos(w * t), -A * w * w * np.sin(w * t)
    G, Jm, Jg, eta, kt, R = 80.0, 2.1e-5, 0.6e-5, 0.8, 0.07, 1.9
    drive = Drive(motor("M", 0.5, peak=2.0, inertia=Jm, kt=kt, R=R, w0=900.0),
                  gearbox("G", G, rated=40.0, peak=100.0, eta=eta, inertia=Jg))
    res = check_drives(one_joint(I), [drive], [Motion("swing", t, q[:, None], qd[:, None], qdd[:, None])])["swing"]

    J = Jm + Jg
    forward = -np.sin(w * t) * np.cos(w * t) > 0          # load power I qdd qd >= 0
    c_fwd, c_back = G * J + I / (G * eta), G * J + I * eta / G
    torque = -A * w * w * np.sin(w * t) * np.where(forward, c_fwd, c_back)
    assert np.allclose(res["motor_torque"][:, 0], torque, rtol=REL, atol=1e-15)
    assert res["motor_speed"][:, 0] == pytest.approx(G * qd, rel=REL)
    assert res["joint_effort"][:, 0] == pytest.approx((I + G * G * J) * qdd, rel=REL, abs=1e-15)
    rms = A * w * w * math.sqrt((c_fwd ** 2 + c_back ** 2) / 4)
    checks = res["checks"]
    assert checks["motor_rated_torque"]["demand"][0] == pytest.approx(rms, rel=REL)
    assert checks["gearbox_rated_torque"]["demand"][0] == pytest.approx(I * A * w * w / math.sqrt(2), rel=REL)
    assert checks["motor_speed"]["demand"][0] == pytest.approx(G * A * w, rel=REL)
    assert checks["motor_speed"]["time"][0] == 0.0
    loss = R / kt ** 2 * torque ** 2                        # i²R
    assert res["loss_power"][:, 0] == pytest.approx(loss, rel=REL, abs=1e-15)
    dt = T / N
    sum_loss = R / kt ** 2 * (A * w * w) ** 2 * (c_fwd ** 2 + c_back ** 2) * N / 4
    last = R / kt ** 2 * (A * w * w * math.sin(w * t[-1]) * c_fwd) ** 2
    assert res["loss_energy"][0] == pytest.approx(dt * (sum_loss - last / 2), rel=REL)
    assert checks["motor_rated_torque"]["utilisation"][0] == pytest.approx(rms / 0.5, rel=REL)
    assert not res["violations"] and rms / 0.5 < 1


def test_envelope_is_the_peak_cut_by_the_voltage_line():
    m = motor("M", 1.0, peak=2.0, kt=0.1, R=0.5, w0=200.0, wmax=150.0)   # stall 4 N m
    w = np.array([[0.0], [80.0], [100.0], [120.0], [150.0], [151.0]])
    expected = [2.0, 2.0, 2.0, 0.02 * 80, 0.02 * 50, 0.0]
    assert envelope_torque([m], w)[:, 0] == pytest.approx(expected, rel=REL)


def two_link_arm(m1=2.0, c1=0.25, l1=0.5, m2=1.0, c2=0.25):
    """Two revolute joints about z, links along x at q = 0, gravity −y (in the plane)."""
    link1 = Body("link1", m1, np.array([c1, 0, 0]), np.diag([0.01, 0.02, 0.03]))
    link2 = Body("link2", m2, np.array([c2, 0, 0]), np.diag([0.01, 0.02, 0.02]))
    st = ModuleStructure("arm", [link1, link2],
                         [Joint("j1", "revolute", -1, active=True),
                          Joint("j2", "revolute", 0, np.array([l1, 0, 0]), active=True)],
                         Frame(1, np.array([0.5, 0, 0]), np.eye(3)))
    return assemble([st], gravity=(0.0, -9.81, 0.0))


def held_still(n=5):
    t = np.linspace(0, 1, n)
    z = np.zeros((n, 2))
    return Motion("hold", t, z, z, z)


DIRECT = gearbox("direct", 1.0)


def test_drive_mass_is_fed_back_to_a_hand_derived_fixed_point():
    g, m1, c1, l1, m2, c2 = 9.81, 2.0, 0.25, 0.5, 1.0, 0.25
    tau2 = g * m2 * c2                                   # 2.4525 N m: M-3 fits joint 2
    tau1_bare = g * (m1 * c1 + m2 * (l1 + c2))           # 12.26 N m: M-15 would fit
    md2 = 1.0                                            # M-3's mass, on link 1 at joint 2
    tau1 = tau1_bare + g * md2 * l1                      # 17.17 N m: only M-20 fits
    motors = [motor("M-1", 1.0, mass=0.5), motor("M-3", 3.0, mass=md2),
              motor("M-15", 15.0, mass=2.0), motor("M-20", 20.0, mass=3.0)]
    model = two_link_arm(m1, c1, l1, m2, c2)
    sel = select_drives(model, [held_still()], motors, [DIRECT])
    assert [d.motor.name for d in sel.drives] == ["M-20", "M-3"]
    assert sel.passes == 2 and sel.feasible
    res = check_drives(model, sel.drives, [held_still()])["hold"]
    assert res["motor_torque"][:, 0] == pytest.approx(np.full(5, tau1), rel=REL)
    assert res["motor_torque"][:, 1] == pytest.approx(np.full(5, tau2), rel=REL)
    # without the feedback joint 1 would have taken M-15
    bare = check_drives(model, [Drive(motors[2], DIRECT), Drive(motors[1], DIRECT)], [held_still()])
    assert bare["hold"]["motor_torque"][0, 0] == pytest.approx(tau1, rel=REL)
    assert bare["hold"]["violations"][0]["what"] == "motor continuous torque (RMS)"
    assert with_drives(model, [None, None]).mass == pytest.approx(model.mass)


def test_mass_at_the_housing_moves_with_the_joint_before():
    """A drive's mass on joint 1's side of the arm is carried by the base: no joint feels it."""
    model = two_link_arm()
    heavy, light = Drive(motor("M", 100.0, mass=50.0), DIRECT), Drive(motor("L", 100.0, mass=0.0), DIRECT)
    on_base = check_drives(model, [heavy, light], [held_still()])["hold"]
    plain = check_drives(model, [light, light], [held_still()])["hold"]
    assert on_base["motor_torque"] == pytest.approx(plain["motor_torque"], rel=REL)
    on_link1 = check_drives(model, [light, heavy], [held_still()])["hold"]
    assert on_link1["motor_torque"][0, 0] - plain["motor_torque"][0, 0] == pytest.approx(9.81 * 50.0 * 0.5, rel=REL)
    assert on_link1["motor_torque"][0, 1] == pytest.approx(plain["motor_torque"][0, 1], rel=REL)


def synthetic_catalogue(demand_out, demand_speed, G=50.0):
    """Motors and gearboxes whose fit is plain by construction (ratings 0.3x, 3x or 10x the
    demand; rotor inertia zero)."""
    tm, wm = demand_out / G, demand_speed * G
    motors = [motor("M-weak", 0.3 * tm, peak=0.3 * tm, mass=0.5, price=10, w0=10 * wm),
              motor("M-ok", 3 * tm, peak=3 * tm, mass=1.0, price=40, w0=10 * wm),
              motor("M-strong", 10 * tm, peak=10 * tm, mass=2.0, price=200, w0=10 * wm)]
    boxes = [gearbox("G-weak", G, rated=0.3 * demand_out, mass=0.2, price=5, speed=10 * wm),
             gearbox("G-ok", G, rated=3 * demand_out, mass=1.0, price=100, speed=10 * wm),
             gearbox("G-slow", G, rated=3 * demand_out, mass=0.5, price=5, speed=0.3 * wm),
             gearbox("G-heavy", G, rated=10 * demand_out, mass=5.0, price=10, speed=10 * wm)]
    return motors, boxes


@pytest.mark.parametrize("objective, expected", [("mass", "M-ok + G-ok"),
                                                 ("price", "M-ok + G-heavy"),
                                                 ("margin", "M-strong + G-heavy")])
def test_selection_on_a_catalogue_with_a_known_answer(objective, expected):
    I, A, w = 0.5, 0.6, 4.0
    t = np.linspace(0, 2 * math.pi / w, 301)
    motion = Motion("swing", t, (A * np.sin(w * t))[:, None], (A * w * np.cos(w * t))[:, None],
                    (-A * w * w * np.sin(w * t))[:, None])
    motors, boxes = synthetic_catalogue(I * A * w * w, A * w)
    sel = select_drives(one_joint(I), [motion], motors, boxes, objective)
    assert sel.drives[0].name == expected
    ranked = sel.candidates[0]
    fitting = {c.drive.name for c in ranked if c.feasible}
    assert fitting == {"M-ok + G-ok", "M-ok + G-heavy", "M-strong + G-ok", "M-strong + G-heavy"}
    assert all(not c.feasible for c in ranked[len(fitting):])


def test_nothing_fits_names_the_joint_the_rating_and_by_how_much():
    I, A, w = 0.5, 0.6, 4.0
    t = np.linspace(0, 2 * math.pi / w, 301)
    motion = Motion("swing", t, (A * np.sin(w * t))[:, None], (A * w * np.cos(w * t))[:, None],
                    (-A * w * w * np.sin(w * t))[:, None])
    motors, boxes = synthetic_catalogue(I * A * w * w, A * w)
    sel = select_drives(one_joint(I), [motion], motors[:1], boxes[1:2])
    assert not sel.feasible
    (joint, closest), = sel.shortfalls()
    assert joint == 0 and closest.drive.name == "M-weak + G-ok"
    worst = closest.failures[0]
    peak_tm = I * A * w * w / 50.0
    assert worst["what"] == "motor peak torque" and worst["trajectory"] == "swing"
    assert worst["demand"] == pytest.approx(peak_tm, rel=1e-3)      # the sampled peak
    assert worst["excess"] == pytest.approx(worst["demand"] - 0.3 * peak_tm, rel=REL)
    assert worst["time"] == pytest.approx(t[np.argmax(np.abs(np.sin(w * t)))])


def test_combinations_checked_in_blocks_rank_alike(monkeypatch):
    """A large catalogue goes through in blocks (bounded memory): the same ranking and figures."""
    from mbmap.engine import drive_selection
    I, A, w = 0.5, 0.6, 4.0
    t = np.linspace(0, 2 * math.pi / w, 301)
    motion = Motion("swing", t, (A * np.sin(w * t))[:, None], (A * w * np.cos(w * t))[:, None],
                    (-A * w * w * np.sin(w * t))[:, None])
    motors, boxes = synthetic_catalogue(I * A * w * w, A * w)
    whole = select_drives(one_joint(I), [motion], motors, boxes).candidates[0]
    monkeypatch.setattr(drive_selection, "BLOCK_VALUES", 2 * len(t) + 1)    # 2 per block
    blocks = select_drives(one_joint(I), [motion], motors, boxes).candidates[0]
    assert [c.drive.name for c in blocks] == [c.drive.name for c in whole]
    assert [repr(c.utilisation) for c in blocks] == [repr(c.utilisation) for c in whole]   # NaN times
    assert [repr(c.failures) for c in blocks] == [repr(c.failures) for c in whole]
