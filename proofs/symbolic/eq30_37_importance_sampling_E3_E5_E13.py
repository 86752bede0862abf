"""Eq. 30-37: importance sampling of the optimal control.  Errata E3, E5, E13.

  Eq. 30  E_Q*[.] = E_P[exp(-S/l)/E_P[exp(-S/l)] .]
  Eq. 31  E5: calG^-1 calB is pulled out of the expectation although x_{t_j} is random
  Eq. 32  the change to Q shifts eps0 sqrt(dt) = K u dt + eps1 sqrt(dt), which returns u_j
  Eq. 33  E3: -l log dP/dQ for v ~ N(u, c Sigma_u) against N(0, Sigma_u), Sigma_u = Sigma_D/dt,
          delta_u = eps/sqrt(dt): the printed 1/2 on the cross term and dt on the exploration
          term are wrong; Eq. 35 (with Eq. 34's dt) is right
  Eq. 34-35  S~ = phi + sum q~ dt carries exactly -l log dP/dQ (up to a constant)
  Eq. 36-37  the constant and any baseline cancel in the self-normalised weights
  E13     with jumps, the Girsanov ratio involves the Brownian eps only; Algorithm 1's eta = eps + eps_J
          agrees with it iff there is no jump in the step (or u = 0 and c = 1)
"""
from proofkit import holds, fails, run, sp

dt, lam, c, s2 = sp.symbols("dt lambda c sigma2", positive=True)
u, e, eJ = sp.symbols("u epsilon epsilon_J", real=True)
W = {dt: sp.Rational(1, 50), lam: 2, c: 3, s2: sp.Rational(1, 2), u: sp.Rational(7, 10),
     e: sp.Rational(-3, 10), eJ: sp.Rational(9, 10)}


def logN(z, mean, var):
    return -(z - mean) ** 2 / (2 * var) - sp.log(2 * sp.pi * var) / 2


def mlogN(Z, M, S):
    d = Z - M
    return -(d.T * S.inv() * d)[0] / 2 - sp.log((2 * sp.pi) ** S.shape[0] * S.det()) / 2


# ---- Eq. 30, 31 -------------------------------------------------------------------------

def step_eq30_reweighting():
    """Eq. 30: E_Q*[X] = E_P[exp(-S/l) X]/E_P[exp(-S/l)] on a three-point space."""
    p = sp.symbols("p1:4", positive=True)
    S = sp.symbols("S1:4", real=True)
    X = sp.symbols("X1:4", real=True)
    Zp = sum(pi * sp.exp(-si / lam) for pi, si in zip(p, S))
    qstar = [pi * sp.exp(-si / lam) / Zp for pi, si in zip(p, S)]       # Eq. 17
    holds("Eq. 30", sum(q * x for q, x in zip(qstar, X)),
          sum(pi * sp.exp(-si / lam) * x / Zp for pi, si, x in zip(p, S, X)))


def step_eq31_E5_pulling_out_the_map():
    """E5: with a state-dependent calG(x), calB(x) the map cannot leave the expectation."""
    w = sp.Symbol("w", positive=True)                 # Q*-weights w, 1 - w of two paths
    ba, bb, g = sp.symbols("b_a b_b g", positive=True)  # B(x_a), B(x_b): state-dependent
    ea, eb = sp.symbols("e_a e_b", real=True)
    calG = lambda b: g * g / (b * b * s2)             # noqa: E731  (E1: Sigma = B Sigma_D B^T)
    calB = lambda b: g * b / (b * b * s2)             # noqa: E731
    mean = lambda fa, fb: w * fa + (1 - w) * fb       # noqa: E731
    eq30 = mean(calB(ba) * ea, calB(bb) * eb) / mean(calG(ba), calG(bb)) / sp.sqrt(dt)
    printed31 = calB(ba) / calG(ba) * mean(ea, eb) / sp.sqrt(dt)     # map at one state
    inside = mean(calB(ba) / calG(ba) * ea, calB(bb) / calG(bb) * eb) / sp.sqrt(dt)
    wit = {w: sp.Rational(1, 3), ba: 1, bb: 2, g: 1, ea: 1, eb: -1, s2: 1, dt: 1}
    fails("Eq. 31 (map pulled out) = Eq. 30 when B depends on x", printed31, eq30, wit)
    fails("Eq. 31 (map pulled out) = map kept inside when B depends on x", printed31, inside, wit)
    fails("map kept inside = Eq. 30 when B depends on x (the two estimators differ too)",
          inside, eq30, wit)
    for name, expr in (("Eq. 30", eq30), ("inside", inside)):
        holds(f"{name} = Eq. 31 when the map is state independent (b_a = b_b)",
              expr.subs(bb, ba), printed31)


# ---- Eq. 32: the mean shift ----------------------------------------------------------------

