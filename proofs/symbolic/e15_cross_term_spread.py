"""Erratum/note E15: the importance-sampling cross term of Eq. 35 sets a scale that does not
depend on lambda.

Summed over the horizon (Eq. 34), the cross term is C = sum_j lambda u_j^T Sigma_D^{-1} eta_j sqrt(dt)
with eta_j ~ N(0, c Sigma_D) independent (no jumps).  In the weights it enters as C / lambda,
whose variance is c dt sum_j u_j^T Sigma_D^{-1} u_j = c N ||u||^2 in the metric Sigma_u^{-1} of the
control-equivalent noise Sigma_u = Sigma_D / dt (for constant u): lambda cancels.
Checked here for m = 2 with a full Sigma_D, symbolic u, c, dt, lambda, and N = 3 steps.
"""
from proofkit import holds, fails, run, sp

lam, c, dt = sp.symbols("lambda c dt", positive=True)
s11, s22 = sp.symbols("s11 s22", positive=True)
s12 = sp.symbols("s12", real=True)
u1, u2 = sp.symbols("u1 u2", real=True)
Sigma_D = sp.Matrix([[s11, s12], [s12, s22]])
Sigma_inv = Sigma_D.inv()
u = sp.Matrix([u1, u2])
N = 3


def step_E15_variance_of_cross_term_over_lambda():
    """Var[C/lambda] = c N dt u^T Sigma_D^{-1} u: a sum of independent linear forms of Gaussians."""
    # Var[a^T eta] = a^T (c Sigma_D) a for eta ~ N(0, c Sigma_D); the N steps are independent.
    a = (lam * Sigma_inv * u * sp.sqrt(dt)) / lam          # coefficient of eta_j in C / lambda
    variance = N * (a.T * (c * Sigma_D) * a)[0, 0]
    holds("Var[C / lambda]", variance, c * N * dt * (u.T * Sigma_inv * u)[0, 0])
    holds("lambda cancels", sp.diff(variance, lam), 0)
    # In the control-equivalent metric: ||u||^2_{Sigma_u^{-1}} = dt u^T Sigma_D^{-1} u.
    Sigma_u_inv = (Sigma_D / dt).inv()
    holds("= c N ||u||^2 in Sigma_u^{-1}", variance, c * N * (u.T * Sigma_u_inv * u)[0, 0])


def step_E15_printed_note_would_be_wrong_without_N():
    """A spread of sqrt(T) ||u||_{Sigma_u^{-1}} (T = N dt) is dimensionally off: it is sqrt(c N)."""
    variance = c * N * dt * (u.T * Sigma_inv * u)[0, 0]
    wrong = N * dt * dt * (u.T * Sigma_inv * u)[0, 0]      # T ||u||^2_{Sigma_u^{-1}}
    fails("T ||u||^2 in Sigma_u^{-1}", variance, wrong,
          {c: 1, dt: sp.Rational(1, 50), s11: 1, s22: 2, s12: sp.Rational(1, 3), u1: 1, u2: -1})


if __name__ == "__main__":
    run()
