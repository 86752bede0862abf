"""Golden files for the closed forms that reference/ relies on (Sophus sympy/ style).

  golden/q_tilde_eq35.json          q~ of Eq. 35 (importance_sampled_step_cost), 𝒢, ℬ, 𝒢⁻¹ℬ, R
  golden/weights_update_eq36_37.json Eq. 34 S~, Eq. 37 weights, Eq. 36 and Eq. 49 updates, tiny case
  golden/mixture_eq42.json          log densities of Eq. 42 (joint of (u, I) and the marginal mixture)

Every value is computed from first principles, not from the formula under test: q~ from the
log-ratio of the two Gaussian densities of the noise (P: eps0 ~ N(0, Sigma_D); Q: eta ~ N(0, c
Sigma_D) with eps0 sqrt(dt) = K u dt + eta sqrt(dt), Jacobian 1), i.e.

    q~ dt = q dt - lambda log(p(eps0)/q(eta)) + lambda (p/2) log c,

so that Eq. 35 itself is tested.  dt is a rational square (1/100, 1/25, 1/16) so q~ is an exact
rational; weights are evaluated to 30 digits and stored to 17.

    /usr/bin/python3 golden.py --check   # regenerate in memory, compare (CTest proof.golden.python_drift)
    /usr/bin/python3 golden.py --write   # rewrite the files (review the diff!)
"""
import json
import os
import sys

import sympy as sp

R_ = sp.Rational
HERE = os.path.dirname(os.path.abspath(__file__))
GOLDEN = os.path.join(HERE, "..", "golden")
REL_TOL = 1e-15


def num(x):
    """17 significant digits: enough to round-trip a double."""
    return float(sp.N(x, 30))


def mat(M):
    return [[num(v) for v in M.row(i)] for i in range(M.rows)]


def vec(v):
    return [num(x) for x in v]


def exact(x):
    return str(sp.nsimplify(x)) if x.is_Rational else None


def log_normal(z, cov):
    d = z.rows
    return -(z.T * cov.inv() * z)[0] / 2 - sp.log((2 * sp.pi) ** d * cov.det()) / 2


def q_tilde_first_principles(q, u, eta, K, SD, lam, c, dt):
    """-lambda log dP/dQ of one step in noise coordinates, plus q dt, divided by dt; the
    constant -lambda (p/2) log c of the log-ratio is removed (it cancels in Eq. 37)."""
    p = SD.rows
    eps0 = K * u * sp.sqrt(dt) + eta                       # eps0 sqrt(dt) = K u dt + eta sqrt(dt)
    log_ratio = log_normal(eps0, SD) - log_normal(eta, c * SD)
    val = (q * dt - lam * log_ratio + lam * R_(p, 2) * sp.log(c)) / dt
    return sp.nsimplify(sp.simplify(sp.expand_log(sp.expand(val), force=True)))


def metric(K, SD):
    Si = SD.inv()
    calG = K.T * Si * K
    calB = K.T * Si
    return calG, calB, calG.inv() * calB


def M(rows):
    return sp.Matrix([[sp.nsimplify(x) for x in r] for r in rows])


def V(xs):
    return sp.Matrix([sp.nsimplify(x) for x in xs])


Q_CASES = [
    # name, q, u, eta, K (p x m), Sigma_D (p x p), lambda, c, dt
    ("cartpole_like_B_eq_G_m1", R_(3, 2), [R_(1, 2)], [R_(-3, 10)], [[1]], [[R_(1, 4)]],
     R_(1), R_(1), R_(1, 100)),
    ("B_eq_G_m1_exploration", R_(3, 2), [R_(1, 2)], [R_(-3, 10)], [[1]], [[R_(1, 4)]],
     R_(2), R_(5), R_(1, 100)),
    ("B_eq_G_m2_correlated", R_(-1, 3), [R_(1), R_(-2)], [R_(2, 5), R_(1, 10)], [[1, 0], [0, 1]],
     [[2, R_(1, 2)], [R_(1, 2), 1]], R_(1, 2), R_(3), R_(1, 25)),
    ("quadrotor_like_m4", R_(7), [R_(1), R_(-1, 2), R_(1, 4), 0],
     [R_(1, 10), R_(-2, 10), R_(3, 10), R_(-4, 10)], [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]],
     [[4, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]], R_(10), R_(2), R_(1, 100)),
    ("general_K_p3_m2", R_(1, 5), [R_(3, 10), R_(-7, 10)], [R_(1, 2), R_(-1, 4), R_(1, 8)],
     [[1, 0], [2, 1], [0, 1]], [[3, 1, 0], [1, 2, R_(1, 3)], [0, R_(1, 3), 1]], R_(3, 2), R_(4),
     R_(1, 16)),
    ("c_below_one", 0, [R_(-1)], [R_(1, 5)], [[2]], [[R_(1, 2)]], R_(1, 4), R_(1, 2), R_(1, 25)),
]


