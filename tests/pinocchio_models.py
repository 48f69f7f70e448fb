"""Pinocchio models built from an MBMAP engine model, for cross-checks in the tests and
side-by-side benchmarks (needs the optional `pin` package). Moving joints become Pinocchio RZ /
prismatic joints with the same placements; massive fixed bodies are appended to their parent
joint; massless fixed bodies are left out. `closed_route` is the independent per-sample route
for closed loops cut at planar, point (ball) or axis joints: closure Newton on Pinocchio frame placements, frame Jacobians, tree
RNEA and the virtual-work projection."""
import numpy as np
import pinocchio as pin

from mbmap.engine.kinematics import zero_placement
from mbmap.engine.model import FIXED, PRISMATIC, REVOLUTE


def to_pinocchio(model):
    """(pin.Model, joint id per MBMAP body (0 for the universe), placement of each body frame
    in its pin joint frame). Tree coordinates map to pin q in body order."""
    pm = pin.Model()
    pm.gravity.linear = np.asarray(model.gravity, float)
    jid = {-1: 0}
    in_joint = {-1: pin.SE3(model.base_rotation, model.base_position)}
    order = []
    for b in range(model.n_bodies):
        p = int(model.parent[b])
        position, rotation = zero_placement(model, b)
        placement = in_joint[p] * pin.SE3(rotation, position)
        inertia = pin.Inertia(float(model.mass[b]), model.com[b], model.inertia[b])
        if model.kind[b] == FIXED:
            jid[b], in_joint[b] = jid[p], placement
            if model.mass[b] > 0 or np.any(model.inertia[b]):
                pm.appendBodyToJoint(jid[p], inertia, placement)
            continue
        if model.kind[b] == REVOLUTE:
            joint = pin.JointModelRZ()
        elif model.kind[b] == PRISMATIC:
            joint = pin.JointModelPrismaticUnaligned(model.axis[b])
        jid[b] = pm.addJoint(jid[p], joint, placement, model.body_names[b])
        pm.appendBodyToJoint(jid[b], inertia, pin.SE3.Identity())
        in_joint[b] = pin.SE3.Identity()
        order.append(b)
    # pin orders q by joint creation = MBMAP body order; map tree coordinates onto it
    coord_of_body = {b: int(model.coord[b]) for b in order}
    perm = [coord_of_body[b] for b in order]          # pin q index i <- MBMAP tree coord perm[i]
    return pm, jid, in_joint, np.array(perm)


def cut_frames(pm, model, jid, in_joint):
    """Add a frame on each side of every cut; returns [(frame a, frame b, E)] with E (rows, 3)
    the closure directions in the world frame: the module plane's x and z (planar cuts), x, y,
    z (point cuts), or None for an axis cut (its frames' z axes, through the centre, meet;
    the directions across side b's axis are taken at each pose)."""
    frames = []
    for info in model.modules:
        for cut in info.structure.cuts:
            ids = []
            for body, point in ((cut.body_a, cut.point_a), (cut.body_b, cut.point_b)):
                g = info.bodies[body]
                place = (pin.SE3(_z_along(point), np.zeros(3)) if cut.kind == "axis"
                         else pin.SE3(np.eye(3), point))
                ids.append(pm.addFrame(pin.Frame(f"{info.name}/{cut.name}/{len(ids)}", jid[g], 0,
                                                 in_joint[g] * place, pin.FrameType.OP_FRAME)))
            if info.input_body >= 0:
                raise NotImplementedError("the Pinocchio route needs loops in modules on the base")
            R_W_I = model.base_rotation @ info.input_rotation
            E = {"planar": R_W_I[:, [0, 2]].T, "point": np.eye(3), "axis": None}[cut.kind]
            frames.append((ids[0], ids[1], E))
    return frames


def _z_along(axis):
    """A rotation whose z column is the unit vector `axis`."""
    z = np.asarray(axis, float) / np.linalg.norm(axis)
    x = np.cross([0.0, 1.0, 0.0] if abs(z[1]) < 0.9 else [1.0, 0.0, 0.0], z)
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])


def _across(axis):
    """Two unit rows (2, 3) perpendicular to `axis`."""
    R = _z_along(axis)
    return R[:, :2].T


def _skew(v):
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def closed_route(model, q, qd, qdd, q_start):
    """Active efforts (N, n_active) of a robot whose closed modules sit on a still base, one
    sample at a time in Pinocchio. q_start (n_tree,): tree coordinates of a pose near sample 0
    in the wanted assembly mode (warm start)."""
    pm, jid, in_joint, perm = to_pinocchio(model)
    frames = cut_frames(pm, model, jid, in_joint)
    pd = pm.createData()
    nt = model.n_tree
    na = model.n_active
    act = [i for i in range(nt) if perm[i] < na]
    pas = [i for i in range(nt) if perm[i] >= na]
    WORLD = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    qt = np.asarray(q_start, float)[perm].copy()
    tau = np.empty((len(q), na))

    def closure(qt):
        pin.forwardKinematics(pm, pd, qt)
        pin.updateFramePlacements(pm, pd)
        pin.computeJointJacobians(pm, pd, qt)
        r, J, dirs = [], [], []
        for fa, fb, E in frames:
            Ja = pin.getFrameJacobian(pm, pd, fa, WORLD)
            Jb = pin.getFrameJacobian(pm, pd, fb, WORLD)
            if E is None:                           # axis cut: z axes, d(axis) = ω × axis
                a, b = pd.oMf[fa].rotation[:, 2], pd.oMf[fb].rotation[:, 2]
                E = _across(b)
                r.append(E @ (a - b))
                J.append(E @ (-_skew(a) @ Ja[3:] + _skew(b) @ Jb[3:]))
            else:
                r.append(E @ (pd.oMf[fa].translation - pd.oMf[fb].translation))
                J.append(E @ (Ja[:3] - Jb[:3]))
            dirs.append(E)
        return np.concatenate(r), np.concatenate(J), dirs

    def bias(dirs):
        out = []
        for (fa, fb, kind), E in zip(frames, dirs):
            if kind is None:
                acc = []
                for f in (fa, fb):
                    x = pd.oMf[f].rotation[:, 2]
                    w = pin.getFrameVelocity(pm, pd, f, WORLD).angular
                    al = pin.getFrameAcceleration(pm, pd, f, WORLD).angular
                    acc.append(np.cross(al, x) + np.cross(w, np.cross(w, x)))
                out.append(E @ (acc[0] - acc[1]))
            else:
                out.append(E @ (pin.getFrameClassicalAcceleration(pm, pd, fa, WORLD).linear
                                - pin.getFrameClassicalAcceleration(pm, pd, fb, WORLD).linear))
        return np.concatenate(out)

    for k in range(len(q)):
        qt[act] = q[k][perm[act]]
        for _ in range(50):
            r, J, dirs = closure(qt)
            if np.abs(r).max() < 1e-13:
                break
            qt[pas] -= np.linalg.solve(J[:, pas], r)
        G = -np.linalg.solve(J[:, pas], J[:, act])
        v = np.zeros(nt)
        v[act] = qd[k][perm[act]]
        v[pas] = G @ v[act]
        pin.forwardKinematics(pm, pd, qt, v, np.zeros(nt))
        pin.updateFramePlacements(pm, pd)
        a = np.zeros(nt)
        a[act] = qdd[k][perm[act]]
        a[pas] = G @ a[act] - np.linalg.solve(J[:, pas], bias(dirs))
        tt = pin.rnea(pm, pd, qt, v, a)
        tau[k, perm[act]] = tt[act] + G.T @ tt[pas]
    return tau
