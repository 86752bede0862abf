"""Shared pieces of the outside-in cross-check suite (tests/crosscheck/).

Everything here is re-derived from the paper, docs/errata.md, ../shared/models.md and the
documented stream transforms of reference/include/mppi_jump/noise.hpp -- never from
reference/src. Plain Python 3, standard library only.

Contents:
  * Philox4x64-10 (Random123) and the noise transforms (uniform, Box-Muller, L z, zero-one jumps);
  * small dense linear algebra (Cholesky, triangular solves);
  * the cart pole of models.md (MPPI-Generic equations), its swing-up cost and Euler step;
  * a harness: running the program in a temporary directory, reading its CSV/JSON, comparing
    numbers with a relative tolerance, and the PASS / FAIL / SKIP protocol of the suite.
"""
import csv
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile

MASK64 = (1 << 64) - 1

# --------------------------------------------------------------------------------------------
# Philox4x64-10 (Salmon et al., "Parallel random numbers: as easy as 1, 2, 3", SC'11; Random123)
# --------------------------------------------------------------------------------------------
PHILOX_M0 = 0xD2E7470EE14C6C93
PHILOX_M1 = 0xCA5A826395121157
PHILOX_W0 = 0x9E3779B97F4A7C15
PHILOX_W1 = 0xBB67AE8584CAA73B


def philox4x64(counter, key, rounds=10):
    """Philox4x64-R of a 4-word counter and a 2-word key; returns the 4 output words."""
    c0, c1, c2, c3 = (w & MASK64 for w in counter)
    k0, k1 = (w & MASK64 for w in key)
    for r in range(rounds):
        if r:
            k0 = (k0 + PHILOX_W0) & MASK64
            k1 = (k1 + PHILOX_W1) & MASK64
        p0 = PHILOX_M0 * c0          # 128-bit products
        p1 = PHILOX_M1 * c2
        hi0, lo0 = p0 >> 64, p0 & MASK64
        hi1, lo1 = p1 >> 64, p1 & MASK64
        c0, c1, c2, c3 = hi1 ^ c1 ^ k0, lo1, hi0 ^ c3 ^ k1, lo0
    return (c0, c1, c2, c3)


# Known-answer vectors of Random123 (kat_vectors, philox4x64 10): (counter, key, result).
PHILOX_KAT = [
    ((0, 0, 0, 0), (0, 0),
     (0x16554d9eca36314c, 0xdb20fe9d672d0fdc, 0xd7e772cee186176b, 0x7e68b68aec7ba23b)),
    ((MASK64, MASK64, MASK64, MASK64), (MASK64, MASK64),
     (0x87b092c3013fe90b, 0x438c3c67be8d0224, 0x9cc7d7c69cd777b6, 0xa09caebf594f0ba0)),
    ((0x243f6a8885a308d3, 0x13198a2e03707344, 0xa4093822299f31d0, 0x082efa98ec4e6c89),
     (0x452821e638d01377, 0xbe5466cf34e90c6c),
     (0xa528f45403e61d95, 0x38c72dbd566e9788, 0xa5a1610e72fd18b5, 0x57bd43b5e52b7fe6)),
]

# Stream purposes (noise.hpp: part of the stream definition).
SAMPLING_DIFFUSION, SAMPLING_JUMP_TIME, SAMPLING_JUMP_MARK = 1, 2, 3
TRUE_DIFFUSION, TRUE_JUMP_TIME, TRUE_JUMP_MARK = 4, 5, 6


class Streams:
    """The documented transforms of noise.hpp on top of philox4x64, with optional planted
    faults (a set of names) so that the suite can check that its own checks bite."""

    def __init__(self, faults=()):
        self.faults = set(faults)
        self._cache = {}

    def block(self, seed, purpose, iteration, sample, step, block):
        k = (seed, purpose, iteration, sample, step, block)
        if k not in self._cache:
            rounds = 9 if "philox_rounds" in self.faults else 10
            counter = (iteration, sample, step, block)
            if "philox_counter_order" in self.faults:
                counter = (sample, iteration, step, block)
            self._cache[k] = philox4x64(counter, (seed, purpose), rounds)
        return self._cache[k]

    def uniform_from_word(self, w):
        if "uniform_no_half" in self.faults:
            return (w >> 12) * 2.0 ** -52
        return ((w >> 12) + 0.5) * 2.0 ** -52

    def uniform01(self, seed, purpose, iteration, sample, step):
        return self.uniform_from_word(self.block(seed, purpose, iteration, sample, step, 0)[0])

    def standard_normals(self, seed, purpose, iteration, sample, step, count):
        out = []
        b = 0
        while len(out) < count:
            w = self.block(seed, purpose, iteration, sample, step, b)
            for pair in ((w[0], w[1]), (w[2], w[3])):
                u0 = self.uniform_from_word(pair[0])
                u1 = self.uniform_from_word(pair[1])
                r = math.sqrt(-2.0 * math.log(u0))
                a = 2.0 * math.pi * u1
                if "box_muller_swap" in self.faults:
                    out += [r * math.sin(a), r * math.cos(a)]
                else:
                    out += [r * math.cos(a), r * math.sin(a)]
            b += 1
        return out[:count]

    def gaussian(self, seed, purpose, iteration, sample, step, chol_lower):
        n = len(chol_lower)
        z = self.standard_normals(seed, purpose, iteration, sample, step, n)
        L = chol_lower
        if "cholesky_upper" in self.faults:
            L = transpose(L)
        return matvec(L, z)

    def step_noise(self, seed, purposes, iteration, sample, step, chol_d, chol_j, jump_probability):
        """(ε, jump flag, mark) of one step: Algorithm 1's inner loop."""
        pd, pt, pm = purposes
        eps = self.gaussian(seed, pd, iteration, sample, step, chol_d)
        threshold = jump_probability
        p = self.uniform01(seed, pt, iteration, sample, step)
        jump = p < threshold
        if jump:
            mark = self.gaussian(seed, pm, iteration, sample, step, chol_j)
        else:
            mark = [0.0] * len(chol_j)
        return eps, jump, mark


