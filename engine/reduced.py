"""The model the effort-only passes run on: fixed bodies folded away.

A fixed body carried (through fixed joints only) by the base moves with the base and loads
only the base: it is left out. A fixed body on a moving body is merged into that body
(composite mass, centre of mass and inertia). Joint efforts are unchanged — exactly; module
interface loads and per-body reactions need the full model and are not computed on this one.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from .model import FIXED, Model


def _merge(m1, c1, I1, m2, c2, I2):
    """Composite of two bodies given in the same frame: (mass, com (3,), inertia (3, 3))."""
    m = m1 + m2
    if m == 0:
        return 0.0, np.zeros(3), I1 + I2
    c = (m1 * c1 + m2 * c2) / m
    I = I1 + I2
    for mass, ci in ((m1, c1), (m2, c2)):
        d = ci - c
        I = I + mass * (d @ d * np.eye(3) - np.outer(d, d))
    return m, c, I


def effort_model(model: Model) -> Model:
    """The reduced model (cached on the model)."""
    cached = model.__dict__.get("_effort_model")
    if cached is not None:
        return cached
    keep, new_index = [], {}
    frame = {-1: (-1, np.zeros(3), np.eye(3))}   # body -> (kept carrier, position, rotation)
    mass, com, inertia = {}, {}, {}
    for b in range(model.n_bodies):
        carrier, P, R = frame[int(model.parent[b])]
        pos, rot = P + R @ model.position[b], R @ model.rotation[b]
        if model.kind[b] == FIXED:
            frame[b] = (carrier, pos, rot)
            if carrier >= 0:
                mass[carrier], com[carrier], inertia[carrier] = _merge(
                    mass[carrier], com[carrier], inertia[carrier], model.mass[b],
                    pos + rot @ model.com[b], rot @ model.inertia[b] @ rot.T)
            continue
        new_index[b] = len(keep)
        keep.append((b, carrier, pos, rot))
        frame[b] = (b, np.zeros(3), np.eye(3))
        mass[b], com[b], inertia[b] = model.mass[b], model.com[b].copy(), model.inertia[b].copy()
    tool_carrier, tP, tR = frame[model.tool_body]
    if tool_carrier < 0:
        out = model
    else:
        kept = [k[0] for k in keep]
        parent = np.array([new_index[c] if c >= 0 else -1 for _, c, _, _ in keep], dtype=int)
        needs = np.zeros(len(kept), dtype=bool)
        for j, b in enumerate(kept):
            needs[j] = mass[b] > 0 or np.any(inertia[b])
        needs[new_index[tool_carrier]] = True
        for j in range(len(kept) - 1, -1, -1):
            if needs[j] and parent[j] >= 0:
                needs[parent[j]] = True
        out = replace(
            model, modules=(), body_names=tuple(model.body_names[b] for b in kept),
            parent=parent, kind=model.kind[kept], position=np.array([k[2] for k in keep]),
            rotation=np.array([k[3] for k in keep]), axis=model.axis[kept],
            offset=model.offset[kept], coord=model.coord[kept],
            mass=np.array([mass[b] for b in kept]), com=np.array([com[b] for b in kept]),
            inertia=np.array([inertia[b] for b in kept]),
            sketch=tuple(model.sketch[b] for b in kept), radius=model.radius[kept],
            needs_motion=needs, tool_body=new_index[tool_carrier],
            tool_position=tP + tR @ model.tool_position, tool_rotation=tR @ model.tool_rotation,
            payload_body=-1)
    object.__setattr__(model, "_effort_model", out)
    return out
