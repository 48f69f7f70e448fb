"""Cross-checks against Pinocchio (optional `pin` extra; skipped without it) on robots the other
tests do not cover: random module sequences with random parameters, connections, base
placement, tool and payload; and random planar closed-chain geometries through an independent
per-sample Pinocchio route (closure Newton on frame placements, tree RNEA, virtual work)."""
import zlib

import numpy as np
import pytest

pin = pytest.importorskip("pinocchio")

from mbmap.engine.dynamics import evaluate_chunk, inverse_dynamics  # noqa: E402
from mbmap.engine.errors import AssemblyError, SingularityError  # noqa: E402
from mbmap.engine.evaluate import evaluate  # noqa: E402
from mbmap.engine.actuator_space import mass_matrix  # noqa: E402
from mbmap.engine.model import Payload, Placement  # noqa: E402
from mbmap.module_library import ModuleSpec, RobotSpec, lookup  # noqa: E402
from tests.engine.robots import physical_inertia  # noqa: E402
from tests.pinocchio_models import closed_route, to_pinocchio  # noqa: E402

SERIAL = ["constant_link", "prismatic", "base_revolute", "elbow_revolute", "knuckle", "wrist"]


def random_params(name, rng, spread=0.3):
    """Parameters of module type `name` scattered around the defaults, within bounds."""
    cls = lookup(name)
    out = {}
    bodies = sorted({p.name[:-5] for p in cls.parameters if p.name.endswith("_mass")})
    for p in cls.parameters:
        if p.choices or p.name.endswith(("_min", "_max")) or p.name.startswith(tuple(bodies)):
            continue
        if p.unit == "m":
            x = p.default * rng.uniform(1 - spread, 1 + spread) + rng.uniform(-0.03, 0.03)
        elif p.unit == "rad":
            x = p.default + rng.uniform(-spread, spread)
        else:
            x = p.default + rng.uniform(-spread, spread) * 0.3
        out[p.name] = float(np.clip(x, p.lower, p.upper))
    for b in bodies:
        out[f"{b}_mass"] = rng.uniform(0.2, 5.0)
        for a in "xyz":
            out[f"{b}_com_{a}"] = rng.uniform(-0.1, 0.1)
        I = physical_inertia(rng, 0.005, 0.025)
        for key, (i, j) in (("ixx", (0, 0)), ("iyy", (1, 1)), ("izz", (2, 2)),
                            ("ixy", (0, 1)), ("ixz", (0, 2)), ("iyz", (1, 2))):
            out[f"{b}_{key}"] = float(I[i, j])
    return out


def random_serial_robot(seed):
    rng = np.random.default_rng(seed)
    names = list(rng.choice(SERIAL, size=rng.integers(3, 7)))
    if all(lookup(n).dof == 0 for n in names):
        names.append("wrist")
    modules = tuple(ModuleSpec(n, random_params(n, rng)) for n in names)
    conns = tuple(tuple(rng.uniform(-np.pi, np.pi, 3)) for _ in range(len(names) - 1))
    return RobotSpec(modules, conns,
                     base=Placement(tuple(rng.uniform(-0.5, 0.5, 3)), tuple(rng.uniform(-1, 1, 3))),
                     tool=Placement(tuple(rng.uniform(-0.1, 0.1, 3)), tuple(rng.uniform(-1, 1, 3))),
                     payload=Payload(mass=rng.uniform(0, 4), com=tuple(rng.uniform(-0.1, 0.1, 3)),
                                     inertia=tuple(map(tuple, physical_inertia(rng, 1e-4, 2e-3)))),
                     gravity=tuple(rng.normal(size=3) * 5))


def sample_motion(model, rng, n=20):
    k = model.n_active
    q = rng.uniform(-1.0, 1.0, (n, k))
    prism = [model.kind[b] == 2 for b in model.coord_body[:k]]
    q[:, prism] = rng.uniform(0.0, 0.3, (n, sum(prism)))
    return q, rng.normal(size=(n, k)), rng.normal(size=(n, k)) * 3


@pytest.mark.parametrize("seed", range(12))
def test_random_serial_robots(seed):
    """Efforts against pin.rnea, mass matrix against pin.crba, tool pose against Pinocchio's
    frame placement; 1e-9 relative."""
    spec = random_serial_robot(seed)
    model = spec.build()
    rng = np.random.default_rng(100 + seed)
    q, qd, qdd = sample_motion(model, rng)
    pm, jid, in_joint, perm = to_pinocchio(model)
    pd = pm.createData()
    inv = np.argsort(perm)
    tau_pin = np.array([pin.rnea(pm, pd, q[i][perm], qd[i][perm], qdd[i][perm]) for i in range(len(q))])[:, inv]
    tau = inverse_dynamics(model, q, qd, qdd)
    assert np.abs(tau - tau_pin).max() <= 1e-9 * max(1.0, np.abs(tau_pin).max())
    M_pin = np.array([pin.crba(pm, pd, q[i][perm]) for i in range(len(q))])
    M_pin = np.triu(M_pin) + np.triu(M_pin, 1).transpose(0, 2, 1)
    M_pin = M_pin[:, inv][:, :, inv]
    assert np.abs(mass_matrix(model, q) - M_pin).max() <= 1e-9 * np.abs(M_pin).max()
    res = evaluate(model, np.arange(len(q)) * 0.1, q, qd, qdd)
    tb = model.tool_body
    for i in range(len(q)):
        pin.forwardKinematics(pm, pd, q[i][perm])
        oMt = pd.oMi[jid[tb]] * in_joint[tb] * pin.SE3(model.tool_rotation, model.tool_position)
        assert np.allclose(res["tool_position"][i], oMt.translation, atol=1e-12)
        assert np.allclose(res["tool_rotation"][i], oMt.rotation, atol=1e-12)


def _planar_case(name, seed):
    rng = np.random.default_rng(zlib.crc32(f"{name}{seed}".encode()))
    for _ in range(50):
        params = random_params(name, rng, spread=0.12)
        spec = RobotSpec((ModuleSpec(name, params),),
                         base=Placement((0.1, -0.2, 0.3), tuple(rng.uniform(-0.6, 0.6, 3))))
        model = spec.build()
        t = np.linspace(0, 1, 60)
        k = model.n_active
        A, w = rng.uniform(0.05, 0.25, k), rng.uniform(3, 8, k)
        q = A * np.sin(w * t[:, None])
        qd = A * w * np.cos(w * t[:, None])
        qdd = -A * w * w * np.sin(w * t[:, None])
        try:
            out = evaluate_chunk(model, q, qd, qdd, None, reactions=False)
        except (AssemblyError, SingularityError):
            continue        # this random geometry does not assemble over the motion: draw again
        if out["closure"].modules[0].condition.max() < 1e4:
            return model, q, qd, qdd, out
    pytest.fail(f"no assembling random {name} found")


@pytest.mark.parametrize("seed", range(3))
@pytest.mark.parametrize("name", ["parallel_elbow", "five_bar", "seven_bar"])
def test_random_planar_linkages_against_pinocchio_route(name, seed):
    """Random geometry and masses, base placement turned out of the world axes: MBMAP's
    efforts against the per-sample Pinocchio route; 1e-8 relative (closure tolerances)."""
    model, q, qd, qdd, out = _planar_case(name, seed)
    tau_route = closed_route(model, q, qd, qdd, out["q_tree"][0])
    assert np.abs(out["tau"] - tau_route).max() <= 1e-8 * np.abs(tau_route).max()