# --------------------------------------------------------------------------------------------
# Small dense linear algebra (lists of lists)
# --------------------------------------------------------------------------------------------
def transpose(A):
    return [list(r) for r in zip(*A)]


def matvec(A, v):
    return [sum(a * b for a, b in zip(row, v)) for row in A]


def scaled(A, s):
    return [[s * a for a in row] for row in A]


def cholesky_lower(A):
    """L with L Lᵀ = A for a symmetric positive definite A (Cholesky–Banachiewicz)."""
    n = len(A)
    L = [[0.0] * n for _ in range(n)]
    for i in range(n):
        for j in range(i + 1):
            s = A[i][j] - sum(L[i][k] * L[j][k] for k in range(j))
            if i == j:
                if s <= 0:
                    raise ValueError("matrix not positive definite")
                L[i][i] = math.sqrt(s)
            else:
                L[i][j] = s / L[j][j]
    return L


def covariance(spec, n):
    """A covariance as the program accepts it: a number (times I), a diagonal list, or a matrix."""
    if isinstance(spec, (int, float)):
        return [[float(spec) if i == j else 0.0 for j in range(n)] for i in range(n)]
    if spec and isinstance(spec[0], (list, tuple)):
        return [[float(a) for a in row] for row in spec]
    if len(spec) == 1:
        return covariance(spec[0], n)
    return [[float(spec[i]) if i == j else 0.0 for j in range(n)] for i in range(n)]


def inverse_spd(A):
    """A⁻¹ of a symmetric positive definite matrix via its Cholesky factor."""
    n = len(A)
    L = cholesky_lower(A)
    inv = [[0.0] * n for _ in range(n)]
    for col in range(n):
        e = [1.0 if i == col else 0.0 for i in range(n)]
        y = [0.0] * n
        for i in range(n):                   # L y = e
            y[i] = (e[i] - sum(L[i][k] * y[k] for k in range(i))) / L[i][i]
        x = [0.0] * n
        for i in reversed(range(n)):         # Lᵀ x = y
            x[i] = (y[i] - sum(L[k][i] * x[k] for k in range(i + 1, n))) / L[i][i]
        for i in range(n):
            inv[i][col] = x[i]
    return inv


# --------------------------------------------------------------------------------------------
# Cart pole (../shared/models.md, MPPI-Generic): state [x, ẋ, θ, θ̇], θ = 0 hanging down
# --------------------------------------------------------------------------------------------
CARTPOLE = dict(mc=1.0, mp=1.0, l=1.0, g=9.81, force_limit=5.0)


def cartpole_f_G(x, faults=()):
    """Drift f(x) and the single column G(x) of the control-affine form ẋ = f + G F."""
    mc, mp, l, g = CARTPOLE["mc"], CARTPOLE["mp"], CARTPOLE["l"], CARTPOLE["g"]
    _, xd, th, thd = x
    s, c = math.sin(th), math.cos(th)
    D = mc + mp * s * s
    if "cartpole_no_sin2" in faults:
        D = mc + mp
    xdd0 = mp * s * (l * thd * thd + g * c) / D
    thdd0 = (-mp * l * thd * thd * c * s - (mc + mp) * g * s) / (l * D)
    gc = -c / (l * D)
    if "cartpole_G_sign" in faults:
        gc = -gc
    return [xd, xdd0, thd, thdd0], [0.0, 1.0 / D, 0.0, gc]


def cartpole_state_cost(x, faults=()):
    """q(x) = x² + ẋ² + 500 (1 + cos θ)² + θ̇² (Georgia Tech swing-up form, θ = 0 down)."""
    w_angle = 50.0 if "cost_angle_weight" in faults else 500.0
    return x[0] ** 2 + x[1] ** 2 + w_angle * (1.0 + math.cos(x[2])) ** 2 + x[3] ** 2