def gen_q_tilde():
    cases = []
    for name, q, u, eta, K, SD, lam, c, dt in Q_CASES:
        q, u, eta, K, SD = sp.nsimplify(q), V(u), V(eta), M(K), M(SD)
        calG, calB, Map = metric(K, SD)
        qt = q_tilde_first_principles(q, u, eta, K, SD, lam, c, dt)
        # sanity: Eq. 35 (with R = lambda calG) gives the same rational -- the proof is in
        # eq30_37_importance_sampling_E3_E5_E13.py; here it guards the generator itself.
        eq35 = (q + (u.T * (lam * calG) * u)[0] / 2 + lam * (u.T * calB * eta)[0] / sp.sqrt(dt)
                + lam * (1 - 1 / c) * (eta.T * SD.inv() * eta)[0] / (2 * dt))
        assert sp.simplify(qt - eq35) == 0, name
        cases.append({
            "name": name, "state_cost": num(q), "u": vec(u), "eta": vec(eta),
            "control_channels_K": mat(K), "sigma_d": mat(SD),
            "lambda": num(lam), "exploration_c": num(c), "dt": num(dt),
            "metric_calG": mat(calG), "noise_metric_calB": mat(calB), "map": mat(Map),
            "control_cost_R": mat(lam * calG),
            "control_perturbation": vec(Map * eta / sp.sqrt(dt)),
            "q_tilde": num(qt), "q_tilde_exact": str(qt),
        })
    return {"what": "Eq. 35 q~ (importance_sampled_step_cost), Eq. 23-24 calG, calB, map, Eq. 14 R; "
                    "q~ derived from the Gaussian log-ratio of the step noise (docs/errata.md E1, E3)",
            "generator": "proofs/symbolic/golden.py", "sympy": sp.__version__, "cases": cases}


def gen_weights_update():
    # M = 3 samples, N = 2 steps, m = 2 controls, p = 3 noise components, general K
    K = M([[1, 0], [2, 1], [0, 1]])
    SD = M([[3, 1, 0], [1, 2, R_(1, 3)], [0, R_(1, 3), 1]])
    lam, c, dt, alpha = R_(1, 2), R_(2), R_(1, 25), R_(1, 2)
    U = sp.Matrix([[R_(1, 10), R_(-2, 10)], [R_(3, 10), R_(0)]])           # m x N
    q = [[R_(1), R_(2)], [R_(3, 2), R_(1, 2)], [R_(4), R_(0)]]              # q(x_j^m)
    phi = [R_(1, 2), R_(0), R_(1)]                                          # φ(x_N^m)
    eta = [[[R_(1, 5), R_(-1, 10), R_(0)], [R_(1, 10), R_(1, 10), R_(-1, 5)]],
           [[R_(-3, 10), R_(1, 5), R_(1, 10)], [R_(0), R_(-1, 10), R_(1, 10)]],
           [[R_(1, 10), R_(0), R_(-1, 10)], [R_(-1, 5), R_(3, 10), R_(0)]]]
    calG, calB, Map = metric(K, SD)
    Ms, N = 3, 2
    S_tilde, S_plain, pert = [], [], []
    for m in range(Ms):
        st = phi[m]
        sp_ = phi[m]
        P = sp.zeros(2, N)
        for j in range(N):
            e = V(eta[m][j])
            st += q_tilde_first_principles(q[m][j], U[:, j], e, K, SD, lam, c, dt) * dt  # Eq. 34
            sp_ += q[m][j] * dt
            P[:, j] = Map * e / sp.sqrt(dt)                                  # δu (E7)
        S_tilde.append(sp.nsimplify(st))
        S_plain.append(sp.nsimplify(sp_))
        pert.append(P)

    def weights(costs):
        lo = min(costs)
        w = [sp.exp(-(s - lo) / lam) for s in costs]
        return [x / sum(w) for x in w]

    w_is, w_sg = weights(S_tilde), weights(S_plain)
    upd_is = U + sum((w_is[m] * pert[m] for m in range(Ms)), sp.zeros(2, N))           # Eq. 36
    upd_sg = U + alpha * sum((w_sg[m] * pert[m] for m in range(Ms)), sp.zeros(2, N))   # Eq. 49
    return {
        "what": "Eq. 34 S~, Eq. 37 normalised weights, Eq. 36 update (weights of S~, step 1) and "
                "Eq. 49 update (weights of J = S, step alpha) on M = 3 samples, N = 2 steps",
        "generator": "proofs/symbolic/golden.py", "sympy": sp.__version__,
        "control_channels_K": mat(K), "sigma_d": mat(SD), "lambda": num(lam),
        "exploration_c": num(c), "dt": num(dt), "step_size_alpha": num(alpha),
        "controls": mat(U), "state_costs": [[num(x) for x in r] for r in q],
        "terminal_costs": [num(x) for x in phi],
        "eta": [[[num(x) for x in e] for e in s] for s in eta],
        "S_tilde": [num(x) for x in S_tilde], "S_tilde_exact": [str(x) for x in S_tilde],
        "S": [num(x) for x in S_plain],
        "perturbations": [mat(P) for P in pert],
        "weights_importance_sampling": [num(x) for x in w_is],
        "weights_stochastic_gradient": [num(x) for x in w_sg],
        "update_importance_sampling": mat(upd_is),
        "update_stochastic_gradient": mat(upd_sg),
    }


