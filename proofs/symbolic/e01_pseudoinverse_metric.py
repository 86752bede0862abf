"""Erratum E1 (Eq. 12, 14, 20, 23, 24, 33, 35): Sigma = B Sigma_D B^T with a pseudo-inverse.

Claims checked:
  * with the printed Sigma = B B^T and p < n, Sigma is singular: Sigma^-1 does not exist;
  * for B = G of full column rank (n x m), G^T (G Sigma_D G^T)^+ G = Sigma_D^-1, so
    calG = calB = Sigma_D^-1, calG^-1 calB = I and R = lambda Sigma_D^-1 (Eq. 14);
    the printed Sigma = G G^T would give G^T (G G^T)^+ G = I instead (wrong unless Sigma_D = I);
  * for B of full column rank and G = B K (columns of G in range(B)):
    calG = K^T Sigma_D^-1 K, calB = K^T Sigma_D^-1, calG^-1 calB K = I, B^T Sigma^+ B = Sigma_D^-1.
Exact rational matrices (sympy's pinv), and a symbolic Sigma_D for which the closed-form
pseudo-inverse is verified through the four Penrose conditions.
"""
from proofkit import holds, fails, run, sp

R_ = sp.Rational
SD2 = sp.Matrix([[2, R_(1, 2)], [R_(1, 2), 1]])
SD3 = sp.Matrix([[3, 1, 0], [1, 2, R_(1, 3)], [0, R_(1, 3), 1]])
G32 = sp.Matrix([[1, 0], [2, 1], [0, 3]])            # n = 3, m = 2
G42 = sp.Matrix([[1, 2], [0, 1], [1, 1], [3, 0]])    # n = 4, m = 2
G43 = sp.Matrix([[1, 0, 1], [0, 1, 2], [1, 1, 0], [2, 0, 1]])  # n = 4, m = 3
CASES = [(G32, SD2), (G42, SD2), (G43, SD3)]


def step_printed_sigma_singular():
    """E1: Sigma = G G^T (n x n, rank m < n) is singular for every system with B = G."""
    for G, SD in CASES:
        holds(f"det(G G^T) = 0 for {G.shape}", (G * G.T).det(), 0)
        holds(f"det(G Sigma_D G^T) = 0 for {G.shape} (hence the pseudo-inverse)",
              (G * SD * G.T).det(), 0)


def step_pinv_metric_equals_inverse_noise_covariance():
    """E1: G^T (G Sigma_D G^T)^+ G = Sigma_D^-1 for full-column-rank G (exact pinv)."""
    for G, SD in CASES:
        holds(f"calG = Sigma_D^-1 for G {G.shape}", G.T * (G * SD * G.T).pinv() * G, SD.inv())


def step_printed_sigma_gives_identity_not_inverse_covariance():
    """E1: the printed Sigma = G G^T gives G^T (G G^T)^+ G = I, not Sigma_D^-1."""
    for G, SD in CASES:
        printed = G.T * (G * G.T).pinv() * G
        holds(f"G^T (G G^T)^+ G = I for {G.shape}", printed, sp.eye(G.shape[1]))
        fails(f"... which differs from Sigma_D^-1 for {G.shape}", printed, SD.inv(), {})


def step_symbolic_sigma_penrose():
    """E1 with a symbolic SPD Sigma_D: X = G(G^TG)^-1 Sigma_D^-1 (G^TG)^-1 G^T is (G Sigma_D G^T)^+."""
    a, c = sp.symbols("a c", positive=True)
    bb = sp.Symbol("b", real=True)
    SD = sp.Matrix([[a, bb], [bb, c]])
    G = G32
    A = G * SD * G.T
    GtGi = (G.T * G).inv()
    X = G * GtGi * SD.inv() * GtGi * G.T
    holds("A X A = A", A * X * A, A)
    holds("X A X = X", X * A * X, X)
    holds("(A X)^T = A X", (A * X).T, A * X)
    holds("(X A)^T = X A", (X * A).T, X * A)
    holds("G^T X G = Sigma_D^-1 (symbolic)", G.T * X * G, SD.inv())


def step_general_B_with_G_in_range():
    """E1: B full column rank, G = B K: calG = K^T SD^-1 K, calB = K^T SD^-1, calG^-1 calB K = I."""
    B = sp.Matrix([[1, 0, 1], [0, 1, 0], [2, 1, 0], [0, 0, 1]])   # n = 4, p = 3
    K = sp.Matrix([[1, 0], [2, 1], [0, 1]])                        # p x m, m = 2
    G = B * K
    SD = SD3
    Sp = (B * SD * B.T).pinv()
    calG = G.T * Sp * G
    calB = G.T * Sp * B
    holds("calG = K^T Sigma_D^-1 K", calG, K.T * SD.inv() * K)
    holds("calB = K^T Sigma_D^-1", calB, K.T * SD.inv())
    holds("calG^-1 calB K = I (Eq. 32: the mean shift returns u_j)", calG.inv() * calB * K, sp.eye(2))
    holds("B^T Sigma^+ B = Sigma_D^-1 (exploration term of Eq. 35)", B.T * Sp * B, SD.inv())
    holds("K = B^+ G", B.pinv() * G, K)


def step_B_equals_G_map_is_identity():
    """E1, Eq. 14, 23, 24 with B = G: calG = calB = Sigma_D^-1, calG^-1 calB = I, R = lambda Sigma_D^-1."""
    lam = sp.Symbol("lambda", positive=True)
    for G, SD in CASES:
        Sp = (G * SD * G.T).pinv()
        calG = G.T * Sp * G
        calB = G.T * Sp * G
        holds(f"calG^-1 calB = I for {G.shape}", calG.inv() * calB, sp.eye(G.shape[1]))
        holds(f"R = lambda Sigma_D^-1 for {G.shape}", lam * calG, lam * SD.inv())


if __name__ == "__main__":
    run()
