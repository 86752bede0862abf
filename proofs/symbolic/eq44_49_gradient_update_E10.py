"""Eq. 44-49: gradient of l(theta), score, theta and mu updates.  Erratum E10.

  Eq. 44  grad l = int L grad p / int L p = int L p grad ln p / int L p
  Eq. 45  grad_theta_j ln p(U; theta) = T(u_j) - theta_j  (A = theta^T theta / 2)
  Eq. 46  = Eq. 44 with Eq. 45; checked in closed form for a Gaussian policy and quadratic J
  Eq. 47  gradient ascent; with alpha = 1 it jumps to the weighted mean of T(u)
  Eq. 48  theta = Sigma_I^-1/2 mu: for a FIXED I the factor cancels and gives Eq. 49;
          E10: when I differs between samples the printed Eq. 48 does not reduce to Eq. 49;
          Eq. 49 is the per-sample preconditioned score Sigma_I grad_mu ln p = u - mu
  Eq. 49  u_j - mu_j = eps_D + I eps_J
"""
from proofkit import holds, fails, run, sp

lam, s, k, alpha = sp.symbols("lambda s k alpha", positive=True)
uu, th, a = sp.symbols("u theta a", real=True)
oo = sp.oo


def step_eq44_46_closed_form():
    """Eq. 44/46: p = N(u; sqrt(s) theta, s), J = k (u - a)^2: d/dtheta l = E_L[T - theta] exactly."""
    s, k, lam = sp.Integer(4), sp.Rational(1, 2), sp.Rational(3, 2)    # theta, a stay symbolic
    T = uu / sp.sqrt(s)
    mean = sp.sqrt(s) * th
    p = sp.exp(-(uu - mean) ** 2 / (2 * s)) / sp.sqrt(2 * sp.pi * s)
    L = sp.exp(-k * (uu - a) ** 2 / lam)
    num0 = sp.simplify(sp.integrate(L * p, (uu, -oo, oo)))
    l_theta = sp.log(num0)
    grad_direct = sp.diff(l_theta, th)
    # Eq. 44 first form: int L dp/dtheta / int L p
    g44a = sp.integrate(sp.simplify(L * sp.diff(p, th)), (uu, -oo, oo)) / num0
    # Eq. 46: int L p (T - theta) / int L p
    g46 = sp.integrate(sp.expand(L * p * (T - th)), (uu, -oo, oo)) / num0
    holds("Eq. 44 line 1", grad_direct, g44a)
    holds("Eq. 44 line 2 (log-derivative trick): dp/dtheta = p d ln p/dtheta", sp.diff(p, th),
          p * sp.diff(sp.log(p), th))
    holds("Eq. 46", grad_direct, g46)


def step_eq45_score():
    """Eq. 45: grad_theta_j sum_k (ln h(u_k) + theta_k^T T(u_k) - theta_k^T theta_k/2) = T(u_j) - theta_j."""
    N, m = 2, 2
    thetas = [sp.Matrix(sp.symbols(f"theta{j}_1:{m + 1}", real=True)) for j in range(N)]
    Ts = [sp.Matrix(sp.symbols(f"T{j}_1:{m + 1}", real=True)) for j in range(N)]
    lnh = sp.symbols(f"lnh0:{N}", real=True)
    lnp = sum(lnh[j] + (thetas[j].T * Ts[j])[0] - (thetas[j].T * thetas[j])[0] / 2 for j in range(N))
    for j in range(N):
        grad = sp.Matrix([sp.diff(lnp, x) for x in thetas[j]])
        holds(f"Eq. 45, j = {j}", grad, Ts[j] - thetas[j])


def step_eq45_score_from_density():
    """Eq. 45 from the Gaussian itself: d/dtheta ln N(u; Sigma^1/2 theta, Sigma) = Sigma^-1/2 u - theta."""
    S = sp.Matrix([[2, 1], [1, 2]])                    # Sigma^-1/2 (symmetric), Sigma = S^-2
    Sig = (S * S).inv()
    U = sp.Matrix(sp.symbols("u1 u2", real=True))
    Th = sp.Matrix(sp.symbols("t1 t2", real=True))
    Mu = Sig * S * Th                                  # = Sigma^1/2 theta
    holds("Sigma^1/2 = S^-1", Sig * S, S.inv())
    lnp = -((U - Mu).T * Sig.inv() * (U - Mu))[0] / 2
    grad = sp.Matrix([sp.diff(lnp, x) for x in Th])
    holds("Eq. 45 (2-D)", grad, S * U - Th)


