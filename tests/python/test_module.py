"""The Python module mppi_jump against the program, bit for bit (issue 11).

Every comparison is exact (numpy.array_equal on float64, == on floats): the module and the
program read the same settings with the same code and call the same functions, and JSON and
the program's CSV (17 significant digits) carry doubles exactly. MPPI_JUMP_BIN names the
program; PYTHONPATH holds the module (ctest sets both).
"""
import csv
import json
import os
import subprocess
import sys

import numpy as np
import pytest

import mppi_jump as mj

BIN = os.environ["MPPI_JUMP_BIN"]

# Non-default settings, so that the settings layer is exercised too.
CARTPOLE = {"system": "cartpole", "samples": 24, "horizon": 7, "steps": 12, "nu": 3.0,
            "sigma_j": 2.5, "exploration": 1.7, "lambda": 0.9, "seed": 12345, "iterations": 2}
QUADROTOR = {"system": "quadrotor", "samples": 10, "horizon": 5, "steps": 4, "nu": 2.0,
             "sigma_j": [5.0, 4.0, 3.0, 2.0], "seed": 77}


def program(tmp_path, settings, *args):
    config = tmp_path / "config.json"
    config.write_text(json.dumps(settings))
    result = subprocess.run([BIN, args[0], "--config", str(config), *args[1:]],
                            capture_output=True, text=True, timeout=120)
    return result


def trace_arrays(trace):
    samples = trace["samples"]
    return {
        "weights": np.array([s["weight"] for s in samples]),
        "state_cost": np.array([s["state_cost"] for s in samples]),
        "importance_cost": np.array([s["importance_cost"] for s in samples]),
        "jumps": np.array([s["jumps"] for s in samples]),
        "noise": np.array([s["noise"] for s in samples]),
        "marks": np.array([s["marks"] for s in samples]),
        "perturbation": np.array([s["perturbation"] for s in samples]),
    }


def assert_exact(name, ours, theirs):
    ours, theirs = np.asarray(ours), np.asarray(theirs)
    assert ours.shape == theirs.shape, f"{name}: shape {ours.shape} vs the program's {theirs.shape}"
    assert np.array_equal(ours, theirs), f"{name}: differs from the program's (max |diff| " \
        f"{np.max(np.abs(ours.astype(float) - theirs.astype(float)))})"


@pytest.mark.parametrize("implementation", ["reference", "optimized", "lockstep"])
@pytest.mark.parametrize("law", ["is", "sg"])
@pytest.mark.parametrize("controller", ["new", "old"])
@pytest.mark.parametrize("base", [CARTPOLE, QUADROTOR], ids=["cartpole", "quadrotor"])
def test_update_trace_is_the_programs(tmp_path, base, controller, law, implementation):
    settings = base | {"controller": controller, "law": law, "alpha": 0.6, "alpha_decay": 0.7}
    system = mj.CartPole() if base["system"] == "cartpole" else mj.Quadrotor()
    controls = np.linspace(-0.5, 0.5, base["horizon"] * system.control_dim()).reshape(
        base["horizon"], system.control_dim())
    controls_csv = tmp_path / "controls.csv"
    with open(controls_csv, "w") as f:
        f.write(",".join(f"u{i}" for i in range(controls.shape[1])) + "\n")
        for row in controls:
            f.write(",".join(repr(float(v)) for v in row) + "\n")
    r = program(tmp_path, settings, "update", "--iteration", "3", "--controls", str(controls_csv),
                "--trace", str(tmp_path / "t.json"), "--implementation", implementation)
    assert r.returncode == 0, r.stderr
    trace = json.loads((tmp_path / "t.json").read_text())
    ours = mj.update(settings, controls=controls, iteration=3, implementation=implementation)
    for key, value in trace_arrays(trace).items():
        assert_exact(key, ours[key], value)
    for key in ("controls_before", "controls_after", "initial_state"):
        assert_exact(key, ours[key], trace[key])
    for key, value in trace["diagnostics"].items():
        assert ours["diagnostics"][key] == value, key
    assert ours["settings"] == trace["settings"]


def read_csv(path):
    with open(path) as f:
        rows = list(csv.DictReader(line for line in f if not line.startswith("#")))
    return rows


