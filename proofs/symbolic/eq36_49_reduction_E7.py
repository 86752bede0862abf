"""Reduction of Eq. 36 to Eq. 49 (end of Section IV) and erratum E7 (units of eps).

The paper: with B = H = G, calG^-1 calB = I, alpha = 1, "the two control laws differ only in the
extra terms resulted from importance sampling".  Restated on M = 3 samples, m = 2, with the
control-equivalent perturbation delta_u = calG^-1 calB eta / sqrt(dt) (E7):

  * with u = 0 and c = 1 every importance-sampling term of q~ (Eq. 35) vanishes, q~ = q,
    S~ = S, and with J = S the two updates are identical;
  * with u != 0 or c != 1 they differ (the extra terms are really there);
  * E7: eps ~ N(0, c Sigma_D) of Eq. 36 is in Brownian units; eps/sqrt(dt) has covariance
    c Sigma_D/dt, so Eq. 49's Sigma_D is our Sigma_D/dt (equal only for dt = 1).
"""
from proofkit import holds, fails, run, sp

dt, lam, c = sp.symbols("dt lambda c", positive=True)
M = 3
SD = sp.Matrix([[2, sp.Rational(1, 2)], [sp.Rational(1, 2), 1]])
G = sp.Matrix([[1, 0], [0, 1], [1, 2]])                  # n = 3, m = 2, B = H = G
calG = G.T * (G * SD * G.T).pinv() * G                   # = Sigma_D^-1 (E1)
calB = G.T * (G * SD * G.T).pinv() * G
BSB = calB                                               # B^T Sigma^+ B with B = G
R = lam * calG                                           # Eq. 14
Map = calG.inv() * calB                                  # = I

U = sp.Matrix(sp.symbols("u1 u2", real=True))
eta = [sp.Matrix(sp.symbols(f"eta{m}_1:3", real=True)) for m in range(M)]   # eps + I eps_J
q = sp.symbols(f"q0:{M}", real=True)                     # state cost of each sample (one step)


def q_tilde(qm, Uv, e):
    """Eq. 35 with eta in place of eps^(1) (Algorithm 1, E13)."""
    return (qm + (Uv.T * R * Uv)[0] / 2 + lam * (Uv.T * calB * e)[0] / sp.sqrt(dt)
            + lam * (1 - 1 / c) * (e.T * BSB * e)[0] / (2 * dt))


def eq36(Uv, cc):
    w = [sp.exp(-q_tilde(q[m], Uv, eta[m]).subs(c, cc) * dt / lam) for m in range(M)]
    return Uv + Map * sum((w[m] * eta[m] / sp.sqrt(dt) for m in range(M)), sp.zeros(2, 1)) / sum(w)


def eq49(Mu):
    J = [q[m] * dt for m in range(M)]                    # J = S
    w = [sp.exp(-J[m] / lam) for m in range(M)]
    du = [eta[m] / sp.sqrt(dt) for m in range(M)]        # eps_D + I eps_J in control units (E7)
    alpha = 1
    return Mu + alpha * sum((w[m] * du[m] for m in range(M)), sp.zeros(2, 1)) / sum(w)


def step_map_is_identity():
    """B = G: calG^-1 calB = I (E1), so Eq. 36's matrix transform goes to identity."""
    holds("calG^-1 calB = I", Map, sp.eye(2))


def step_q_tilde_reduces_to_q():
    """u = 0, c = 1: q~ = q (Eq. 35's three extra terms vanish), hence S~ = S."""
    for m in range(M):
        holds(f"q~ = q, sample {m}", q_tilde(q[m], sp.zeros(2, 1), eta[m]).subs(c, 1), q[m])


def step_eq36_equals_eq49():
    """B = H = G, alpha = 1, u = 0, c = 1, J = S: Eq. 36 = Eq. 49 (mu = 0)."""
    holds("Eq. 36 = Eq. 49", eq36(sp.zeros(2, 1), 1), eq49(sp.zeros(2, 1)))


def step_extra_terms_matter():
    """u != 0 or c != 1: the importance-sampling terms change the update."""
    wit = {dt: sp.Rational(1, 10), lam: 1, U[0]: sp.Rational(1, 2), U[1]: -1,
           **{q[m]: m for m in range(M)},
           **{eta[m][i]: sp.Rational((m + 1) * (2 * i - 1), 3) for m in range(M) for i in range(2)}}
    fails("Eq. 36 (u != 0, c = 1) = Eq. 49 (mu = u)", eq36(U, 1), eq49(U), wit)
    fails("Eq. 36 (u = 0, c = 2) = Eq. 49 (mu = 0)", eq36(sp.zeros(2, 1), 2), eq49(sp.zeros(2, 1)), wit)


def step_extra_terms_are_the_sampled_control_cost():
    """Eq. 36 with c -> oo = Eq. 49 with mu = u and J = S + sum 1/2 v^T R v dt, v = u + delta_u."""
    w49 = []
    for m in range(M):
        v = U + eta[m] / sp.sqrt(dt)
        w49.append(sp.exp(-(q[m] * dt + (v.T * R * v)[0] * dt / 2) / lam))
    eq49_J = U + sum((w49[m] * eta[m] / sp.sqrt(dt) for m in range(M)), sp.zeros(2, 1)) / sum(w49)
    w36 = [sp.exp(-(q_tilde(q[m], U, eta[m]).subs(c, sp.oo)) * dt / lam) for m in range(M)]
    eq36_inf = U + Map * sum((w36[m] * eta[m] / sp.sqrt(dt) for m in range(M)), sp.zeros(2, 1)) / sum(w36)
    holds("Eq. 36 (c -> oo) = Eq. 49 (J includes the sampled control cost)", eq36_inf, eq49_J)


def step_E7_units():
    """E7: Cov(eps/sqrt(dt)) = c Sigma_D/dt for eps ~ N(0, c Sigma_D); = Sigma_D only if c dt = 1."""
    L = SD.cholesky()                                    # eps = sqrt(c) L z
    cov = (sp.sqrt(c) * L / sp.sqrt(dt)) * (sp.sqrt(c) * L / sp.sqrt(dt)).T
    holds("Cov(delta_u) = c Sigma_D/dt", cov, c * SD / dt)
    fails("Eq. 49's Sigma_D read as ours (c = 1)", cov.subs(c, 1), SD, {dt: sp.Rational(1, 50)})


if __name__ == "__main__":
    run()