def step_eq47_alpha_one():
    """Eq. 47: theta + alpha E_w[T - theta] with normalised weights; alpha = 1 gives E_w[T]."""
    w = sp.symbols("w1:4", positive=True)
    Tm = sp.symbols("T1:4", real=True)
    Ew = lambda xs: sum(wi * x for wi, x in zip(w, xs)) / sum(w)   # noqa: E731
    upd = th + alpha * Ew([t - th for t in Tm])
    holds("Eq. 47 = (1 - alpha) theta + alpha E_w[T]", upd, (1 - alpha) * th + alpha * Ew(Tm))
    holds("alpha = 1", upd.subs(alpha, 1), Ew(Tm))


def step_eq48_fixed_I_gives_eq49():
    """Eq. 48 -> 49 for one FIXED I: multiplying by Sigma_I^1/2 cancels the factor (m = 2)."""
    S = sp.Matrix([[2, 1], [1, 2]])                    # Sigma_I^-1/2
    Mu = sp.Matrix(sp.symbols("mu1 mu2", real=True))
    w = sp.symbols("w1:3", positive=True)
    Us = [sp.Matrix(sp.symbols(f"u{m}_1:3", real=True)) for m in (1, 2)]
    Ew = lambda xs: sum((wi * x for wi, x in zip(w, xs)), sp.zeros(2, 1)) / sum(w)  # noqa: E731
    eq48_rhs = S * Mu + alpha * Ew([S * (Um - Mu) for Um in Us])
    mu_next = S.inv() * eq48_rhs
    holds("Eq. 49 line 1 (fixed I)", mu_next, Mu + alpha * Ew([Um - Mu for Um in Us]))


def step_eq48_E10_random_I():
    """E10: samples with I = 0 and I = 1: Sigma_I*^1/2 E_w[Sigma_I^-1/2 (u - mu)] != E_w[u - mu]."""
    sD, sJ = sp.symbols("sigma_D2 sigma_J2", positive=True)
    w1, w2 = sp.symbols("w1 w2", positive=True)
    d1, d2 = sp.symbols("d1 d2", real=True)            # u - mu of a no-jump and a jump sample
    r = lambda I: 1 / sp.sqrt(sD + I * sJ)           # noqa: E731  Sigma_I^-1/2 (1-D)
    inner = (w1 * r(0) * d1 + w2 * r(1) * d2) / (w1 + w2)
    eq49 = (w1 * d1 + w2 * d2) / (w1 + w2)
    wit = {sD: 1, sJ: 3, w1: 1, w2: 1, d1: 1, d2: 1}
    for I_out in (0, 1):
        fails(f"Eq. 48 (outer factor with I = {I_out}) reduces to Eq. 49", inner / r(I_out), eq49, wit)
    holds("... it does when Sigma_J = 0 (no jump noise)", (inner / r(0)).subs(sJ, 0), eq49)
    # Eq. 49 as the per-sample preconditioned score of the mean: Sigma_I d/dmu ln N(u; mu, Sigma_I) = u - mu
    for I in (0, 1):
        v = sD + I * sJ
        mu = sp.Symbol("mu", real=True)
        lnp = -(uu - mu) ** 2 / (2 * v) - sp.log(2 * sp.pi * v) / 2
        holds(f"I = {I}: Sigma_I * score_mu = u - mu", v * sp.diff(lnp, mu), uu - mu)


def step_eq49_noise_form():
    """Eq. 49 line 2: u_j = mu_j + eps_D + eps_J I_j, so u_j - mu_j = eps_D + I_j eps_J."""
    mu, eD, eJ, I = sp.symbols("mu epsilon_D epsilon_J I", real=True)
    holds("Eq. 49 line 2", (mu + eD + eJ * I) - mu, eD + I * eJ)


if __name__ == "__main__":
    run()