@pytest.mark.parametrize("implementation", ["reference", "optimized"])
@pytest.mark.parametrize("base", [CARTPOLE, QUADROTOR], ids=["cartpole", "quadrotor"])
def test_run_is_the_programs(tmp_path, base, implementation):
    settings = base | {"controller": "new"}
    r = program(tmp_path, settings, "run", "--json", "--trajectory", str(tmp_path / "traj.csv"),
                "--implementation", implementation)
    assert r.returncode == 0, r.stderr
    summary = json.loads(r.stdout)
    ours = mj.run(settings, implementation=implementation)
    assert ours["running_cost"] == summary["running_cost"]
    assert ours["success"] == summary["success"] and ours["outcome"] == summary["outcome"]
    assert ours["min_effective_sample_size"] == summary["min_effective_sample_size"]
    assert ours["median_effective_sample_size"] == summary["median_effective_sample_size"]
    assert ours["true_jump_count"] == summary["true_jumps"]
    assert_exact("final_state", ours["states"][-1], summary["final_state"])
    rows = read_csv(tmp_path / "traj.csv")
    system = mj.CartPole() if base["system"] == "cartpole" else mj.Quadrotor()
    n = system.state_dim()
    states = np.array([[float(v) for v in list(row.values())[1:1 + n]] for row in rows])
    assert_exact("states", ours["states"], states)


# The matched regime's settings (preregistration §1) read by the module as by the program: w_x
# reaches the cart pole's cost (another episode than today's w_x = 1), Σ_J read as a standard
# deviation is Σ_J = σ² (the episode of σ² as a covariance), and the quadrotor refuses w_x with
# the program's message.
def test_matched_regime_settings_are_the_programs(tmp_path):
    settings = CARTPOLE | {"controller": "new", "cart_position_weight": 10.0, "sigma_j": 1.5,
                           "sigma_j_reading": "standard_deviation", "jump_scaling": "dt",
                           "initial_state": [0.8, 0.0, 3.0, 0.0]}
    r = program(tmp_path, settings, "run", "--json")
    assert r.returncode == 0, r.stderr
    summary = json.loads(r.stdout)
    ours = mj.run(settings)
    assert ours["running_cost"] == summary["running_cost"]
    assert_exact("final_state", ours["states"][-1], summary["final_state"])
    assert ours["settings"]["cart_position_weight"] == 10.0
    assert ours["settings"]["sigma_j_reading"] == "standard_deviation"
    today = mj.run({k: v for k, v in settings.items() if k != "cart_position_weight"})
    assert today["running_cost"] != ours["running_cost"]
    assert "cart_position_weight" not in today["settings"]  # omitted at its default
    as_covariance = mj.run(settings | {"sigma_j": 2.25, "sigma_j_reading": "covariance"})
    assert_exact("states", as_covariance["states"], ours["states"])
    bad = QUADROTOR | {"cart_position_weight": 10.0}
    r = program(tmp_path, bad, "run")
    assert r.returncode == 2
    with pytest.raises(ValueError) as e:
        mj.run(bad)
    assert "invalid cart_position_weight" in str(e.value) and str(e.value) in r.stderr


def test_run_of_a_later_trial_is_the_programs_compare_trial(tmp_path):
    settings = CARTPOLE | {"controller": "old"}
    r = program(tmp_path, settings, "compare", "--trials", "2", "--json")
    assert r.returncode == 0, r.stderr
    theirs = json.loads(r.stdout)
    ours = mj.compare(settings, trials=2)
    for key in ("trials", "only_new_succeeded", "only_old_succeeded", "mcnemar_exact_p", "new", "old"):
        assert ours[key] == theirs[key], key
    assert ours["settings"] == theirs["settings"]
    for a, b in zip(ours["episodes"], theirs["episodes"]):
        assert (a["trial"], a["settings"]["controller"]) == (b["trial"], b["controller"])
        assert a["running_cost"] == b["running_cost"]


