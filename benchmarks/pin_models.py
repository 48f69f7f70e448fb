"""Pinocchio models built from an MBMAP engine model, for side-by-side benchmarks and
cross-checks (needs the optional `pin` package). Moving joints become Pinocchio RZ / prismatic
joints with the same placements; massive fixed bodies are appended to their parent joint;
massless fixed bodies are left out."""
import numpy as np
import pinocchio as pin

from engine.model import FIXED, PRISMATIC, REVOLUTE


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
        placement = in_joint[p] * pin.SE3(model.rotation[b], model.position[b])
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
        offset = pin.SE3(np.eye(3), np.zeros(3))
        if model.offset[b] != 0:
            if model.kind[b] == REVOLUTE:
                c, s = np.cos(model.offset[b]), np.sin(model.offset[b])
                offset = pin.SE3(np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]]), np.zeros(3))
            else:
                offset = pin.SE3(np.eye(3), model.axis[b] * model.offset[b])
        jid[b] = pm.addJoint(jid[p], joint, placement * offset, model.body_names[b])
        pm.appendBodyToJoint(jid[b], inertia, pin.SE3.Identity())
        in_joint[b] = pin.SE3.Identity()
        order.append(b)
    # pin orders q by joint creation = MBMAP body order; map tree coordinates onto it
    coord_of_body = {b: int(model.coord[b]) for b in order}
    perm = [coord_of_body[b] for b in order]          # pin q index i <- MBMAP tree coord perm[i]
    return pm, jid, in_joint, np.array(perm)
