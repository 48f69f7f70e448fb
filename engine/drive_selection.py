"""Choosing every active joint's drive from motor and gearbox catalogues, with the drives'
masses fed back into the efforts.

Each pass goes from the tool back to the base: joint j's efforts are computed on the robot
carrying the drives already chosen (this pass for the joints nearer the tool, the previous
pass for the others), every motor + gearbox combination is checked on every trajectory
(engine.drives.check_columns, all combinations side by side), and the best feasible one by the
objective is kept. Passes repeat until one chooses what the previous one chose: a fixed point
(in a serial chain the second pass confirms the first; closed chains couple their joints and
may take more).

Objectives: "mass" (lightest drive; ties by price, then margin), "price" (cheapest; drives
without a price rank after the priced ones), "margin" (the largest margin, 1 − the worst
utilisation over all checks and trajectories; ties by mass).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .drives import CHECKS, Drive, check_columns, violations, with_drives
from .dynamics import inverse_dynamics
from .errors import MBMAPError
from .model import Model

OBJECTIVES = ("mass", "price", "margin")
MAX_PASSES = 20
BLOCK_VALUES = 1 << 21     # samples × combinations checked at once: bounded memory


@dataclass(frozen=True)
class Motion:
    """One trajectory to check the drives on: t (N,) [s], q, qd, qdd (N, n_active), base an
    engine BaseMotion or None."""

    name: str
    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    base: object = None


@dataclass(frozen=True)
class Candidate:
    """One combination on one joint: its worst utilisation per check over the trajectories
    (check key -> (utilisation, trajectory, time)), and the failed checks (engine.drives
    .violations, each with its `trajectory`)."""

    drive: Drive
    utilisation: dict
    failures: tuple

    @property
    def worst(self) -> float:
        return max(u for u, _, _ in self.utilisation.values())

    @property
    def margin(self) -> float:
        return 1.0 - self.worst

    @property
    def feasible(self) -> bool:
        return self.worst <= 1.0


@dataclass(frozen=True)
class Selection:
    """drives (n_active,) the choice (for a joint where nothing fits: the combination closest
    to fitting); candidates: per joint, every combination ranked (feasible first, by the
    objective; the others by how far they miss); passes: how many passes the fixed point
    took; feasible: every joint has a fitting drive; model: the robot with the chosen drives."""

    drives: tuple
    candidates: tuple
    passes: int
    objective: str
    model: Model

    @property
    def feasible(self) -> bool:
        return all(c[0].feasible for c in self.candidates)

    def shortfalls(self) -> list:
        """(joint index, the closest Candidate) of every joint where no combination fits."""
        return [(j, c[0]) for j, c in enumerate(self.candidates) if not c[0].feasible]


def _rank_key(objective):
    def key(c: Candidate):
        if not c.feasible:
            return (1, c.worst, c.drive.mass)
        price = c.drive.price if c.drive.price is not None else math.inf
        if objective == "mass":
            return (0, c.drive.mass, price, -c.margin)
        if objective == "price":
            return (0, price, c.drive.mass, -c.margin)
        return (0, -c.margin, c.drive.mass)
    return key


def joint_candidates(model: Model, joint: int, combos, motions, objective="mass") -> list:
    """Every Drive of `combos` on active joint `joint` of `model` (which carries the other
    drives), checked on every Motion, ranked by `objective`. The combinations go through
    check_columns side by side, in blocks of at most BLOCK_VALUES samples × combinations."""
    n_combos = len(combos)
    worst = {k: (np.zeros(n_combos), [""] * n_combos, np.full(n_combos, np.nan)) for k in CHECKS}
    failures = [[] for _ in combos]
    for m in motions:
        n = len(m.t)
        columns = [np.asarray(a, float)[:, joint, None] for a in (m.qd, m.qdd)]
        columns.insert(0, inverse_dynamics(model, m.q, m.qd, m.qdd, m.base, times=m.t)[:, joint, None])
        step = max(1, BLOCK_VALUES // n)
        for start in range(0, n_combos, step):
            block = combos[start:start + step]
            out = check_columns(block, m.t, *(np.broadcast_to(c, (n, len(block))) for c in columns))
            for key, c in out["checks"].items():
                u, names, times = worst[key]
                better = np.nonzero(c["utilisation"] > u[start:start + len(block)])[0]
                u[start + better] = c["utilisation"][better]
                times[start + better] = c["time"][better]
                for i in better:
                    names[start + i] = m.name
            for i in range(len(block)):
                failures[start + i] += [{**v, "trajectory": m.name} for v in violations(out["checks"], i)]
    cands = [Candidate(d, {k: (float(worst[k][0][i]), worst[k][1][i], float(worst[k][2][i]))
                           for k in CHECKS},
                       tuple(sorted(failures[i], key=lambda v: -v["over"])))
             for i, d in enumerate(combos)]
    return sorted(cands, key=_rank_key(objective))


def select_drives(model: Model, motions, motors, gearboxes, objective: str = "mass",
                  max_passes: int = MAX_PASSES) -> Selection:
    """Choose a motor + gearbox for every active joint of `model` (see the module docstring):
    motions a list of Motion, motors / gearboxes lists of engine.drives.Motor / Gearbox."""
    if objective not in OBJECTIVES:
        raise MBMAPError(f"objective {objective!r}: use one of {', '.join(OBJECTIVES)}")
    if not motors or not gearboxes:
        raise MBMAPError("drive selection needs at least one motor and one gearbox")
    if not motions:
        raise MBMAPError("drive selection needs at least one trajectory")
    combos = [Drive(m, g) for m in motors for g in gearboxes]
    n = model.n_active
    chosen = [None] * n
    for passes in range(1, max_passes + 1):
        previous = list(chosen)
        ranked = [None] * n
        for j in range(n - 1, -1, -1):
            carrying = with_drives(model, chosen)
            ranked[j] = joint_candidates(carrying, j, combos, motions, objective)
            chosen[j] = ranked[j][0].drive
        if chosen == previous:
            return Selection(tuple(chosen), tuple(ranked), passes, objective,
                             with_drives(model, chosen))
    raise MBMAPError(f"the drive choice did not settle in {max_passes} passes (the joints' "
                     "choices keep changing each other); try another objective or catalogue")


def check_drives(model: Model, drives, motions) -> dict:
    """Check drives (n_active,) on `model` (which then carries them, engine.drives.with_drives)
    along every Motion: trajectory name -> engine.drives.check_columns dict (columns = active
    joints) with `time` (N,) and `violations`, a list of engine.drives.violations dicts each
    with its `joint` index."""
    carrying = with_drives(model, drives)
    out = {}
    for m in motions:
        tau = inverse_dynamics(carrying, m.q, m.qd, m.qdd, m.base, times=m.t)
        res = check_columns(drives, m.t, tau, m.qd, m.qdd)
        res["time"] = np.asarray(m.t, float)
        res["violations"] = [{**v, "joint": j} for j in range(len(drives))
                             for v in violations(res["checks"], j)]
        out[m.name] = res
    return out


def given_drives(model: Model, drives, motions) -> Selection:
    """The drives (n_active,) a designer chose, checked like a selection's (objective "given",
    one pass, each joint's only candidate its own drive) so that they print and store alike."""
    carrying = with_drives(model, drives)
    ranked = tuple(joint_candidates(carrying, j, [d], motions) for j, d in enumerate(drives))
    return Selection(tuple(drives), ranked, 1, "given", carrying)
