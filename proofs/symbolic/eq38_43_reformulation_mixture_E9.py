"""Eq. 38-43: stochastic-optimisation reformulation, product and mixture densities.  E9.

  Eq. 39  NEW SLIP (E16): argmax E[exp(-J/l)] is not argmin E[J] when J is random; the
          exponential shape turns the problem into a risk-seeking one,
          -l ln E[exp(-J/l)] = E[J] - Var[J]/(2 l) (exactly, for Gaussian J)
  Eq. 40  ln is strictly increasing: argmax ln E[.] = argmax E[.]
  Eq. 41  the log of the product density is the sum of per-step logs; it integrates to 1
  Eq. 42  E9: (2 pi)^n fails to normalise a density on R^m when m != n; (2 pi)^m passes;
          the printed two-branch expression is the joint density of (u_j, I_j), which sums to 1
          over I_j; the marginal is the mixture, which is not of the form h exp(theta^T T - A)
  Eq. 43  per branch, N(u; mu, Sigma_I) = h exp(theta^T T(u) - A(theta)) with
          T = Sigma_I^-1/2 u, theta = Sigma_I^-1/2 mu, A = 1/2 theta^T theta = 1/2 mu^T Sigma_I^-1 mu
"""
from proofkit import holds, fails, run, sp

lam, s, sJ, p, dt, nu = sp.symbols("lambda s sJ p dt nu", positive=True)
uu, mu, mJ = sp.symbols("u mu m_J", real=True)
oo = sp.oo


def npdf(x, m, v, dim_in_normaliser=1):
    return sp.exp(-(x - m) ** 2 / (2 * v)) / sp.sqrt((2 * sp.pi) ** dim_in_normaliser * v)


def step_eq39_E16_not_equivalent_for_random_J():
    """E16: two decisions, J_A = 1 surely, J_B in {0, 2.2} w.p. 1/2: Eq. 38 picks A, Eq. 39 picks B."""
    JA, JB = [1], [0, sp.Rational(11, 5)]
    EJ = lambda Js: sum(Js) / len(Js)                                   # noqa: E731
    EL = lambda Js: sum(sp.exp(-j / 1) for j in Js) / len(Js)           # noqa: E731  (lambda = 1)
    decisions = [JA, JB]
    pick38 = min(range(2), key=lambda i: EJ(decisions[i]))               # Eq. 38: arg min E[J]
    pick39 = max(range(2), key=lambda i: sp.N(EL(decisions[i])))         # Eq. 39: arg max E[L]
    print(f"    Eq. 38: E[J_A] = {EJ(JA)} < E[J_B] = {EJ(JB)};  Eq. 39: E[L_A] = "
          f"{sp.N(EL(JA), 4)} < E[L_B] = {sp.N(EL(JB), 4)}")
    fails("arg min E[J] (Eq. 38) = arg max E[exp(-J/l)] (Eq. 39)", sp.Integer(pick38),
          sp.Integer(pick39), {})
    holds("they agree once J is deterministic (J_B -> its mean)", sp.Integer(pick38),
          sp.Integer(max(range(2), key=lambda i: sp.N(EL([EJ(decisions[i])])))))


def step_eq39_E16_risk_sensitive_form():
    """E16: for J ~ N(mJ, s), -l ln E[exp(-J/l)] = mJ - s/(2 l): the variance enters (exact)."""
    J = sp.Symbol("J", real=True)
    EL = sp.integrate(sp.exp(-J / lam) * npdf(J, mJ, s), (J, -oo, oo))
    holds("certainty equivalent of Eq. 39", -lam * sp.log(EL), mJ - s / (2 * lam))
    holds("... which is E[J] only in the limit l -> oo",
          sp.limit(-lam * sp.log(EL), lam, oo), mJ)


def step_eq40_log_monotone():
    """Eq. 40: d/dy ln y = 1/y > 0 on y > 0, so the arg max is unchanged."""
    y = sp.Symbol("y", positive=True)
    assert sp.diff(sp.log(y), y).is_positive
    holds("d ln y / dy = 1/y", sp.diff(sp.log(y), y), 1 / y)


def step_eq41_product_density():
    """Eq. 41: ln prod_j p_j = sum_j ln p_j, and a product of normalised factors is normalised."""
    ps = sp.symbols("p0:4", positive=True)
    holds("ln of the product", sp.expand_log(sp.log(sp.Mul(*ps)), force=True),
          sum(sp.log(x) for x in ps))
    u0, u1 = sp.symbols("u0 u1", real=True)
    f = npdf(u0, mu, s) * npdf(u1, -mu, sJ)
    holds("product of two steps integrates to 1",
          sp.integrate(sp.integrate(f, (u0, -oo, oo)), (u1, -oo, oo)), 1)


def step_eq42_E9_dimension_of_normaliser():
    """E9: with u in R^m, (2 pi)^n (n = state dim) fails to normalise; (2 pi)^m passes (m = 1, n = 2)."""
    m_, n_ = 1, 2
    printed = sp.integrate(npdf(uu, mu, s, n_), (uu, -oo, oo))
    corrected = sp.integrate(npdf(uu, mu, s, m_), (uu, -oo, oo))
    fails("int of the (2 pi)^n density (m = 1, n = 2)", printed, 1, {})
    holds("... equals (2 pi)^((m-n)/2)", printed, (2 * sp.pi) ** sp.Rational(m_ - n_, 2))
    holds("int of the (2 pi)^m density", corrected, 1)