@pytest.mark.parametrize("stream", ["sampling", "true"])
def test_sample_is_the_programs(tmp_path, stream):
    settings = CARTPOLE | {"controller": "new"}
    r = program(tmp_path, settings, "sample", "--iteration", "5", "--stream", stream,
                "--output", str(tmp_path / "s.csv"))
    assert r.returncode == 0, r.stderr
    rows = read_csv(tmp_path / "s.csv")
    ours = mj.sample(settings, iteration=5, stream=stream)
    M, N = ours["jump"].shape
    assert len(rows) == M * N
    eps = np.array([float(row["eps0"]) for row in rows]).reshape(M, N, 1)
    jump = np.array([int(row["jump"]) for row in rows]).reshape(M, N)
    mark = np.array([float(row["mark0"]) for row in rows]).reshape(M, N, 1)
    assert_exact("eps", ours["eps"], eps)
    assert_exact("jump", ours["jump"], jump)
    assert_exact("mark", ours["mark"], mark)
    assert ours["jump"].any(), "ν·Δt = 0.06 over the draws: some step must jump"


@pytest.mark.parametrize("bad, field", [
    ({"samples": 0}, "samples"),
    ({"nu": 60.0}, "nu"),
    ({"sigma_d": [1.0, 2.0]}, "sigma_d"),
    ({"law": "xx"}, "law"),
    ({"unknown_key": 1}, "unknown_key"),
    ({"seed": -1}, "seed"),
    ({"samples": "many"}, "samples"),
    ({"samples": 2.5}, "samples"),
    ({"horizon": 1e10}, "horizon"),
])
def test_errors_carry_the_programs_message(tmp_path, bad, field):
    settings = CARTPOLE | bad
    r = program(tmp_path, settings, "run")
    assert r.returncode == 2
    message = r.stderr.strip().splitlines()[0].removeprefix("mppi-jump: error: ")
    with pytest.raises(mj.InvalidSetting) as error:
        mj.run(settings)
    assert str(error.value) == message
    assert field in message
    assert isinstance(error.value, ValueError)


@pytest.mark.parametrize("key, value", [("dt", float("nan")), ("lambda", float("inf")),
                                        ("sigma_j", [1.0, float("-inf")])])
def test_non_finite_settings_are_refused_naming_the_field(key, value):
    # JSON cannot carry them, so the program's file path cannot meet them; its flags refuse them.
    with pytest.raises(mj.InvalidSetting, match=rf"^invalid {key}: must be a finite number"):
        mj.run(CARTPOLE | {key: value})


def test_implementation_and_stream_are_checked():
    with pytest.raises(mj.InvalidSetting, match="implementation"):
        mj.run(CARTPOLE, implementation="fast")
    with pytest.raises(mj.InvalidSetting, match="stream"):
        mj.sample(CARTPOLE, stream="world")
    with pytest.raises(mj.InvalidSetting, match="controls"):
        mj.update(CARTPOLE, controls=np.zeros((3, 1)))


class PythonLinear(mj.System):
    """dx = A x dt + G (u dt + dw + dP) with A = [[0, 1], [0, -0.5]]: the twin of
    mj.LinearSystem below, written so that every operation is the one Eigen does."""

    def __init__(self):
        super().__init__()

    def name(self): return "python linear"
    def state_dim(self): return 2
    def control_dim(self): return 1
    def diffusion_dim(self): return 1
    def jump_dim(self): return 1
    def drift(self, x): return np.array([0.0 * x[0] + 1.0 * x[1], 0.0 * x[0] + -0.5 * x[1]])
    def control_matrix(self, x): return np.array([[0.0], [1.0]])
    def diffusion_matrix(self, x): return np.array([[0.0], [1.0]])
    def jump_matrix(self, x): return np.array([[0.0], [1.0]])
    def state_cost(self, x): return 0.5 * (x[0] * (4.0 * x[0] + 0.0 * x[1]) + x[1] * (0.0 * x[0] + 1.0 * x[1]))
    def terminal_cost(self, x): return 0.5 * (x[0] * (40.0 * x[0] + 0.0 * x[1]) + x[1] * (0.0 * x[0] + 10.0 * x[1]))
    def noise_channels_constant(self): return True
    def default_initial_state(self): return np.array([1.0, 0.0])
    def evaluate_task(self, states, dt): return (abs(states[-1, 0]) < 0.5, f"final x {states[-1, 0]:.3f}")