def step_eq32_mean_shift_returns_u():
    """Eq. 32: (1/dt) M sum_m w_m (K u dt + e_m sqrt(dt)) / sum w = u + (1/dt) M sum w e sqrt(dt)/sum w."""
    B = sp.Matrix([[1, 0], [2, 1], [0, 1]])
    K = sp.Matrix([[1], [2]])
    G = B * K
    SD = sp.Matrix([[2, sp.Rational(1, 2)], [sp.Rational(1, 2), 1]])
    Sp = (B * SD * B.T).pinv()
    M = (G.T * Sp * G).inv() * (G.T * Sp * B)        # calG^-1 calB (E1)
    w = sp.symbols("w1:3", positive=True)
    E = [sp.Matrix(sp.symbols(f"e{m}_1:3", real=True)) for m in (1, 2)]
    U = sp.Matrix([u])
    lhs = M * sum(((wm * (K * U * dt + Em * sp.sqrt(dt))) for wm, Em in zip(w, E)),
                  sp.zeros(2, 1)) / (sum(w) * dt)
    rhs = U + M * sum((wm * Em for wm, Em in zip(w, E)), sp.zeros(2, 1)) * sp.sqrt(dt) / (sum(w) * dt)
    holds("Eq. 32", lhs, rhs)


# ---- Eq. 33 (E3) ---------------------------------------------------------------------------

def step_eq20_in_Q_noise_gives_eq33_drift_terms():
    """Eq. 20 -> 33 (c = 1): with dw0 = K u dt + dw1, 1/2 u calG u dt - u calB dw0 = -1/2 u calG u dt - u calB dw1."""
    calG = calB = 1 / s2                              # B = G, K = 1 (E1)
    dw1 = e * sp.sqrt(dt)
    dw0 = u * dt + dw1
    holds("Eq. 20 rewritten in the Q-noise", u * calG * u * dt / 2 - u * calB * dw0,
          -(u * calG * u * dt / 2 + u * calB * dw1))


def derived_minus_lam_log_dPdQ_1d():
    """-l log dP/dQ at v = u + e/sqrt(dt): P: v ~ N(0, s2/dt), Q: v ~ N(u, c s2/dt)."""
    v = u + e / sp.sqrt(dt)
    return -lam * (logN(v, 0, s2 / dt) - logN(v, u, c * s2 / dt))


def step_eq33_E3_control_space_1d():
    """E3: derive -l log dP/dQ (m = 1); the printed Eq. 33 fails, the corrected form holds."""
    derived = derived_minus_lam_log_dPdQ_1d()
    calG = calB = BSB = 1 / s2                       # B = G (E1)
    corrected = lam * (u * calG * u * dt / 2 + u * calB * e * sp.sqrt(dt)
                       + (1 - 1 / c) * e * BSB * e / 2) - lam * sp.log(c) / 2
    printed = lam * (u * calG * u * dt + u * calB * e * sp.sqrt(dt)
                     + (1 - 1 / c) * e * BSB * e * dt) / 2
    holds("E3 corrected Eq. 33 (constant -l/2 log c per step)", derived, corrected)
    fails("Eq. 33 as printed", derived, printed, W)
    # not just the constant: the eps-dependence differs as printed
    fails("d/de of Eq. 33 as printed", sp.diff(derived, e), sp.diff(printed, e), W)
    fails("d/du of Eq. 33 as printed", sp.diff(derived, u), sp.diff(printed, u), W)


def step_eq33_E3_control_space_2d():
    """E3 for m = 2 with a correlated Sigma_D (constant -l m/2 log c per step)."""
    SD = sp.Matrix([[2, sp.Rational(1, 2)], [sp.Rational(1, 2), 1]])
    U = sp.Matrix(sp.symbols("u1 u2", real=True))
    Ep = sp.Matrix(sp.symbols("e1 e2", real=True))
    V = U + Ep / sp.sqrt(dt)
    derived = -lam * (mlogN(V, sp.zeros(2, 1), SD / dt) - mlogN(V, U, c * SD / dt))
    Si = SD.inv()
    corrected = lam * ((U.T * Si * U)[0] * dt / 2 + (U.T * Si * Ep)[0] * sp.sqrt(dt)
                       + (1 - 1 / c) * (Ep.T * Si * Ep)[0] / 2) - lam * sp.log(c)
    holds("E3 corrected Eq. 33 (m = 2)", sp.expand_log(derived, force=True),
          sp.expand_log(corrected, force=True))


