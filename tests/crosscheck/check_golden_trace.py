"""Golden bytes of `update --trace` (cross-check 4).

The trace of one optimisation iteration -- every sample's noise, costs S and S~, weight and
perturbation, and the new controls, printed with 17 significant digits -- must be byte for byte
the file in tests/crosscheck/golden/, for both implementations (--implementation reference and
optimized) and for every instruction set of the optimized kernels that this CPU has
(MPPI_JUMP_ISA=sse2, avx2, avx512). The numbers are fixed by the stream definition, SLEEF's
deterministic functions and the operation order, not by the machine: a machine, compiler or
library version whose numbers differ fails here, loudly, with the first differing line.

Two cases: the cart pole (new controller, c = 2, frequent jumps, non-zero nominal controls
from a CSV) and the quadrotor (old controller, sg law, full Sigma_D from --config).

Usage: check_golden_trace.py PROGRAM [--regenerate]   (regenerate only after a deliberate
change of the numbers, and say why in the commit).
"""
import json
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
GOLDEN = os.path.join(HERE, "golden")

CASES = {
    "update_trace_cartpole.json": {
        "args": ["--system", "cartpole", "--controller", "new", "--law", "is", "--samples", "13",
                 "--horizon", "9", "--exploration", "2", "--nu", "6", "--sigma-j", "1.5",
                 "--seed", "20261214", "--iteration", "3", "--initial-state", "0.1,-0.2,2.9,0.3"],
        "controls": "u0\n0.5\n-1\n2\n0\n0.25\n-3\n1\n1\n-0.5\n",
    },
    "update_trace_quadrotor.json": {
        "args": ["--system", "quadrotor", "--controller", "old", "--law", "sg", "--alpha", "0.7",
                 "--samples", "11", "--horizon", "6", "--seed", "5", "--iteration", "2"],
        "config": {"sigma_d": [[0.05, 0.01, 0.0, 0.0], [0.01, 0.04, 0.0, 0.0],
                               [0.0, 0.0, 0.03, 0.005], [0.0, 0.0, 0.005, 0.2]],
                   "sigma_j": [4.0, 5.0, 6.0, 7.0], "nu": 3.0},
    },
}


def run_case(program, name, case, workdir, implementation, isa):
    args = [program, "update"] + case["args"] + ["--implementation", implementation]
    if "controls" in case:
        path = os.path.join(workdir, "controls.csv")
        with open(path, "w") as f:
            f.write(case["controls"])
        args += ["--controls", path]
    if "config" in case:
        path = os.path.join(workdir, "config.json")
        with open(path, "w") as f:
            json.dump(case["config"], f)
        args += ["--config", path]
    trace = os.path.join(workdir, "trace.json")
    args += ["--trace", trace]
    env = dict(os.environ)
    if isa:
        env["MPPI_JUMP_ISA"] = isa
    result = subprocess.run(args, capture_output=True, text=True, env=env)
    if result.returncode != 0:
        return None, result.stderr.strip()
    with open(trace, "rb") as f:
        return without_provenance(f.read()), None


def without_provenance(data):
    """The trace without its "provenance" member (version, commit, CPU, threads: they name the
    run, not the numbers). It must be there, once, as a flat object."""
    start = data.find(b'"provenance":{')
    end = data.find(b"}", start) if start >= 0 else -1
    if start < 0 or end < 0 or data.count(b'"provenance":') != 1 or b"{" in data[start + 14:end]:
        raise SystemExit("FAIL: the trace has no single flat \"provenance\" object")
    json.loads(data[start + 13:end + 1])  # well-formed
    tail = data[end + 1:]
    if tail.startswith(b","):
        tail = tail[1:]
    elif data[start - 1:start] == b",":
        start -= 1
    return data[:start] + tail


def first_difference(a, b):
    la, lb = a.decode().split(","), b.decode().split(",")
    for i, (x, y) in enumerate(zip(la, lb)):
        if x != y:
            return "field %d: %r vs golden %r" % (i, x, y)
    return "lengths %d vs golden %d" % (len(a), len(b))


def main():
    program = sys.argv[1]
    regenerate = "--regenerate" in sys.argv[2:]
    failures = 0
    with tempfile.TemporaryDirectory() as workdir:
        for name, case in CASES.items():
            golden_path = os.path.join(GOLDEN, name)
            if regenerate:  # from the reference; the comparison below then checks the rest
                data, error = run_case(program, name, case, workdir, "reference", None)
                if error:
                    print("FAIL %s: %s" % (name, error))
                    return 1
                with open(golden_path, "wb") as f:
                    f.write(data)
                print("wrote %s (%d bytes)" % (golden_path, len(data)))
                continue
            with open(golden_path, "rb") as f:
                golden = f.read()
            ran = 0
            for implementation, isa in [("reference", None), ("optimized", None), ("optimized", "sse2"),
                                        ("optimized", "avx2"), ("optimized", "avx512")]:
                label = "%s, %s%s" % (name, implementation, ", " + isa if isa else "")
                data, error = run_case(program, name, case, workdir, implementation, isa)
                if error:
                    if isa and "MPPI_JUMP_ISA" in error:
                        print("SKIP %s: this CPU has no %s" % (label, isa))
                        continue
                    print("FAIL %s: %s" % (label, error))
                    failures += 1
                    continue
                ran += 1
                if data == golden:
                    print("PASS %s (%d bytes)" % (label, len(data)))
                else:
                    print("FAIL %s: %s" % (label, first_difference(data, golden)))
                    failures += 1
            if ran < 3:
                print("FAIL %s: fewer than three runs compared" % name)
                failures += 1
        # The comparison can fail: a trace of another seed is not the golden one.
        data, _ = run_case(program, "planted", dict(CASES["update_trace_cartpole.json"],
                                                    args=CASES["update_trace_cartpole.json"]["args"] + ["--seed", "7"]),
                           workdir, "optimized", None)
        with open(os.path.join(GOLDEN, "update_trace_cartpole.json"), "rb") as f:
            if data == f.read():
                print("FAIL planted: a trace of another seed matched the golden file")
                failures += 1
            else:
                print("PASS planted: another seed's trace differs from the golden file")
    print("golden traces: %s" % ("FAIL" if failures else "PASS"))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
