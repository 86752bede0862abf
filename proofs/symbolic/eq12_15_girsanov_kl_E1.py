"""Eq. 12, 13, 14, 15, 20: Girsanov likelihood ratio, KL of Q against P, choice of R.  E1.

One Euler-Maruyama step of Eq. 2 (controlled, measure Q) and Eq. 6 (uncontrolled, P) from
the same x_t: with y = x_{t+dt} - x_t - f dt,

    Q:  y = G u dt + B dw1,    P:  y = B dw0,    dw ~ N(0, Sigma_D dt).

Both laws are Gaussian, so the Radon-Nikodym derivative is the density ratio and every
claim can be checked exactly.  Erratum E1: the covariance of B dw is B Sigma_D B^T, not
B B^T as printed; the printed Sigma passes only when Sigma_D = I.
"""
from proofkit import holds, fails, run, sp

u, y, x = sp.symbols("u y x", real=True)
dt, lam, s2, b, g, nu0, T, gam = sp.symbols("dt lambda sigma2 b g nu0 T gamma", positive=True)


def gauss_logpdf(z, mean, var):
    return -(z - mean) ** 2 / (2 * var) - sp.log(2 * sp.pi * var) / 2


def gauss_pdf(z, mean, var):
    return sp.exp(-(z - mean) ** 2 / (2 * var)) / sp.sqrt(2 * sp.pi * var)


# scalar case: state, control, noise all 1-D; B = b, G = g, Sigma_D = sigma2
Sig = b**2 * s2              # E1: the covariance of B dw per unit time
calG = g * g / Sig           # Eq. 23
calB = g * b / Sig           # Eq. 24 (G^T Sigma^-1 B)
logq_over_p = gauss_logpdf(y, g * u * dt, Sig * dt) - gauss_logpdf(y, 0, Sig * dt)


def step_eq12_diffusion_part():
    """Eq. 12: log dQ/dP = 1/2 u^T calG u dt + u^T calB dw1, with dw1 = (y - G u dt)/B."""
    dw1 = (y - g * u * dt) / b
    holds("Eq. 12 (scalar, Sigma = B Sigma_D B^T)", logq_over_p,
          sp.Rational(1, 2) * u * calG * u * dt + u * calB * dw1)


def step_eq12_E1_printed_sigma_fails():
    """E1: with the printed Sigma = B B^T the Girsanov exponent is wrong unless Sigma_D = 1."""
    dw1 = (y - g * u * dt) / b
    Sig_pr = b**2
    printed = sp.Rational(1, 2) * u * (g * g / Sig_pr) * u * dt + u * (g * b / Sig_pr) * dw1
    fails("Eq. 12 with Sigma = B B^T (E1)", logq_over_p, printed,
          {u: 1, y: 1, dt: sp.Rational(1, 10), b: 1, g: 1, s2: 2})
    holds("... and agrees when Sigma_D = 1", logq_over_p.subs(s2, 1), printed)


def step_eq20_inverse_ratio():
    """Eq. 20: log dP/dQ = 1/2 u^T calG u dt - u^T calB dw0, dw0 = y/B (the P-Brownian)."""
    dw0 = y / b
    holds("Eq. 20", -logq_over_p, sp.Rational(1, 2) * u * calG * u * dt - u * calB * dw0)


def step_eq12_20_expectation_one():
    """E_Q[dP/dQ] = 1 and E_P[dQ/dP] = 1 (the ratio is a density), by exact integration."""
    q = gauss_pdf(y, g * u * dt, Sig * dt)
    p = gauss_pdf(y, 0, Sig * dt)
    dPdQ = sp.exp(-logq_over_p)
    holds("E_Q[dP/dQ] = 1", sp.integrate(sp.simplify(q * dPdQ), (y, -sp.oo, sp.oo)), 1)
    holds("E_P[dQ/dP] = 1", sp.integrate(sp.simplify(p / dPdQ), (y, -sp.oo, sp.oo)), 1)


