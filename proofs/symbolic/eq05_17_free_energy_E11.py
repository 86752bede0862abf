"""Eq. 5, 7-11, 16-17, 19, 21: free energy, Jensen bound, optimal measure.  Erratum E11.

The measures are restated on a finite sample space of three trajectories X1, X2, X3 with
P-probabilities p_i and Q-probabilities q_i (all positive, summing to one) and costs S_i.
On a finite space dP/dQ is the ratio p_i/q_i, so every identity of Section III that is an
algebraic identity between expectations can be checked exactly.  The inequality of
Eq. 9/11 is reduced to an identity (gap = lambda * KL(Q || Q*)), whose non-negativity is
Gibbs' inequality; proofs/numeric/free_energy_bound_test.cpp checks the inequality itself on
random distributions.
"""
from proofkit import holds, fails, run, sp

lam = sp.Symbol("lambda", positive=True)
p1, p2, q1, q2 = sp.symbols("p1 p2 q1 q2", positive=True)
S = sp.symbols("S1:4", real=True)
P = [p1, p2, 1 - p1 - p2]
Q = [q1, q2, 1 - q1 - q2]
# The last probabilities are positive on the domain; tell SymPy so through substitution
# by positive symbols where logs need it.
p3, q3 = sp.symbols("p3 q3", positive=True)
Pp = [p1, p2, p3]
Qp = [q1, q2, q3]


def E(prob, vals):
    return sum(pi * v for pi, v in zip(prob, vals))


def Z(prob=Pp):
    return E(prob, [sp.exp(-s / lam) for s in S])


def F(prob=Pp):
    """Eq. 5: F(S) = -log E_P[exp(-S/lambda)]."""
    return -sp.log(Z(prob))


def KL(a, b):
    """Eq. 7: D_KL(M || N) = E_M[log dM/dN]."""
    return E(a, [sp.log(ai / bi) for ai, bi in zip(a, b)])


def on_simplex(expr):
    """Impose p3 = 1 - p1 - p2, q3 = 1 - q1 - q2 after logs have been expanded."""
    return expr.subs({p3: 1 - p1 - p2, q3: 1 - q1 - q2})


def step_eq08_change_of_measure():
    """Eq. 8: E_P[exp(-S/l)] = E_Q[exp(-S/l) dP/dQ]."""
    lhs = Z(Pp)
    rhs = E(Qp, [sp.exp(-s / lam) * pi / qi for s, pi, qi in zip(S, Pp, Qp)])
    holds("Eq. 8", lhs, rhs)


def step_eq10_E11_printed_sign_fails():
    """Eq. 10 first line (E11): printed log(dP/dQ) is wrong, log(dQ/dP) is right."""
    rhs9 = -E(Qp, [sp.log(sp.exp(-s / lam) * pi / qi) for s, pi, qi in zip(S, Pp, Qp)])
    printed = (1 / lam) * E(Qp, [s + lam * sp.log(pi / qi) for s, pi, qi in zip(S, Pp, Qp)])
    corrected = (1 / lam) * E(Qp, [s + lam * sp.log(qi / pi) for s, pi, qi in zip(S, Pp, Qp)])
    witness = {p1: sp.Rational(1, 5), p2: sp.Rational(3, 10), p3: sp.Rational(1, 2),
               q1: sp.Rational(1, 2), q2: sp.Rational(1, 4), q3: sp.Rational(1, 4),
               S[0]: 1, S[1]: 2, S[2]: 3, lam: 1}
    fails("Eq. 10 line 1 as printed (E11)", rhs9, printed, witness)
    holds("Eq. 10 line 1 corrected: (1/l) E_Q[S + l log dQ/dP]", rhs9, corrected)


def step_eq10_second_line():
    """Eq. 10 second line: (1/l)(E_Q[S] + l KL(Q||P)) equals the corrected first line."""
    corrected = (1 / lam) * E(Qp, [s + lam * sp.log(qi / pi) for s, pi, qi in zip(S, Pp, Qp)])
    holds("Eq. 10 line 2", corrected, (1 / lam) * (E(Qp, S) + lam * KL(Qp, Pp)))


def step_eq11_gap_is_kl_to_optimal():
    """Eq. 9/11: E_Q[S] + l KL(Q||P) - l F = l KL(Q||Q*) >= 0 (Gibbs), Q* from Eq. 17."""
    Qstar = [pi * sp.exp(-s / lam) / Z(Pp) for pi, s in zip(Pp, S)]
    gap = E(Qp, S) + lam * KL(Qp, Pp) - lam * F(Pp)
    holds("Eq. 11 gap identity", on_simplex(sp.expand_log(gap, force=True)),
          on_simplex(sp.expand_log(lam * KL(Qp, Qstar), force=True)))


def step_eq17_optimal_measure_normalised():
    """Eq. 17: dQ*/dP = exp(-S/l)/E_P[exp(-S/l)] is a probability density w.r.t. P."""
    Qstar = [pi * sp.exp(-s / lam) / Z(Pp) for pi, s in zip(Pp, S)]
    holds("Eq. 17: E_P[dQ*/dP] = 1", sum(Qstar), 1)


def step_eq16_bound_attained_at_optimal():
    """Eq. 16: at Q = Q*, E_Q*[S] + l KL(Q*||P) = l F, so the infimum is attained."""
    Qstar = [pi * sp.exp(-s / lam) / Z(Pp) for pi, s in zip(Pp, S)]
    val = E(Qstar, S) + lam * KL(Qstar, Pp)
    val = on_simplex(sp.expand_log(val, force=True))
    holds("Eq. 16 equality at Q*", val, on_simplex(lam * F(Pp)))


def step_eq19_chain_rule():
    """Eq. 19: log dQ*/dQ = log(dQ*/dP * dP/dQ) (chain rule of Radon-Nikodym derivatives)."""
    Qstar = [pi * sp.exp(-s / lam) / Z(Pp) for pi, s in zip(Pp, S)]
    for qs, pi, qi in zip(Qstar, Pp, Qp):
        holds("Eq. 19 pointwise", sp.log(qs / qi), sp.log((qs / pi) * (pi / qi)))


def step_eq21_kl_decomposition():
    """Eq. 21: KL(Q*||Q) = E_Q*[-S/l - log E_P[exp(-S/l)] + D], D = log dP/dQ."""
    Qstar = [pi * sp.exp(-s / lam) / Z(Pp) for pi, s in zip(Pp, S)]
    D = [sp.log(pi / qi) for pi, qi in zip(Pp, Qp)]
    rhs = E(Qstar, [-s / lam - sp.log(Z(Pp)) + d for s, d in zip(S, D)])
    holds("Eq. 21", sp.expand_log(KL(Qstar, Qp), force=True), sp.expand_log(rhs, force=True))


def step_eq21_control_enters_only_through_D():
    """Eq. 21 -> 22: only E_Q*[D] depends on Q (the control): d/dq_i of the first two terms is 0."""
    Qstar = [pi * sp.exp(-s / lam) / Z(Pp) for pi, s in zip(Pp, S)]
    first_two = E(Qstar, [-s / lam - sp.log(Z(Pp)) for s in S])
    for qi in (q1, q2, q3):
        holds(f"d/d{qi} of the control-free terms", sp.diff(first_two, qi), 0)


if __name__ == "__main__":
    run()
