"""Erratum E4: accumulating S~ without dt (Algorithm 1) is not a change of lambda.

Per sample, Eq. 34 gives S~ = S + lambda L with S = sum_j q_j dt the state cost and
L = sum_j l_j the control and importance terms of q~ (Eq. 35) summed with their dt, so that
exp(-L) is dP/dQ up to the constant of E3. Algorithm 1 accumulates q~ without dt, i.e.
S~' = S~ / dt, and its weights are exp(-S~'/lambda) = exp(-S/(lambda dt)) exp(-L/dt): the
likelihood ratio is raised to the power 1/dt.

"Changing lambda" changes it everywhere it appears: in the temperature and in q~, whose control
and likelihood terms all carry lambda (R = lambda G, Eq. 14; Eq. 35), so Eq. 34 at lambda' has
S~(lambda') = S + lambda' L and log-weights -S/lambda' - L. Matching Algorithm 1's log-weights
-S/(lambda dt) - L/dt for every sample (up to a constant common to all samples) needs
lambda' = lambda dt from S and a factor 1/dt on L that no lambda' gives: only dt = 1, or an L
that is the same for every sample (u = 0 and c = 1: no cross and no exploration term), makes
the two agree.
"""
from proofkit import holds, fails, run, sp

lam, lam2, dt = sp.symbols("lambda lambda_prime dt", positive=True)
S, L, k = sp.symbols("S L k", real=True)


def step_E4_log_weight_of_algorithm_1():
    """exp(-S~'/lambda) = exp(-S/(lambda dt)) * exp(-L)^(1/dt)."""
    S_tilde = S + lam * L
    log_weight = -(S_tilde / dt) / lam
    holds("log weight", log_weight, -S / (lam * dt) - L / dt)


def step_E4_no_lambda_reproduces_eq34():
    """Matching the coefficients of S and L: lambda' = lambda dt from S, and L's needs dt = 1."""
    log_w_alg1 = -((S + lam * L) / dt) / lam           # Algorithm 1 at lambda
    log_w_eq34 = -(S + lam2 * L) / lam2                # Eq. 34 at lambda' (lambda inside q~ too)
    difference = sp.expand(log_w_alg1 - log_w_eq34)    # must be free of S and L (a constant)
    coeff_S = sp.diff(difference, S)
    coeff_L = sp.diff(difference, L)
    holds("S needs lambda' = lambda dt", sp.solve(sp.Eq(coeff_S, 0), lam2)[0], lam * dt)
    holds("L's coefficient does not depend on lambda'", sp.diff(coeff_L, lam2), 0)
    holds("L's coefficient is 1 - 1/dt", coeff_L, 1 - 1 / dt)
    # The erratum's former claim: "scaling S~ by 1/dt is equivalent to changing lambda".
    fails("some lambda' makes L's coefficient vanish", coeff_L, 0, {dt: sp.Rational(1, 50)})
    # The likelihood ratio is raised to the power 1/dt: exp(-L/dt) = (exp(-L))^(1/dt).
    holds("exp(-L/dt) = (dP/dQ)^(1/dt)", sp.exp(-L / dt), sp.exp(-L) ** (1 / dt))


def step_E4_equivalent_when_L_is_common():
    """With u = 0 and c = 1, L = 0 for every sample: then lambda' = lambda dt is exact."""
    log_w_alg1 = (-((S + lam * L) / dt) / lam).subs(L, 0)
    log_w_eq34 = (-(S + lam2 * L) / lam2).subs({L: 0, lam2: lam * dt})
    holds("L = 0: the weights agree at lambda' = lambda dt", log_w_alg1, log_w_eq34)


if __name__ == "__main__":
    run()
