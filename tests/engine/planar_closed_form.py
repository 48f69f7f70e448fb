"""Closed-form planar virtual work for checking linkages: every body turns in the vertical x–z
plane about +y; its pivot P and absolute angle phi are given as functions of the actuated
angles. Independent of the engine: plain analytic kinematics of each body's centre of mass.

Angle convention (docs/loops.md): a link at angle phi points along u(phi) = (cos phi, -sin phi).
"""
import numpy as np

G = np.array([0.0, -9.81])   # gravity in (x, z)


def u(phi):
    return np.stack([np.cos(phi), -np.sin(phi)], axis=-1)


def du(phi):
    return np.stack([-np.sin(phi), -np.cos(phi)], axis=-1)


def efforts(bodies, n_active):
    """bodies: list of dicts with m, c (cx, cy in the body frame), Izz (about the COM, the
    joint axis), phi/phid/phidd (N,), dphi (n_active,) constant ∂phi/∂theta, and for the pivot
    P, Pdd (N, 2) and dP (N, 2, n_active) (∂P/∂theta). Returns tau (N, n_active)."""
    tau = 0.0
    for b in bodies:
        phi, phid, phidd = b["phi"], b["phid"], b["phidd"]
        cx, cy = b["c"]
        arm = cx * u(phi) + cy * u(phi + np.pi / 2)          # COM relative to the pivot
        darm = cx * du(phi) + cy * du(phi + np.pi / 2)        # ∂arm/∂phi
        rdd = b["Pdd"] + darm * phidd[:, None] - arm * (phid ** 2)[:, None]
        dr = b["dP"] + darm[:, :, None] * np.asarray(b["dphi"])[None, None, :]
        force = b["m"] * (rdd - G)
        tau = tau + np.einsum("ni,nij->nj", force, dr) \
            + (b["Izz"] * phidd)[:, None] * np.asarray(b["dphi"])[None, :]
    return tau


def fixed_pivot(point, n, n_active):
    return {"P": np.broadcast_to(point, (n, 2)), "Pdd": np.zeros((n, 2)),
            "dP": np.zeros((n, 2, n_active))}


def moving_pivot(base, length, phi, phid, phidd, dphi):
    """A pivot at `length` along a link turning about the fixed point `base`."""
    P = base + length * u(phi)
    Pdd = length * (du(phi) * phidd[:, None] - u(phi) * (phid ** 2)[:, None])
    dP = length * du(phi)[:, :, None] * np.asarray(dphi)[None, None, :]
    return {"P": P, "Pdd": Pdd, "dP": dP}
