"""Eq. 22-29: discretisation of D(X,U), the two integral approximations, the optimum.  E2.

  Eq. 22  piecewise-constant u turns 1/2 int u^T calG u dt - int u^T calB dw into a sum over steps
  Eq. 25  N = T/dt steps cover [t0, T]
  Eq. 26  deterministic u_j leave the expectation (linearity)
  Eq. 27  int_{t_j}^{t_j+dt} calG dt = calG(t_j) dt + O(dt^2)
  Eq. 28  int calB dw ~ calB(t_j) eps sqrt(dt): same mean, variance error O(dt^2) (Ito isometry);
          eps ~ N(0, Sigma_D) is not "standard normal in each entry" unless Sigma_D = I (E2)
  Eq. 29  grad_u of the quadratic set to zero gives u* = (1/dt) E[calG]^-1 E[calB eps sqrt(dt)]
"""
from proofkit import holds, fails, run, sp

t, dt, s2 = sp.symbols("t dt sigma2", positive=True)
a0, a1, a2 = sp.symbols("a0 a1 a2", real=True)
kk = sp.Symbol("k", positive=True)


def step_eq22_drift_term_splits():
    """Eq. 22: 1/2 int_0^T u(t)^2 calG(t) dt = sum_j 1/2 u_j^2 int_{t_j}^{t_j+1} calG dt (N = 3)."""
    N = 3
    us = sp.symbols(f"u0:{N}", real=True)
    calG = a0 + a1 * t + a2 * t**2          # any integrable calG(t); polynomial keeps it exact
    upw = sp.Piecewise(*[(us[j], t < (j + 1) * dt) for j in range(N - 1)], (us[-1], True))
    lhs = sp.integrate(sp.Rational(1, 2) * upw**2 * calG, (t, 0, N * dt))
    rhs = sum(sp.Rational(1, 2) * us[j] ** 2 * sp.integrate(calG, (t, j * dt, (j + 1) * dt))
              for j in range(N))
    holds("Eq. 22 drift part", sp.piecewise_fold(lhs), rhs)


def step_eq22_stochastic_term_splits():
    """Eq. 22: an Ito sum on a grid refining the control steps regroups per step (exact)."""
    N, r = 3, 4                              # 3 control steps, 4 Ito sub-steps each
    us = sp.symbols(f"u0:{N}", real=True)
    Bk = sp.symbols(f"B0:{N * r}", real=True)
    dW = sp.symbols(f"dW0:{N * r}", real=True)
    lhs = sum(us[k // r] * Bk[k] * dW[k] for k in range(N * r))
    rhs = sum(us[j] * sum(Bk[k] * dW[k] for k in range(j * r, (j + 1) * r)) for j in range(N))
    holds("Eq. 22 Ito part", lhs, rhs)


def step_eq25_grid():
    """Eq. 25: N = T/dt steps of length dt end at T."""
    T = sp.Symbol("T", positive=True)
    N = T / dt
    holds("t_N = N dt = T", N * dt, T)


def step_eq26_linearity():
    """Eq. 26: E[1/2 u^T X u - u^T Y] = 1/2 u^T E[X] u - u^T E[Y] for deterministic u (m = 2)."""
    w = sp.Symbol("w", positive=True)       # two-point law: weights w, 1 - w
    U = sp.Matrix(sp.symbols("u1 u2", real=True))
    X1 = sp.Matrix(2, 2, sp.symbols("X1_0:4", real=True))
    X2 = sp.Matrix(2, 2, sp.symbols("X2_0:4", real=True))
    Y1 = sp.Matrix(sp.symbols("Y1_0:2", real=True))
    Y2 = sp.Matrix(sp.symbols("Y2_0:2", real=True))
    f = lambda X, Y: (U.T * X * U)[0] / 2 - (U.T * Y)[0]  # noqa: E731
    lhs = w * f(X1, Y1) + (1 - w) * f(X2, Y2)
    rhs = f(w * X1 + (1 - w) * X2, w * Y1 + (1 - w) * Y2)
    holds("Eq. 26", lhs, rhs)


def step_eq27_left_point_rule():
    """Eq. 27: int_{t_j}^{t_j+dt} calG - calG(t_j) dt = calG'(t_j) dt^2/2 + O(dt^3)."""
    tj = sp.Symbol("t_j", real=True)
    for calG in (a0 + a1 * t + a2 * t**2, sp.exp(kk * t), 2 + sp.sin(t)):
        err = sp.integrate(calG, (t, tj, tj + dt)) - calG.subs(t, tj) * dt
        holds(f"Eq. 27 error/dt -> 0 for {calG}", sp.limit(err / dt, dt, 0), 0)
        holds(f"Eq. 27 error/dt^2 -> calG'/2 for {calG}", sp.limit(err / dt**2, dt, 0),
              sp.diff(calG, t).subs(t, tj) / 2)


def step_eq28_ito_isometry():
    """Eq. 28: Var[int calB dw] = sigma2 int calB^2 dt vs Var[calB(t_j) eps sqrt(dt)]: error O(dt^2)."""
    tj = sp.Symbol("t_j", real=True)
    for calB in (a0 + a1 * t, sp.exp(kk * t), 1 + sp.cos(t)):
        exact = s2 * sp.integrate(calB**2, (t, tj, tj + dt))      # Ito isometry, dw ~ N(0, s2 dt)
        approx = calB.subs(t, tj) ** 2 * s2 * dt                   # eps ~ N(0, s2)
        holds(f"Eq. 28 variance error/dt -> 0 for {calB}", sp.limit((exact - approx) / dt, dt, 0), 0)
    # both have mean zero: E[dw] = 0 and E[eps] = 0 -- nothing to simplify.


def step_eq28_E2_standard_normal_claim():
    """E2: 'standard normal in each entry' gives Cov = I; eps ~ N(0, Sigma_D) needs Cov = Sigma_D."""
    SD = sp.Matrix([[2, sp.Rational(1, 2)], [sp.Rational(1, 2), 1]])
    L = SD.cholesky()
    holds("eps = L z, z standard normal entries, has Cov L L^T = Sigma_D", L * L.T, SD)
    fails("Cov of a standard-normal-entry vector (I) is Sigma_D (E2)", sp.eye(2), SD, {})


def step_eq29_stationary_point():
    """Eq. 29: grad of 1/2 u^T A u dt - u^T b is 0 at u* = (1/dt) A^-1 b, and the Hessian is A dt."""
    A = sp.Matrix([[sp.Symbol("A11", positive=True), sp.Symbol("A12", real=True)],
                   [sp.Symbol("A12", real=True), sp.Symbol("A22", positive=True)]])
    bvec = sp.Matrix(sp.symbols("b1 b2", real=True))
    U = sp.Matrix(sp.symbols("u1 u2", real=True))
    obj = (U.T * A * U)[0] * dt / 2 - (U.T * bvec)[0]
    grad = sp.Matrix([sp.diff(obj, ui) for ui in U])
    ustar = A.inv() * bvec / dt
    holds("Eq. 29 gradient vanishes at u*", grad.subs(dict(zip(U, ustar))), sp.zeros(2, 1))
    holds("Eq. 29 Hessian = E[calG] dt (positive definite, so u* is the minimum)",
          sp.hessian(obj, list(U)), A * dt)
    # the printed form: u* = (1/dt) E[calG]^-1 E[calB eps sqrt(dt)]; here b = E[calB eps sqrt(dt)]
    holds("Eq. 29 as printed", ustar, (1 / dt) * A.inv() * bvec)


if __name__ == "__main__":
    run()
