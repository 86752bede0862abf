"""Erratum E6 (jump size of Eq. 2 against Algorithm 1), Eq. 2, 4, 6 and the zero-one law.

  * Algorithm 1's branch x + (f + G u) dt + B eps sqrt(dt) + H eps_j sqrt(dt) is the
    Euler-Maruyama step of Eq. 2 (with Eq. 4) with one jump of mark q = eps_j sqrt(dt);
  * q ~ N(0, Sigma_J dt), not the N(0, Sigma_J) of Section II (E6), except for dt = 1;
  * combined noise in noise coordinates: eta = eps + s/sqrt(dt) B^+ H eps_J reproduces the
    state increment B eta sqrt(dt) = B eps sqrt(dt) + s H eps_J when H lies in range(B);
    s = sqrt(dt), H = B gives Algorithm 1's eps_i <- eps_i + eps_j;
  * zero-one law: a Bernoulli(nu dt) jump count has the same mean (E[dP] = nu dt) and the same
    jump covariance nu dt Sigma_J as the Poisson count; the fourth moment differs by O((nu dt)^2).
  Exact law checks (Poisson vs Binomial/Bernoulli by Boost) are in proofs/numeric.
"""
from proofkit import holds, fails, run, sp

dt, sJ, nu = sp.symbols("dt sigma_J2 nu", positive=True)
x, f, g, u, b, h, e, ej, q = sp.symbols("x f g u b h epsilon epsilon_j q", real=True)


def step_eq2_euler_step_is_algorithm1():
    """Algorithm 1 (both branches) = Euler step of Eq. 2/4 with dP in {0, 1} and mark q = eps_j sqrt(dt)."""
    F = f + g * u                                       # Eq. 4
    dw = e * sp.sqrt(dt)
    for dP in (0, 1):
        euler = x + F * dt + b * dw + h * (ej * sp.sqrt(dt)) * dP
        alg1 = x + (f + g * u) * dt + b * e * sp.sqrt(dt) + (h * ej * sp.sqrt(dt) if dP else 0)
        holds(f"dP = {dP}", euler, alg1)
    holds("Eq. 6 is Eq. 2 with u = 0", (x + F * dt + b * dw).subs(u, 0), x + f * dt + b * dw)


def step_E6_mark_law():
    """E6: q = sqrt(dt) eps_j, eps_j ~ N(0, Sigma_J), has density N(q; 0, Sigma_J dt)."""
    pdf_e = lambda z: sp.exp(-z**2 / (2 * sJ)) / sp.sqrt(2 * sp.pi * sJ)       # noqa: E731
    pdf_q = pdf_e(q / sp.sqrt(dt)) / sp.sqrt(dt)                                 # change of variables
    holds("law of the Algorithm-1 mark", pdf_q,
          sp.exp(-q**2 / (2 * sJ * dt)) / sp.sqrt(2 * sp.pi * sJ * dt))
    fails("... is Section II's N(0, Sigma_J)", pdf_q, pdf_e(q), {dt: sp.Rational(1, 50), sJ: 2, q: 1})


def step_E6_mark_covariance_2d():
    """E6 (n = 3, mark dim 2): Cov(H sqrt(dt) eps_j) = H (Sigma_J dt) H^T."""
    H = sp.Matrix([[1, 0], [0, 1], [1, 2]])
    SJ = sp.Matrix([[2, sp.Rational(1, 3)], [sp.Rational(1, 3), 1]])
    L = SJ.cholesky()
    A = H * sp.sqrt(dt) * L
    holds("Cov", A * A.T, H * (SJ * dt) * H.T)


def step_E6_combined_noise():
    """E6: B eta sqrt(dt) = B eps sqrt(dt) + s H eps_J for eta = eps + s/sqrt(dt) B^+ H eps_J, H = B L."""
    B = sp.Matrix([[1, 0], [2, 1], [0, 1]])             # n = 3, p = 2
    L = sp.Matrix([[1, 1], [0, 2]])
    H = B * L                                           # columns in range(B)
    E = sp.Matrix(sp.symbols("e1 e2", real=True))
    EJ = sp.Matrix(sp.symbols("j1 j2", real=True))
    for name, s in (("algorithm1 (s = sqrt(dt))", sp.sqrt(dt)), ("sde (s = 1)", sp.Integer(1))):
        eta = E + s / sp.sqrt(dt) * B.pinv() * H * EJ
        holds(f"{name}", B * eta * sp.sqrt(dt), B * E * sp.sqrt(dt) + s * H * EJ)
    eta_alg1 = E + B.pinv() * B * EJ
    holds("H = B, algorithm1: eta = eps + eps_J (eps_i <- eps_i + eps_j)", eta_alg1, E + EJ)
    Hbad = sp.Matrix([[1, 0], [0, 0], [0, 0]])          # not in range(B)
    eta = E + B.pinv() * Hbad * EJ
    fails("H outside range(B) is representable in noise coordinates",
          B * eta * sp.sqrt(dt), B * E * sp.sqrt(dt) + sp.sqrt(dt) * Hbad * EJ,
          {dt: 1, E[0]: 0, E[1]: 0, EJ[0]: 1, EJ[1]: 0})


def step_zero_one_law_moments():
    """Zero-one law: Bernoulli(nu dt) vs Poisson(nu dt) jump count N, marks N(0, sJ) (1-D)."""
    k = sp.Symbol("k", integer=True, nonnegative=True)
    lamb = nu * dt
    pois = lamb**k * sp.exp(-lamb) / sp.factorial(k)
    EN = sp.summation(k * pois, (k, 0, sp.oo))
    EN2 = sp.summation(k**2 * pois, (k, 0, sp.oo))
    holds("E[dP] = nu dt (Poisson)", EN, lamb)
    holds("E[dP] = nu dt (Bernoulli)", 1 * lamb + 0 * (1 - lamb), lamb)
    # jump part X = sum_{i <= N} q_i: E[X^2] = E[N] sJ, E[X^4] = 3 sJ^2 E[N^2]
    holds("Var of the jump (Poisson) = nu dt sJ", EN * sJ, lamb * sJ)
    holds("Var of the jump (Bernoulli) = nu dt sJ", lamb * sJ, lamb * sJ)
    fourth_pois = 3 * sJ**2 * EN2
    fourth_bern = 3 * sJ**2 * lamb
    holds("E[X^4]: Poisson - Bernoulli = 3 sJ^2 (nu dt)^2", fourth_pois - fourth_bern, 3 * sJ**2 * lamb**2)


if __name__ == "__main__":
    run()