def step_eq13_kl_value():
    """Eq. 13: D_KL(Q||P) = E_Q[1/2 u^T G^T Sigma^-1 G u dt] (the dw1 term has Q-mean 0)."""
    q = gauss_pdf(y, g * u * dt, Sig * dt)
    kl = sp.integrate(sp.expand(q * logq_over_p), (y, -sp.oo, sp.oo))
    holds("Eq. 13", kl, sp.Rational(1, 2) * u * calG * u * dt)
    holds("E_Q[dw1] = 0", sp.integrate(q * (y - g * u * dt) / b, (y, -sp.oo, sp.oo)), 0)


def step_eq12_multivariate():
    """Eq. 12 and 20 for n = p = 2, m = 1 with a non-diagonal Sigma_D (exact rationals)."""
    B = sp.Matrix([[2, 1], [0, 1]])
    G = sp.Matrix([[1], [3]])
    SD = sp.Matrix([[2, sp.Rational(1, 2)], [sp.Rational(1, 2), 1]])
    Sg = B * SD * B.T
    Y = sp.Matrix(sp.symbols("y1 y2", real=True))
    U = sp.Matrix([u])
    mean = G * U * dt
    lq = -((Y - mean).T * (Sg * dt).inv() * (Y - mean))[0] / 2
    lp = -(Y.T * (Sg * dt).inv() * Y)[0] / 2       # same normaliser, it cancels
    calGm = G.T * Sg.inv() * G
    calBm = G.T * Sg.inv() * B
    dw1 = B.inv() * (Y - mean)
    dw0 = B.inv() * Y
    holds("Eq. 12 (2-D)", lq - lp, (U.T * calGm * U)[0] * dt / 2 + (U.T * calBm * dw1)[0])
    holds("Eq. 20 (2-D)", lp - lq, (U.T * calGm * U)[0] * dt / 2 - (U.T * calBm * dw0)[0])


def step_eq12_jump_part():
    """Eq. 12 jump factor: Poisson(gamma nu0 T)/Poisson(nu0 T) at k = exp(-(gamma-1) nu0 T) gamma^k."""
    k = sp.Symbol("k", integer=True, nonnegative=True)
    pois = lambda rate, kk: rate**kk * sp.exp(-rate) / sp.factorial(kk)  # noqa: E731
    ratio = pois(gam * nu0 * T, k) / pois(nu0 * T, k)
    holds("Eq. 12 jump-rate factor", sp.powsimp(sp.expand_power_base(ratio, force=True), force=True),
          sp.exp(-(gam - 1) * nu0 * T) * gam**k)
    holds("gamma^J = 1 drops the factor", (sp.exp(-(gam - 1) * nu0 * T) * gam**k).subs(gam, 1), 1)
    # mark factor: gamma^M(q) = phi1(q)/phi0(q); equal mark laws give 1 for every mark
    qm, sj = sp.symbols("q sigmaJ2", positive=True)
    holds("gamma^M = 1 for equal mark laws", gauss_pdf(qm, 0, sj) / gauss_pdf(qm, 0, sj), 1)


def step_eq14_15_control_cost():
    """Eq. 14 -> 15: with R = lambda calG, lambda * (1/2 u^T calG u) = 1/2 u^T R u (m = 2)."""
    Gm = sp.Matrix(2, 2, lambda i, j: sp.Symbol(f"G{min(i, j)}{max(i, j)}", real=True))
    U = sp.Matrix(sp.symbols("u1 u2", real=True))
    R = lam * Gm
    holds("Eq. 15", lam * (U.T * Gm * U)[0] / 2, (U.T * R * U)[0] / 2)


def step_eq15_over_a_horizon():
    """Eq. 15: E_Q[S] + lambda KL = E_Q[S + 1/2 int u^T R u dt] for a piecewise-constant u."""
    N = 3
    us = sp.symbols(f"u0:{N}", real=True)
    Gs = sp.symbols(f"calG0:{N}", positive=True)
    ES = sp.Symbol("ES", real=True)
    kl = sum(sp.Rational(1, 2) * ui * Gi * ui * dt for ui, Gi in zip(us, Gs))
    holds("Eq. 15 summed", ES + lam * kl,
          ES + sp.Rational(1, 2) * sum(ui * (lam * Gi) * ui * dt for ui, Gi in zip(us, Gs)))


if __name__ == "__main__":
    run()