def cartpole_step(x, u, eta, dt, faults=()):
    """One Euler–Maruyama step with B = H = G: x + (f + G u) Δt + G η √Δt."""
    f, G = cartpole_f_G(x, faults)
    sq = math.sqrt(dt)
    return [x[i] + (f[i] + G[i] * u) * dt + G[i] * eta * sq for i in range(4)]


# --------------------------------------------------------------------------------------------
# Harness
# --------------------------------------------------------------------------------------------
class Check:
    """Collects comparisons; each records the worst relative error and any mismatch."""

    def __init__(self, name, rel):
        self.name = name
        self.rel = rel
        self.count = 0
        self.worst = 0.0
        self.failures = []

    def close(self, what, got, want, scale=0.0):
        """|got − want| ≤ rel · max(|got|, |want|, scale); `scale` is the size of the terms
        that produced the number (guards against a relative test on a cancelled sum)."""
        self.count += 1
        denom = max(abs(got), abs(want), scale, 1e-300)
        err = abs(got - want) / denom
        if not (err <= self.rel) or math.isnan(got) != math.isnan(want):
            if len(self.failures) < 8:
                self.failures.append("%s: program %r, re-derived %r (rel err %.3g)" % (what, got, want, err))
            else:
                self.failures.append(None)
        if err > self.worst and err == err:
            self.worst = err

    def equal(self, what, got, want):
        self.count += 1
        if got != want:
            if len(self.failures) < 8:
                self.failures.append("%s: program %r, re-derived %r" % (what, got, want))
            else:
                self.failures.append(None)

    def true(self, what, condition):
        self.equal(what, bool(condition), True)

    @property
    def ok(self):
        return not self.failures

    def report(self):
        shown = [f for f in self.failures if f]
        status = "ok" if self.ok else "MISMATCH (%d)" % len(self.failures)
        print("  %-58s %6d comparisons, worst rel err %.2e: %s" % (self.name, self.count, self.worst, status))
        for f in shown:
            print("      " + f)
        return self.ok


class Suite:
    """One test program: a temporary directory, the binary, and PASS / FAIL / SKIP bookkeeping."""

    def __init__(self, title):
        if len(sys.argv) < 2:
            print("usage: %s PATH/TO/mppi-jump" % sys.argv[0])
            sys.exit(2)
        self.binary = os.path.abspath(sys.argv[1])
        self.title = title
        self.tmp = tempfile.mkdtemp(prefix="mppi-xcheck-")
        self.failed = []
        self.skipped = []
        print("%s (binary %s)" % (title, self.binary))

    def path(self, name):
        return os.path.join(self.tmp, name)

    def run(self, args):
        """Run the program; returns the command line as text (for reports)."""
        cmd = [self.binary] + [str(a) for a in args]
        p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=120)
        shown = " ".join(["mppi-jump"] + [str(a) for a in args]).replace(self.tmp + os.sep, "")
        if p.returncode != 0:
            raise RuntimeError("command failed (exit %d): %s\n%s%s" % (p.returncode, shown, p.stdout, p.stderr))
        return shown

    def write_csv(self, name, header, rows):
        path = self.path(name)
        with open(path, "w") as fh:
            fh.write(",".join(header) + "\n")
            for r in rows:
                fh.write(",".join(repr(float(v)) for v in r) + "\n")
        return path

    def write_json(self, name, obj):
        path = self.path(name)
        with open(path, "w") as fh:
            json.dump(obj, fh)
        return path

    def read_json(self, name):
        with open(self.path(name)) as fh:
            return json.load(fh)

    def read_csv(self, name):
        with open(self.path(name)) as fh:
            # The program's CSVs open with a "# mppi-jump provenance {...}" line.
            rows = list(csv.reader(line for line in fh if not line.startswith("#")))
        return rows[0], rows[1:]

    def result(self, label, check, command=None):
        """Record a comparison that must hold."""
        if not check.report():
            self.failed.append(label + (" [" + command + "]" if command else ""))

    def expect_mismatch(self, label, check):
        """Record a planted-fault run: the comparison must NOT hold."""
        caught = not check.ok
        print("  planted fault %-44s %s" % (label, "caught" if caught else "NOT CAUGHT"))
        if not caught:
            self.failed.append("planted fault not caught: " + label)

    def skip(self, label, reason):
        print("SKIP %s: %s" % (label, reason))
        self.skipped.append(label)

    def finish(self):
        shutil.rmtree(self.tmp, ignore_errors=True)
        if self.failed:
            print("FAIL: " + "; ".join(self.failed))
            sys.exit(1)
        print("PASS%s" % (" (skipped: " + ", ".join(self.skipped) + ")" if self.skipped else ""))
        sys.exit(0)


def main_guard(suite, body):
    """Run body(suite); an unexpected exception is a failure, the directory is always removed."""
    try:
        body(suite)
    except Exception as e:  # noqa: BLE001 - report anything as a failed test
        import traceback
        traceback.print_exc()
        suite.failed.append("exception: %s" % e)
    suite.finish()