LINEAR = {"samples": 16, "horizon": 6, "steps": 8, "dt": 0.05, "sigma_d": 0.5, "nu": 1.0,
          "sigma_j": 1.0, "lambda": 1.0, "seed": 3}


def linear_twin():
    return mj.LinearSystem(A=np.array([[0.0, 1.0], [0.0, -0.5]]), G=np.array([[0.0], [1.0]]),
                           B=np.array([[0.0], [1.0]]), H=np.array([[0.0], [1.0]]),
                           Q=np.diag([4.0, 1.0]), Q_final=np.diag([40.0, 10.0]), x0=np.array([1.0, 0.0]))


def test_a_python_system_runs_both_laws_and_both_implementations():
    python_system = PythonLinear()
    for law in ("is", "sg"):
        for implementation in ("reference", "optimized"):
            e = mj.run(LINEAR | {"law": law}, system=python_system, implementation=implementation)
            assert e["states"].shape == (9, 2) and np.isfinite(e["states"]).all()
            assert e["outcome"].startswith("final x ")
        ref = mj.run(LINEAR | {"law": law}, system=python_system, implementation="reference")
        opt = mj.run(LINEAR | {"law": law}, system=python_system, implementation="optimized")
        assert_exact("reference vs optimized states", opt["states"], ref["states"])
        # Its C++ twin: the same numbers bit for bit (the same operations in the same order; the
        # pseudo-inverse of the unit column B = G is exact).
        twin = mj.run(LINEAR | {"law": law}, system=linear_twin(), implementation="reference")
        assert_exact("Python system vs its C++ twin", ref["states"], twin["states"])
        assert ref["running_cost"] == twin["running_cost"] and ref["success"] == twin["success"]


def test_a_python_system_with_a_wrong_shape_is_an_error_naming_the_method():
    class Wrong(PythonLinear):
        def drift(self, x): return np.array([1.0, 2.0, 3.0])

    with pytest.raises(mj.InvalidSetting, match=r"drift\(\) must return 2 numbers"):
        mj.run(LINEAR, system=Wrong(), implementation="optimized")

    class Raises(PythonLinear):
        def state_cost(self, x): raise RuntimeError("cost exploded")

    with pytest.raises(RuntimeError, match="cost exploded"):
        mj.update(LINEAR, system=Raises(), implementation="optimized")


def test_provenance_names_this_build():
    p = mj.provenance()
    r = subprocess.run([BIN, "--version"], capture_output=True, text=True)
    assert r.stdout.startswith(f"mppi-jump {p['version']} (commit {p['commit']})")
    assert mj.__version__ == p["version"]


def test_programs_compare_statistics_recomputed_from_planted_outcomes(tmp_path):
    """A second oracle for what `compare` prints (issue 9; the C++ one is
    Cli.CompareStatisticsAreThoseOfItsEpisodes): a results file with 12 trials of random planted
    outcomes and costs, and every printed statistic recomputed here in plain Python — counts,
    discordant pairs, exact McNemar from math.comb, the Wilson score interval, mean costs."""
    import math
    import random
    settings = {"system": "cartpole", "samples": 4, "horizon": 5, "steps": 2}
    results = tmp_path / "results.json"
    assert program(tmp_path, settings, "compare", "--trials", "1", "--results", str(results)).returncode == 0
    file = json.loads(results.read_text())
    rng = random.Random(20261215)
    outcome = {(t, c): rng.random() < (0.75 if c == "new" else 0.4) for t in range(12) for c in ("new", "old")}
    cost = {(t, c): round(rng.uniform(0, 100), 3) for t in range(12) for c in ("new", "old")}
    file["trials"] = [{"trial": t, "controller": c, "success": outcome[t, c], "outcome": "planted",
                       "running_cost": cost[t, c], "min_effective_sample_size": 1.0,
                       "median_effective_sample_size": 1.0} for t in range(12) for c in ("old", "new")]
    results.write_text(json.dumps(file))
    run = program(tmp_path, settings, "compare", "--trials", "12", "--results", str(results), "--json")
    assert run.returncode == 0, run.stderr
    out = json.loads(run.stdout)

    def wilson(k, n, z=1.959963984540054):
        p = k / n
        centre = (p + z * z / (2 * n)) / (1 + z * z / n)
        half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
        return (0.0 if k == 0 else centre - half, 1.0 if k == n else centre + half)

    b = sum(outcome[t, "new"] and not outcome[t, "old"] for t in range(12))
    c = sum(outcome[t, "old"] and not outcome[t, "new"] for t in range(12))
    assert (out["only_new_succeeded"], out["only_old_succeeded"]) == (b, c)
    p = min(1.0, 2 * sum(math.comb(b + c, i) for i in range(min(b, c) + 1)) / 2 ** (b + c)) if b + c else 1.0
    assert out["mcnemar_exact_p"] == pytest.approx(p, rel=1e-12)
    for controller in ("new", "old"):
        k = sum(outcome[t, controller] for t in range(12))
        assert out[controller]["successes"] == k
        assert out[controller]["wilson95"] == pytest.approx(wilson(k, 12), abs=1e-12)
        assert out[controller]["mean_running_cost"] == pytest.approx(sum(cost[t, controller] for t in range(12)) / 12,
                                                                     rel=1e-12)
    assert out["new"]["successes"] != out["old"]["successes"]  # the planted table tells them apart