def step_eq33_E3_state_space():
    """E3 in state space, n = p = 2, m = 1, B invertible, Sigma = B Sigma_D B^T (E1)."""
    B = sp.Matrix([[2, 1], [0, 1]])
    G = sp.Matrix([[1], [3]])
    SD = sp.Matrix([[2, sp.Rational(1, 2)], [sp.Rational(1, 2), 1]])
    Sg = B * SD * B.T
    U = sp.Matrix([u])
    Ep = sp.Matrix(sp.symbols("e1 e2", real=True))
    Y = G * U * dt + B * Ep * sp.sqrt(dt)           # Q-sample of x_{j+1} - x_j - f dt
    derived = -lam * (mlogN(Y, sp.zeros(2, 1), Sg * dt) - mlogN(Y, G * U * dt, c * Sg * dt))
    calG, calB, BSB = G.T * Sg.inv() * G, G.T * Sg.inv() * B, B.T * Sg.inv() * B
    corrected = lam * ((U.T * calG * U)[0] * dt / 2 + (U.T * calB * Ep)[0] * sp.sqrt(dt)
                       + (1 - 1 / c) * (Ep.T * BSB * Ep)[0] / 2) - lam * sp.log(c)
    holds("E3 corrected Eq. 33 (state space)", sp.expand_log(derived, force=True),
          sp.expand_log(corrected, force=True))


# ---- Eq. 34-37 ------------------------------------------------------------------------------

def q_tilde(q, uu, ee, R, calB, BSB):
    """Eq. 35 (scalar)."""
    return q + uu * R * uu / 2 + lam * uu * calB * ee / sp.sqrt(dt) \
        + lam * (1 - 1 / c) * ee * BSB * ee / (2 * dt)


def step_eq34_35_cost_carries_the_ratio():
    """Eq. 34-35: q~ dt - q dt = -l log dP/dQ + const per step, with R = l calG (Eq. 14)."""
    q = sp.Symbol("q", real=True)
    calG = calB = BSB = 1 / s2
    lhs = q_tilde(q, u, e, lam * calG, calB, BSB) * dt - q * dt
    holds("Eq. 35 x dt (Eq. 34)", lhs, derived_minus_lam_log_dPdQ_1d() + lam * sp.log(c) / 2)


def step_eq34_over_a_horizon():
    """Eq. 34: phi + sum_j q~_j dt = S + sum_j (-l log dP/dQ)_j + N l/2 log c (N = 3)."""
    N = 3
    qs = sp.symbols(f"q0:{N}", real=True)
    us = sp.symbols(f"u0:{N}", real=True)
    es = sp.symbols(f"e0:{N}", real=True)
    phi = sp.Symbol("phi", real=True)
    calG = calB = BSB = 1 / s2
    Stil = phi + sum(q_tilde(qs[j], us[j], es[j], lam * calG, calB, BSB) * dt for j in range(N))
    S = phi + sum(qs[j] * dt for j in range(N))
    mll = sum(derived_minus_lam_log_dPdQ_1d().subs({u: us[j], e: es[j]}) for j in range(N))
    holds("Eq. 34", Stil, S + mll + N * lam * sp.log(c) / 2)


def step_eq36_37_weights():
    """Eq. 36-37: exp(-S~/l) normalised = exp(-S/l) dP/dQ normalised; constant and baseline cancel."""
    S = sp.symbols("S1:4", real=True)
    L = sp.symbols("L1:4", real=True)                 # log dP/dQ of each sample
    k, rho = sp.symbols("k rho", real=True)           # dropped constant, baseline (e.g. min S~)
    Stil = [s - lam * l + k for s, l in zip(S, L)]
    w_tilde = [sp.exp(-(st - rho) / lam) for st in Stil]
    w_true = [sp.exp(-s / lam) * sp.exp(l) for s, l in zip(S, L)]
    for i in range(3):
        holds(f"normalised weight {i}", w_tilde[i] / sum(w_tilde), w_true[i] / sum(w_true))
    holds("Eq. 37 weights sum to 1", sum(wt / sum(w_tilde) for wt in w_tilde), 1)
    holds("Eq. 36: (1/dt) * eps sqrt(dt) = eps/sqrt(dt)", e * sp.sqrt(dt) / dt, e / sp.sqrt(dt))


# ---- E13 ---------------------------------------------------------------------------------

def step_E13_jump_noise_in_q_tilde():
    """E13: Girsanov (Brownian eps only) vs Algorithm 1 (eta = eps + eps_J) in q~."""
    q = sp.Symbol("q", real=True)
    calG = calB = BSB = 1 / s2
    eta = e + eJ                                     # algorithm1 scaling, H = B
    alg1 = q_tilde(q, u, eta, lam * calG, calB, BSB)
    girs = q_tilde(q, u, e, lam * calG, calB, BSB)
    fails("Algorithm 1's q~(eta) = Girsanov q~(eps) in a step with a jump", alg1, girs, W)
    holds("... difference", alg1 - girs,
          lam * u * eJ / (s2 * sp.sqrt(dt)) + lam * (1 - 1 / c) * (2 * e * eJ + eJ**2) / (2 * s2 * dt))
    holds("... equal in a step without a jump (eps_J = 0)", alg1.subs(eJ, 0), girs)
    holds("... equal when u = 0 and c = 1", alg1.subs({u: 0, c: 1}), girs.subs({u: 0, c: 1}))


if __name__ == "__main__":
    run()
