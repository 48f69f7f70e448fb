"""Poses and the tool Jacobian, batched over samples. World frame W; positions in m."""
from __future__ import annotations

import numpy as np

from .model import PRISMATIC, REVOLUTE, Model


def chain_poses(parent, kind, position, rotation, axis, offset, coord, q, R_root, p_root):
    """Poses of a chain of bodies given per body: parent index (-1: the root frame), joint
    kind, placement (position (nb, 3), rotation (nb, 3, 3)), prismatic axis (nb, 3), offset
    (nb,) and coordinate index into q (n, n_coord). R_root (3, 3) and p_root (3,) place the
    root frame. Returns rotations (n, nb, 3, 3) and positions (n, nb, 3) in the root's frame
    (views of body-major arrays)."""
    n = q.shape[0]
    nb = len(parent)
    R = np.empty((nb, n, 3, 3))      # body-major: each body's block is contiguous, so a
    p = np.empty((nb, n, 3))         # product with a constant matrix is one (3n, 3) GEMM
    for b in range(nb):
        par = parent[b]
        Rj, pos = R[b], p[b]
        if par < 0:
            Rj[:] = R_root @ rotation[b]
            pos[:] = p_root + R_root @ position[b]
        else:
            Rp = R[par].reshape(3 * n, 3)
            np.matmul(Rp, rotation[b], out=Rj.reshape(3 * n, 3))
            np.add(p[par], (Rp @ position[b]).reshape(n, 3), out=pos)
        if kind[b] == REVOLUTE:
            ang = q[:, coord[b]] + offset[b]
            c, s = np.cos(ang)[:, None], np.sin(ang)[:, None]
            x, y = Rj[:, :, 0].copy(), Rj[:, :, 1].copy()
            Rj[:, :, 0] = c * x + s * y
            Rj[:, :, 1] = c * y - s * x
        elif kind[b] == PRISMATIC:
            s = q[:, coord[b]] + offset[b]
            pos += (Rj.reshape(3 * n, 3) @ axis[b]).reshape(n, 3) * s[:, None]
    return R.transpose(1, 0, 2, 3), p.transpose(1, 0, 2)


def zero_placement(model: Model, b: int):
    """(position (3,), rotation (3, 3)) of body b's frame in its parent's frame with its joint
    coordinate at zero, the joint offset folded in (what exporters write as the joint origin)."""
    position, rotation = model.position[b].copy(), model.rotation[b].copy()
    if model.kind[b] == REVOLUTE:
        c, s = np.cos(model.offset[b]), np.sin(model.offset[b])
        rotation = rotation @ np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    elif model.kind[b] == PRISMATIC:
        position = position + rotation @ model.axis[b] * model.offset[b]
    return position, rotation


def body_poses(model: Model, q_tree: np.ndarray):
    """World rotation (n, nb, 3, 3) and position (n, nb, 3) of every body frame, from tree
    coordinates q_tree (n, n_tree). The base frame is at its placement."""
    return chain_poses(model.parent, model.kind, model.position, model.rotation, model.axis,
                       model.offset, model.coord, q_tree, model.base_rotation, model.base_position)


def tool_pose(model: Model, R_body, p_body):
    """Tool frame rotation (n, 3, 3) and position (n, 3) from the body poses."""
    Rb, pb = R_body[:, model.tool_body], p_body[:, model.tool_body]
    return Rb @ model.tool_rotation, pb + Rb @ model.tool_position


def ancestors(model: Model, body: int) -> list[int]:
    out = []
    while body >= 0:
        out.append(body)
        body = int(model.parent[body])
    return out


def tree_jacobian(model: Model, R_body, p_body):
    """Geometric Jacobian of the tool frame with respect to all tree coordinates,
    (n, 6, n_tree) in W: rows 0–2 the tool point's linear velocity, rows 3–5 the angular velocity."""
    n = R_body.shape[0]
    _, p_tool = tool_pose(model, R_body, p_body)
    J = np.zeros((n, 6, model.n_tree))
    for b in ancestors(model, model.tool_body):
        i = model.coord[b]
        if i < 0:
            continue
        if model.kind[b] == REVOLUTE:
            z = R_body[:, b, :, 2]
            J[:, :3, i] = np.cross(z, p_tool - p_body[:, b])
            J[:, 3:, i] = z
        else:
            J[:, :3, i] = R_body[:, b] @ model.axis[b]
    return J


def active_jacobian(model: Model, J_tree, closure=None):
    """Tool Jacobian with respect to the active joints (n, 6, n_active): J_a + J_p G per module."""
    J = J_tree[:, :, : model.n_active].copy()
    if closure is not None:
        for mc in closure.modules:
            G = mc.G.transpose(2, 0, 1)  # (n, n_p, n_a)
            J[:, :, list(mc.active)] += J_tree[:, :, list(mc.passive)] @ G
    return J
