"""Loop outputs in a documented, continuous frame with the right unit: an axis cut (spherical
module) reports its constraint moment [N m] in the cut joint's own frame, its force is zero,
a planar cut's moment is zero; closure residuals in m (planar) and rad (axis)."""
import numpy as np

from mbmap.engine import trajectory as tr
from mbmap.engine.evaluate import RESULT_FIELDS, evaluate
from mbmap.engine.loops import _cut_frame
from mbmap.module_library import RobotSpec


def _sinusoid(model, n=401):
    k = model.n_active
    return tr.sinusoid(q0=np.zeros(k), amplitude=0.5, frequency=0.5, duration=2.0, n_samples=n,
                       phase=np.linspace(0.0, 1.5, k))


def test_spherical_cut_moments_are_continuous_and_in_newton_metres():
    model = RobotSpec.from_sequence("9").build()
    t = _sinusoid(model)
    res = evaluate(model, t.t, t.q, t.qd, t.qdd, chunk=64)
    pm, pf = res["pin_moment"], res["pin_force"]
    assert pm.shape == (401, 2, 2) and RESULT_FIELDS["pin_moment"][0] == "N m"
    assert not np.any(pf)                                       # axis cuts carry no force
    peak = np.abs(pm).max()
    assert peak > 0.1
    assert np.abs(np.diff(pm, axis=0)).max() < 0.02 * peak      # smooth: no basis switches
    assert RESULT_FIELDS["closure_residual_angle"][0] == "rad"
    assert res["closure_residual_angle"].max() < 1e-10 and not np.any(res["closure_residual"])


def test_the_cut_moment_is_the_constraint_moment_across_the_axis():
    """The stored components, turned back into the module input frame, are perpendicular to
    the cut axis and have the magnitude of the constraint moment the loop solution gives."""
    from mbmap.engine import loops
    from mbmap.engine.planar_closure import closure_kernel
    from mbmap.engine.dynamics import evaluate_chunk
    model = RobotSpec.from_sequence("9").build()
    t = _sinusoid(model, 41)
    out = evaluate_chunk(model, t.q, t.qd, t.qdd, None, reactions=True)
    mc = out["closure"].modules[0]
    st = model.modules[0].structure
    geo = closure_kernel(st).reaction_geometry(mc.q)
    for c, cut in enumerate(st.cuts):
        lam_I = np.einsum("nij,ni->nj", geo.projectors[c], mc.lam[:, 2 * c:2 * c + 2])
        R_cut = geo.R[:, cut.body_a] @ _cut_frame(cut.point_a)
        m_cut = np.concatenate([out["pin_moment"][:, c], np.zeros((41, 1))], axis=1)
        m_I = np.einsum("nij,nj->ni", R_cut, m_cut)
        axis_I = geo.R[:, cut.body_a] @ cut.point_a
        assert np.abs(np.einsum("ni,ni->n", m_I, axis_I)).max() <= 1e-12 * np.abs(m_I).max()
        np.testing.assert_allclose(np.linalg.norm(m_I, axis=1), np.linalg.norm(lam_I, axis=1),
                                   rtol=1e-12, atol=1e-12)
        assert np.allclose(R_cut[:, :, 2], axis_I, atol=1e-12)     # z along the cut axis


def test_planar_cuts_have_forces_and_no_moment():
    model = RobotSpec.from_sequence("2 8 5").build()
    t = _sinusoid(model, 51)
    res = evaluate(model, t.t, t.q, t.qd, t.qdd)
    assert np.abs(res["pin_force"]).max() > 1.0 and not np.any(res["pin_moment"])
    assert not np.any(res["closure_residual_angle"])