def test_weight_collapse_script_replays_the_recorded_trial(tmp_path):
    """scripts/weight_collapse.py (quoted in docs/reproduction/) composes a trial's settings as
    reproduce does (its replay must equal the recorded trial, or it exits non-zero), and its
    per-step rows repeat one iteration on the same samples under both noises (S, hence gap S,
    cannot depend on the importance noise)."""
    src = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    experiment = os.path.join(src, "tests", "reproduce", "tiny_table2.json")
    out = tmp_path / "results"
    subprocess.run([BIN, "reproduce", "table2", "--experiment", experiment, "--trials", "1", "--out", str(out),
                    "--no-figures"], check=True, capture_output=True)
    script = os.path.join(src, "scripts", "weight_collapse.py")
    r = subprocess.run([sys.executable, script, BIN, "--experiment", experiment, "--controller", "new", "--threshold", "0.9",
                        "--results", str(out / "table2")], check=True, capture_output=True, text=True,
                       env=dict(os.environ, PYTHONPATH=os.environ.get("PYTHONPATH", "")))
    assert "the replay equals the record of trial 0" in r.stdout
    rows = [line.split("|")[1:-1] for line in r.stdout.splitlines() if line.startswith("| ") and "noise" not in line]
    assert rows and len(rows) % 2 == 0
    for brownian, combined in zip(rows[0::2], rows[1::2]):
        assert brownian[1].strip() == "brownian" and combined[1].strip() == "combined"
        assert brownian[0] == combined[0] and brownian[3] == combined[3]  # same step, same gap in S
    # A settings composition that differs from reproduce's is caught: the other candidate's
    # replay is not the recorded trial.
    chosen = json.loads((out / "table2" / "summary.json").read_text())["chosen_candidate"]
    bad = subprocess.run([sys.executable, script, BIN, "--experiment", experiment, "--controller", "new",
                          "--candidate", str(1 - chosen), "--results", str(out / "table2")], capture_output=True, text=True)
    assert bad.returncode != 0 and "is not the trial recorded" in bad.stderr