MIX_CASES = [
    ("m1_no_correlation", [R_(3, 10)], [R_(1, 10)], [[R_(1, 2)]], [[R_(2)]], R_(1, 200)),
    ("m1_far_tail", [R_(5)], [0], [[R_(1, 4)]], [[R_(3)]], R_(1, 20)),
    ("m2_correlated", [R_(1, 2), R_(-1, 4)], [R_(1, 10), 0], [[R_(1, 2), R_(1, 10)], [R_(1, 10), R_(3, 10)]],
     [[2, R_(-2, 5)], [R_(-2, 5), 1]], R_(1, 40)),
    ("m2_at_mean", [0, 0], [0, 0], [[1, 0], [0, 1]], [[20, 0], [0, 20]], R_(1, 250)),
]


def gen_mixture():
    cases = []
    for name, u, mu, SD, SJ, p in MIX_CASES:
        u, mu, SD, SJ = V(u), V(mu), M(SD), M(SJ)
        d = u - mu
        lj = sp.log(p) + log_normal(d, SD + SJ)
        ln = sp.log(1 - p) + log_normal(d, SD)
        lmix = sp.log(sp.exp(lj) + sp.exp(ln))
        cases.append({"name": name, "u": vec(u), "mean": vec(mu), "sigma_d": mat(SD),
                      "sigma_j": mat(SJ), "jump_probability": num(p),
                      "log_joint_jump": num(lj), "log_joint_no_jump": num(ln),
                      "log_mixture": num(lmix)})
    return {"what": "Eq. 42 with (2 pi)^m (docs/errata.md E9): log p(u, I=1), log p(u, I=0) and the "
                    "log of the marginal mixture",
            "generator": "proofs/symbolic/golden.py", "sympy": sp.__version__, "cases": cases}


FILES = {"q_tilde_eq35.json": gen_q_tilde, "weights_update_eq36_37.json": gen_weights_update,
         "mixture_eq42.json": gen_mixture}


def compare(a, b, path="$"):
    """Yield the paths where two JSON trees differ (numbers to REL_TOL, strings exactly)."""
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if k == "sympy":
                continue                                  # the version is reported, not compared
            if k not in a or k not in b:
                yield f"{path}.{k}: missing on one side"
            else:
                yield from compare(a[k], b[k], f"{path}.{k}")
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            yield f"{path}: length {len(a)} != {len(b)}"
        for i, (x, y) in enumerate(zip(a, b)):
            yield from compare(x, y, f"{path}[{i}]")
    elif isinstance(a, (int, float)) and isinstance(b, (int, float)):
        if abs(a - b) > REL_TOL * max(1.0, abs(a), abs(b)):
            yield f"{path}: {a!r} != {b!r}"
    elif a != b:
        yield f"{path}: {a!r} != {b!r}"


def main(argv):
    mode = argv[1] if len(argv) > 1 else "--check"
    if mode not in ("--check", "--write"):
        print(__doc__)
        return 2
    bad = 0
    for fname, gen in FILES.items():
        data = gen()
        path = os.path.join(GOLDEN, fname)
        if mode == "--write":
            with open(path, "w") as f:
                json.dump(data, f, indent=1)
                f.write("\n")
            print(f"wrote {path}")
            continue
        if not os.path.exists(path):
            print(f"[ FAIL ] {fname}: missing (run golden.py --write)")
            bad += 1
            continue
        with open(path) as f:
            stored = json.load(f)
        diffs = list(compare(json.loads(json.dumps(data)), stored))
        if diffs:
            bad += 1
            print(f"[ FAIL ] {fname}: {len(diffs)} drifted values")
            for d in diffs[:20]:
                print("    " + d)
        else:
            print(f"[  OK  ] {fname}: regenerated with SymPy {sp.__version__}, no drift")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
