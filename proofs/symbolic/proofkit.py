"""Tiny harness for the symbolic proofs (Sophus sympy/ style).

Every proof file defines functions named ``step_*``; each one restates one step of the
paper's derivation and asserts it with :func:`holds` (``simplify(lhs - rhs) == 0``) or,
where the paper is wrong as printed, :func:`fails` for the printed form next to
:func:`holds` for the corrected one.  :func:`run` executes every step of the calling module,
prints one line per step and exits non-zero if any step fails, so that CTest (label
``proof``) reports the failure.

Run with Debian's /usr/bin/python3 (python3-sympy 1.11.x), the version the golden files in
``proofs/golden`` were generated with.
"""
import inspect
import sys
import traceback

import sympy as sp

__all__ = ["holds", "fails", "is_zero", "run", "sp", "ProofFailure"]


class ProofFailure(AssertionError):
    pass


def _zero(expr):
    """True iff ``expr`` (scalar or Matrix) simplifies to exactly zero."""
    if isinstance(expr, sp.MatrixBase):
        return all(_zero(e) for e in expr)
    e = sp.simplify(sp.expand(expr))
    if e == 0:
        return True
    # A second, stronger attempt for expressions with exp/log/sqrt of positive symbols.
    e = sp.simplify(sp.powsimp(sp.expand_log(sp.expand(e), force=True), force=True))
    return e == 0


def is_zero(expr):
    return _zero(expr)


def holds(name, lhs, rhs=0):
    """Assert ``simplify(lhs - rhs) == 0``."""
    diff = lhs - rhs
    if not _zero(diff):
        raise ProofFailure(f"{name}: lhs - rhs = {sp.simplify(diff)} != 0")
    print(f"    holds: {name}")


def fails(name, lhs, rhs=0, witness=None):
    """Assert that the *printed* identity ``lhs == rhs`` does NOT hold.

    ``witness`` (a dict of substitutions, possibly empty) gives a concrete point at which the
    two sides differ; the difference is evaluated there exactly (then numerically), which
    proves that the identity fails without relying on simplification.  Without a witness the
    difference must not simplify to zero.
    """
    diff = sp.Matrix(lhs - rhs) if isinstance(lhs - rhs, sp.MatrixBase) else sp.sympify(lhs - rhs)
    if witness is None:
        if _zero(diff):
            raise ProofFailure(f"{name}: printed form unexpectedly holds")
        print(f"    fails (as printed): {name}")
        return
    val = diff.subs(witness)
    entries = list(val) if isinstance(val, sp.MatrixBase) else [val]
    nums = [complex(sp.N(v, 30)) for v in entries]
    if max(abs(z) for z in nums) < 1e-20:
        raise ProofFailure(f"{name}: printed form agrees at the witness point {witness}")
    shown = [round(z.real, 6) for z in nums]
    print(f"    fails (as printed; lhs - rhs at witness = {shown if len(shown) > 1 else shown[0]}): {name}")


def run():
    """Run every ``step_*`` function of the caller's module; exit non-zero on failure."""
    caller = inspect.stack()[1].frame.f_globals
    steps = [(n, f) for n, f in caller.items() if n.startswith("step_") and callable(f)]
    steps.sort(key=lambda nf: inspect.getsourcelines(nf[1])[1])
    bad = 0
    print(f"{caller.get('__file__', '?')}: SymPy {sp.__version__}")
    for name, fn in steps:
        doc = (fn.__doc__ or "").strip().splitlines()
        print(f"[ RUN  ] {name}: {doc[0] if doc else ''}")
        try:
            fn()
            print(f"[  OK  ] {name}")
        except Exception:  # noqa: BLE001 - report every failure, keep going
            bad += 1
            traceback.print_exc()
            print(f"[ FAIL ] {name}")
    print(f"{len(steps) - bad}/{len(steps)} steps passed")
    sys.exit(1 if bad else 0)