def test_collapse_after_jump_script_reads_the_committed_records():
    """scripts/collapse_after_jump.py (quoted in docs/reproduction/, R4's old) draws each trial's
    true jumps from the program's stream and must find every record's jump count there; the
    quoted counts are what R4's committed records give. With another experiment's settings the
    streams are not the trials' and it exits non-zero."""
    src = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    script = os.path.join(src, "scripts", "collapse_after_jump.py")
    results = os.path.join(src, "docs", "reproduction", "multiverse-table2", "multiverse-table2-r4-confirmation")
    env = dict(os.environ, PYTHONPATH=os.environ.get("PYTHONPATH", ""))
    r = subprocess.run([sys.executable, script, "--experiment",
                        os.path.join(src, "experiments", "multiverse", "table2-R4-confirmation.json"),
                        "--results", results], check=True, capture_output=True, text=True, env=env)
    def table(stdout):
        return {line.split("|")[1].strip(): [int(c) for c in line.split("|")[2:-1]]
                for line in stdout.splitlines() if line.startswith("| ") and "---" not in line and "trials" not in line}
    rows = table(r.stdout)
    assert len(rows) == 9 and all(v[0] == 100 for k, v in rows.items() if k != "all")
    # As docs/reproduction/README.md quotes them (R4 confirmed): old, then old-sg and new-sg (collapsed
    # only where the world jumps before step 300), then R0's old.
    assert rows["all"] == [800, 403, 43, 0, 354, 203]
    for controller, collapsed in (("old-sg", 74), ("new-sg", 269)):
        out = subprocess.run([sys.executable, script, "--experiment",
                              os.path.join(src, "experiments", "multiverse", "table2-R4-confirmation.json"),
                              "--results", results, "--controller", controller], check=True, capture_output=True,
                             text=True, env=env).stdout
        assert table(out)["all"][1] == collapsed and table(out)["all"][3] == 0
    out = subprocess.run([sys.executable, script, "--experiment", os.path.join(src, "experiments", "table2.json"),
                          "--results", os.path.join(src, "docs", "reproduction", "table2")], check=True,
                         capture_output=True, text=True, env=env).stdout
    assert table(out)["all"][1:4] == [2, 351, 0]
    bad = subprocess.run([sys.executable, script, "--experiment", os.path.join(src, "experiments", "table2.json"),
                          "--results", results], capture_output=True, text=True, env=env)
    assert bad.returncode != 0 and "not the trial's" in bad.stderr


# --- mppi_jump.Controller (issue 20): a loop of the user's own -------------------------------

@pytest.mark.parametrize("implementation", ["reference", "optimized", "lockstep"])
@pytest.mark.parametrize("controller,law", [("new", "is"), ("old", "is"), ("new", "sg"), ("old", "sg")])
def test_controller_fed_the_true_states_commands_runs_controls(implementation, controller, law):
    settings = CARTPOLE | {"controller": controller, "law": law}
    episode = mj.run(settings, trial=3, implementation=implementation)
    ctrl = mj.Controller(settings, trial=3, implementation=implementation)
    for t in range(len(episode["controls"])):
        u = ctrl.command(episode["states"][t])
        assert u.shape == (1,)
        assert np.array_equal(u, episode["controls"][t]), (controller, law, t)
    assert ctrl.steps == len(episode["controls"])
    assert ctrl.diagnostics["effective_sample_size"] == episode["effective_sample_sizes"][-1]


def test_controller_refuses_bad_input_with_the_engines_message_and_stays_usable():
    ctrl = mj.Controller(CARTPOLE)
    fresh = mj.Controller(CARTPOLE)
    with pytest.raises(mj.InvalidSetting, match=r"^invalid x: must be a 1-d array of the 4"):
        ctrl.command(np.zeros((2, 2)))
    with pytest.raises(mj.InvalidSetting, match=r"^invalid x: must have 4 components|^invalid x: must be a 1-d"):
        ctrl.command([0.0, 0.0, 0.0])
    with pytest.raises(mj.InvalidSetting, match=r"^invalid x: "):
        ctrl.command([0.0, 0.0, float("nan"), 0.0])
    with pytest.raises(mj.InvalidSetting, match=r"^invalid controls: must be a horizon x m array"):
        ctrl.set_controls(np.zeros((3, 1)))
    assert ctrl.steps == 0
    assert np.array_equal(ctrl.command(np.zeros(4)), fresh.command(np.zeros(4)))
    with pytest.raises(mj.InvalidSetting, match=r"^invalid samples: "):
        mj.Controller(CARTPOLE | {"samples": -5})
    with pytest.raises(mj.InvalidSetting, match=r"^invalid implementation: "):
        mj.Controller(CARTPOLE, implementation="fast")


def test_controller_reset_and_warm_start():
    ctrl = mj.Controller(CARTPOLE)
    x = np.zeros(4)
    first = ctrl.command(x)
    warm = ctrl.controls
    assert warm.shape == (CARTPOLE["horizon"], 1)
    ctrl.reset()
    assert np.array_equal(ctrl.command(x), first)
    other = mj.Controller(CARTPOLE)
    other.command(x)
    other.set_controls(warm)
    assert np.array_equal(other.command(x), ctrl.command(x))
