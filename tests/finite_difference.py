"""The central finite-difference Jacobian the tests compare the analytic Jacobians with."""
import numpy as np


def central_jacobian(rhs, x, rel_step=1e-6):
    """∂rhs/∂x at ``x`` by central differences, column j with the step rel_step·max(1, |x_j|)."""
    f0 = np.asarray(rhs(x))
    J = np.zeros((f0.shape[0], x.shape[0]))
    for j in range(x.shape[0]):
        h = rel_step * max(1.0, abs(x[j]))
        xp, xm = x.copy(), x.copy()
        xp[j] += h
        xm[j] -= h
        J[:, j] = (rhs(xp) - rhs(xm)) / (2 * h)
    return J


def sync_frame_jacobians(params):
    """(operating point, analytic Jacobian, central-difference Jacobian) of the synchronous-frame model of
    ``params`` at its operating point (``models.steady_state``)."""
    from models import steady_state as st
    op = st.operating_point(params)
    model = st.SyncFrameModel(params)
    J = model.jacobian(op.x)
    Jn = central_jacobian(model.rhs, op.x)
    assert Jn.shape == J.shape
    return op, J, Jn