def step_eq42_E9_dimension_2d():
    """E9 in m = 2 (n = 4, as the quadrotor's thrust/torque channels would have n > m)."""
    u1, u2 = sp.symbols("u1 u2", real=True)
    s1, s2 = sp.symbols("s1 s2", positive=True)
    quad = sp.exp(-u1**2 / (2 * s1) - u2**2 / (2 * s2))
    for dim, expect in ((4, 1 / (2 * sp.pi)), (2, 1)):
        val = sp.integrate(sp.integrate(quad / sp.sqrt((2 * sp.pi) ** dim * s1 * s2),
                                        (u1, -oo, oo)), (u2, -oo, oo))
        holds(f"(2 pi)^{dim} normaliser integrates to {expect}", val, expect)


def branch(I, x, m_, SD, SJ):
    """The I-branch of Eq. 42 with the corrected (2 pi)^m normaliser (1-D)."""
    v = SD + I * SJ
    return (p if I else (1 - p)) * npdf(x, m_, v)


def step_eq42_E9_joint_not_conditional():
    """E9: Eq. 42 for a fixed I integrates to nu dt or 1 - nu dt; summed over I it integrates to 1."""
    b1 = sp.integrate(branch(1, uu, mu, s, sJ), (uu, -oo, oo))
    b0 = sp.integrate(branch(0, uu, mu, s, sJ), (uu, -oo, oo))
    holds("I = 1 branch integrates to nu dt", b1, p)
    holds("I = 0 branch integrates to 1 - nu dt", b0, 1 - p)
    fails("a branch alone is a density (integrates to 1)", b1, 1, {p: sp.Rational(1, 10)})
    holds("sum over I of the joint density integrates to 1", b0 + b1, 1)
    mixture = branch(1, uu, mu, s, sJ) + branch(0, uu, mu, s, sJ)
    holds("the marginal mixture integrates to 1", sp.integrate(mixture, (uu, -oo, oo)), 1)


def step_eq42_E9_mixture_not_exponential_family():
    """E9: d^2/dmu^2 ln p_mix(u; mu) depends on u, so the mixture is not h exp(theta T - A) in mu."""
    mixture = branch(1, uu, mu, s, sJ) + branch(0, uu, mu, s, sJ)
    d2 = sp.diff(sp.log(mixture), mu, 2)
    wit = {uu: 1, mu: 0, s: 1, sJ: 3, p: sp.Rational(1, 10)}
    fails("d/du of d^2/dmu^2 ln p_mix is zero", sp.diff(d2, uu), 0, wit)
    # while each branch has the constant curvature -1/Sigma_I
    for I in (0, 1):
        holds(f"branch I = {I}: d^2/dmu^2 ln p = -1/Sigma_I",
              sp.diff(sp.log(branch(I, uu, mu, s, sJ)), mu, 2), -1 / (s + I * sJ))


def step_eq42_43_exponential_family_1d():
    """Eq. 42 line 3 / Eq. 43 (1-D): each branch = h(u) exp(theta T(u) - A(theta))."""
    for I in (0, 1):
        v = s + I * sJ
        T = uu / sp.sqrt(v)
        th = mu / sp.sqrt(v)
        A = mu**2 / (2 * v)
        h = branch(1, uu, 0, s, sJ) * I + branch(0, uu, 0, s, sJ) * (1 - I)   # Eq. 43's h
        holds(f"I = {I}: branch = h exp(theta T - A)", branch(I, uu, mu, s, sJ), h * sp.exp(th * T - A))
        holds(f"I = {I}: A(theta) = theta^2/2 (Eq. 43 = Eq. 45)", A, th**2 / 2)


def step_eq42_43_exponential_family_2d():
    """Eq. 43 (m = 2, correlated): Sigma_I^-1/2 = S_I symmetric, N(u; mu, Sigma_I) = h exp(theta^T T - A)."""
    S0 = sp.Matrix([[2, 1], [1, 2]])                  # Sigma_D = S0^-2
    S1 = S0 / 2                                      # Sigma_D + Sigma_J = S1^-2 = 4 Sigma_D
    U = sp.Matrix(sp.symbols("u1 u2", real=True))
    Mu = sp.Matrix(sp.symbols("mu1 mu2", real=True))
    for I, S in ((0, S0), (1, S1)):
        Sig = (S * S).inv()
        dens = sp.exp(-((U - Mu).T * Sig.inv() * (U - Mu))[0] / 2) / sp.sqrt((2 * sp.pi) ** 2 * Sig.det())
        h = sp.exp(-(U.T * Sig.inv() * U)[0] / 2) / sp.sqrt((2 * sp.pi) ** 2 * Sig.det())
        T, th = S * U, S * Mu
        A = (Mu.T * Sig.inv() * Mu)[0] / 2
        holds(f"I = {I}: N(u; mu, Sigma_I) = h exp(theta^T T - A)", dens, h * sp.exp((th.T * T)[0] - A))
        holds(f"I = {I}: A = theta^T theta / 2", A, (th.T * th)[0] / 2)
    holds("Sigma_J = 3 Sigma_D is PSD here", ((S1 * S1).inv() - (S0 * S0).inv()),
          3 * (S0 * S0).inv())


if __name__ == "__main__":
    run()
