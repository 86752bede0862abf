#!/usr/bin/python3
"""Planted faults in the closed loop's and the program's wiring (issue 9), and which tests fail.

Each fault is a realistic one-line change to reference/src/mpc.cpp, engine/src/settings.cpp,
engine/src/operations.cpp, engine/src/files.cpp, engine/src/statistics.cpp, experiment/src/ or
optimized/src/mpc.cpp (the engine's files were app/'s config.cpp, main.cpp, output.cpp and
statistics.cpp until issue 18 moved them), of the kind a refactor or the optimized rewrite could
make. For each: apply it in a separate git worktree of HEAD, rebuild, run ctest (without the
slowest tests: kill -9 resume, the package test, and reproduce.pipeline except for faults in
experiment/; nor mutation.faults_apply, which fails whenever a fault is planted), record the
failing tests, restore. A fault no test catches, or one caught only by the Python re-derivations
(crosscheck.*, python.*, reproduce.pipeline), is a gap: docs/testing.md §5 lists the results.

  python3 tests/mutation/wiring_faults.py                   # all faults, ~30 s each on 2 cores
  python3 tests/mutation/wiring_faults.py --only mpc-no-shift cfg-true-trial-0
  python3 tests/mutation/wiring_faults.py --table out.md    # the table from the results file
  python3 tests/mutation/wiring_faults.py --check           # every fault's text occurs once (ctest)

Not part of ctest (about half an hour). Results are appended to --results (JSON lines), so an
interrupted campaign resumes where it stopped.
"""
import argparse, json, os, subprocess, sys, time

# (id, file, text, replacement, what it breaks). Each text must occur exactly once in the file.
M = [
 # reference/src/mpc.cpp: run_episode_with
 ("mpc-no-shift", "reference/src/mpc.cpp", "    U = shift_control_sequence(U, system.control_init());\n", "", "warm start not shifted"),
 ("mpc-shift-repeat-last", "reference/src/mpc.cpp", "U = shift_control_sequence(U, system.control_init());", "U = shift_control_sequence(U, U.col(U.cols() - 1));", "shift appends last column, not u_init"),
 ("mpc-key-t-plus-it", "reference/src/mpc.cpp", "static_cast<std::uint64_t>(t) * settings.iterations_per_step + it;", "static_cast<std::uint64_t>(t) + it;", "k = t + it (keys collide across steps)"),
 ("mpc-key-t", "reference/src/mpc.cpp", "static_cast<std::uint64_t>(t) * settings.iterations_per_step + it;", "static_cast<std::uint64_t>(t) * settings.iterations_per_step;", "k ignores the iteration within a step"),
 ("mpc-alpha-at-t", "reference/src/mpc.cpp", "settings.step_size.at(static_cast<long long>(k))", "settings.step_size.at(static_cast<long long>(t))", "alpha indexed by t, not k"),
 ("mpc-jumps-always", "reference/src/mpc.cpp", "sampler_settings.sample_jumps = settings.controller == Controller::jump_aware;", "sampler_settings.sample_jumps = true;", "old controller samples jumps"),
 ("mpc-jumps-never", "reference/src/mpc.cpp", "sampler_settings.sample_jumps = settings.controller == Controller::jump_aware;", "sampler_settings.sample_jumps = false;", "new controller never samples jumps"),
 ("mpc-true-trial-0", "reference/src/mpc.cpp", "draw_step_noise(world, settings.trial, 0, static_cast<std::uint64_t>(t))", "draw_step_noise(world, 0, 0, static_cast<std::uint64_t>(t))", "true noise ignores the trial"),
 ("mpc-true-step-key", "reference/src/mpc.cpp", "draw_step_noise(world, settings.trial, 0, static_cast<std::uint64_t>(t))", "draw_step_noise(world, settings.trial, static_cast<std::uint64_t>(t), 0)", "true noise key fields swapped"),
 ("mpc-no-terminal", "reference/src/mpc.cpp", "  if (x.allFinite()) e.running_cost += system.terminal_cost(x);\n", "", "running cost without phi"),
 ("mpc-cost-half", "reference/src/mpc.cpp", "(system.state_cost(x) + 0.5 * u0.dot(R * u0)) * dt", "(system.state_cost(x) + u0.dot(R * u0)) * dt", "control cost without 1/2"),
 ("mpc-cost-no-dt", "reference/src/mpc.cpp", "(system.state_cost(x) + 0.5 * u0.dot(R * u0)) * dt", "(system.state_cost(x) + 0.5 * u0.dot(R * u0))", "running cost without dt"),
 ("mpc-execute-u1", "reference/src/mpc.cpp", "const Vector u0 = U.col(0);", "const Vector u0 = U.col(U.cols() > 1 ? 1 : 0);", "executes u_1"),
 ("mpc-ckpt-before-shift", "reference/src/mpc.cpp",
  "    U = shift_control_sequence(U, system.control_init());\n    if (progress) progress(t + 1, T, x);\n    if (checkpoint) checkpoint(EpisodeCheckpoint{t + 1, U, e});\n",
  "    if (checkpoint) checkpoint(EpisodeCheckpoint{t + 1, U, e});\n    U = shift_control_sequence(U, system.control_init());\n    if (progress) progress(t + 1, T, x);\n", "checkpoint saves the unshifted U"),
 ("mpc-ess-min-not-updated", "reference/src/mpc.cpp", "std::min(e.min_effective_sample_size, r.weights.diagnostics.effective_sample_size)", "e.min_effective_sample_size", "min ESS never updated"),
 ("mpc-nonfinite-not-counted", "reference/src/mpc.cpp", "e.nonfinite_samples += r.weights.diagnostics.nonfinite_costs;", "", "non-finite samples not counted"),
 ("mpc-jump-scaling-fixed", "reference/src/mpc.cpp", "euler_maruyama_jump_step(system, x, u, step.noise, dt, settings.jump_scaling)", "euler_maruyama_jump_step(system, x, u, step.noise, dt, JumpScaling::algorithm1)", "true system ignores jump_scaling"),
 ("mpc-R-lambda-1", "reference/src/mpc.cpp", "      sampler_settings.lambda);\n\n  int executed", "      1.0);\n\n  int executed", "running cost's R with lambda 1"),
 # engine/src/settings.cpp: make_mpc_settings
 ("cfg-true-sigma-c", "engine/src/settings.cpp", "s.true_noise.sigma_d = s.sampler.sigma_d;", "s.true_noise.sigma_d = c.exploration * s.sampler.sigma_d;", "true Sigma_D scaled by c"),
 ("cfg-true-sigmaj-from-d", "engine/src/settings.cpp", "s.true_noise.sigma_j = jump_covariance(c, system.jump_dim());", "s.true_noise.sigma_j = s.sampler.sigma_d.topLeftCorner(system.jump_dim(), system.jump_dim());", "true Sigma_J copied from Sigma_D"),
 ("cfg-true-nu-controller", "engine/src/settings.cpp", "s.true_noise.jump_rate = c.nu;", "s.true_noise.jump_rate = s.controller == Controller::jump_aware ? c.nu : 0.0;", "old controller's world never jumps"),
 ("cfg-true-trial-0", "engine/src/settings.cpp", "s.true_noise.trial = trial;", "s.true_noise.trial = 0;", "all trials share the disturbances"),
 ("cfg-true-seed-trial", "engine/src/settings.cpp", "s.true_noise.seed = c.seed;", "s.true_noise.seed = s.sampler.seed;", "true seed = sampler seed"),
 ("cfg-sampler-seed-plus", "engine/src/settings.cpp", "s.sampler.seed = trial_sampler_seed(c.seed, trial);", "s.sampler.seed = c.seed + trial;", "sampler seed = seed + trial"),
 ("cfg-splitmix-old", "engine/src/settings.cpp", "splitmix64(splitmix64(seed) + trial)", "splitmix64(seed + trial)", "old trial seed derivation"),
 ("cfg-sampler-seed-same", "engine/src/settings.cpp", "s.sampler.seed = trial_sampler_seed(c.seed, trial);", "s.sampler.seed = c.seed;", "every trial samples the same noise"),
 ("cfg-alpha-swap", "engine/src/settings.cpp", "s.step_size = {c.alpha, c.alpha_decay, c.alpha_offset};", "s.step_size = {c.alpha, c.alpha_offset, c.alpha_decay};", "alpha decay and offset swapped"),
 ("cfg-iterations-1", "engine/src/settings.cpp", "s.iterations_per_step = c.iterations;", "s.iterations_per_step = 1;", "iterations ignored"),
 ("cfg-importance-noise-ignored", "engine/src/settings.cpp", "s.sampler.importance_noise = parse_importance_noise(c.importance_noise);", "(void)parse_importance_noise(c.importance_noise);", "importance_noise ignored"),
 ("cfg-true-scaling-fixed", "engine/src/settings.cpp", "s.true_noise.jump_scaling = scaling;", "s.true_noise.jump_scaling = JumpScaling::algorithm1;", "true jump_scaling fixed"),
 ("cfg-sampler-scaling-fixed", "engine/src/settings.cpp", "s.sampler.jump_scaling = scaling;", "s.sampler.jump_scaling = JumpScaling::algorithm1;", "sampler jump_scaling fixed"),
 ("cfg-controller-sampler-jumps", "engine/src/settings.cpp", "  s.sample_jumps = settings.controller == Controller::jump_aware;\n  return reference::make_sampler(system, s);", "  s.sample_jumps = true;\n  return reference::make_sampler(system, s);", "update's sampler always jumps"),
 ("cfg-start-state-default", "engine/src/settings.cpp", "return settings.initial_state.size() ? settings.initial_state : system.default_initial_state();", "return system.default_initial_state();", "initial_state ignored by update"),
 ("cfg-initial-state-ignored", "engine/src/settings.cpp", "  if (!c.initial_state.empty())\n    s.initial_state", "  if (false)\n    s.initial_state", "initial_state never set"),
 ("cfg-nu-sampler-0", "engine/src/settings.cpp", "s.sampler.jump_rate = c.nu;", "s.sampler.jump_rate = 0.5 * c.nu;", "sampler jump rate halved"),
 # engine/src/operations.cpp (compare, update, simulate: the program's main.cpp until issue 18)
 ("main-compare-trial-0", "engine/src/operations.cpp", "const MpcSettings settings = make_mpc_settings(c, system, static_cast<std::uint64_t>(trial));", "const MpcSettings settings = make_mpc_settings(c, system);", "compare: every trial is trial 0"),
 ("main-compare-wilson-old", "engine/src/operations.cpp", "out.wilson_old = wilson_interval(out.success_old, trials);", "out.wilson_old = wilson_interval(out.success_new, trials);", "compare: old's interval from new's count"),
 ("main-update-alpha-0", "engine/src/operations.cpp", "settings.step_size.at(static_cast<long long>(iteration)),", "settings.step_size.at(0),", "update: alpha at 0"),
 ("cfg-noise-stream-true-is-sampler", "engine/src/settings.cpp", "return {reference::true_noise_source(system, settings.true_noise, c.dt), 1, c.steps, true};", "return {controller_sampler(settings, system).noise, 1, c.steps, true};", "sample --stream true draws the controller's noise"),
 ("main-simulate-trial-key", "engine/src/operations.cpp", "reference::true_system_step(system, source, world, x, controls.col(t), t, c.dt);", "reference::true_system_step(system, source, world, x, controls.col(t), 0, c.dt);", "simulate: every step draws step 0's noise"),
 # engine/src/statistics.cpp and files.cpp
 ("stat-mcnemar-one-sided", "engine/src/statistics.cpp", "std::min(1.0, 2.0 * boost::math::cdf(binomial, std::min(b, c)))", "boost::math::cdf(binomial, std::min(b, c))", "McNemar one-sided"),
 ("stat-wilson-z", "engine/src/statistics.cpp", "z = 1.959963984540054", "z = 1.6448536269514722", "Wilson 90 %"),
 ("out-paired-only-old-all", "engine/src/files.cpp", "s.only_old += so && !sn;", "s.only_old += so;", "compare: old's discordant count counts all its successes"),
 ("out-paired-cost-old-from-new", "engine/src/files.cpp", "s.mean_cost_old += (*o)[\"running_cost\"]", "s.mean_cost_old += (*n)[\"running_cost\"]", "compare: old's mean cost from new's records"),
 ("rep-pair-self", "experiment/src/analysis.cpp", "const bool b = done.at(job_key(false, r, other, t))", "const bool b = done.at(job_key(false, r, other, (t + 1) % e.trials))", "reproduce: pairs trial t with the other's t+1"),
 ("rep-trial-0", "experiment/src/trial.cpp", "make_mpc_settings(c, *system, static_cast<std::uint64_t>(trial));", "make_mpc_settings(c, *system, 0);", "reproduce: every trial is trial 0"),
 # optimized/src/mpc.cpp
 ("opt-episode-alpha-1", "optimized/src/mpc.cpp", "return optimizer->iterate(law, step_size, x, controls, k);", "return optimizer->iterate(law, 1.0, x, controls, k);", "optimized episode ignores alpha"),
 ("opt-episode-k-0", "optimized/src/mpc.cpp", "return optimizer->iterate(law, step_size, x, controls, k);", "return optimizer->iterate(law, step_size, x, controls, 0);", "optimized episode: k = 0 always"),
 ("opt-episode-law-is", "optimized/src/mpc.cpp", "return optimizer->iterate(law, step_size, x, controls, k);", "return optimizer->iterate(UpdateLaw::importance_sampling, step_size, x, controls, k);", "optimized episode: always IS"),
]
M = [m for m in M if m[2] is not None]

SLOW = 'KilledRuns|package.install'
# mutation.faults_apply runs --check on the planted tree, whose fault text is gone: it fails for
# every fault and says nothing about the wiring, so the campaign neither runs nor counts it.
NOT_A_CATCH = 'mutation.faults_apply'


def python_test(name):
    """The ctest tests that re-derive in Python or drive scripts (not GoogleTest's Suite.Name)."""
    return name.split('.')[0] in ('crosscheck', 'python', 'reproduce', 'proof', 'package')


def run(cmd, cwd):
    return subprocess.run(cmd, cwd=cwd, capture_output=True, text=True)


def prepare(repo, worktree, build):
    if not os.path.isdir(worktree):
        r = run(['git', 'worktree', 'add', '--detach', worktree, 'HEAD'], repo)
        if r.returncode: sys.exit(r.stderr)
    if not os.path.isfile(os.path.join(worktree, build, 'CMakeCache.txt')):
        r = run(['cmake', '-S', '.', '-B', build, '-DCMAKE_BUILD_TYPE=Release', '-DMPPI_JUMP_BENCHMARKS=OFF',
                 '-DMPPI_JUMP_PROOFS=OFF'], worktree)
        if r.returncode: sys.exit(r.stdout + r.stderr)
    r = run(['cmake', '--build', build, '-j2'], worktree)
    if r.returncode: sys.exit('the unplanted tree does not build:\n' + r.stdout[-3000:] + r.stderr[-3000:])


def plant(worktree, build, fault):
    mid, path, old, new, what = fault
    f = os.path.join(worktree, path)
    text = open(f).read()
    if text.count(old) != 1:
        return {'id': mid, 'what': what, 'error': f'the text occurs {text.count(old)} times in {path}'}
    open(f, 'w').write(text.replace(old, new))
    t0 = time.time()
    try:
        b = run(['cmake', '--build', build, '-j2'], worktree)
        if b.returncode:
            return {'id': mid, 'what': what, 'error': 'does not build', 'log': (b.stdout + b.stderr)[-1500:]}
        exclude = SLOW + '|' + NOT_A_CATCH + ('' if path.startswith('experiment/') else '|reproduce.pipeline')
        r = run(['ctest', '--test-dir', build, '-j2', '-E', exclude, '--timeout', '900'], worktree)
        failed = [l.split(' - ', 1)[1].split(' (')[0].split('  #')[0].strip() for l in r.stdout.splitlines()
                  if ' - ' in l and any(k in l for k in ('(Failed)', '(Timeout)', 'SEGFAULT', '(Subprocess', 'Exception'))]
        return {'id': mid, 'what': what, 'file': path, 'failed': failed, 'seconds': round(time.time() - t0)}
    finally:
        open(f, 'w').write(text)


def grouped(tests):
    """A parametrised test's instances in one name: Suite.Test/{reference,optimized,lockstep}."""
    heads = {}
    for t in tests:
        head, _, tail = t.rpartition('/') if '.' in t.rpartition('/')[0] else ('', '', t)
        heads.setdefault(head, []).append(tail)
    out = []
    for head, tails in heads.items():
        if not head: out += tails
        else: out.append(f'{head}/{tails[0]}' if len(tails) == 1 else f"{head}/{{{','.join(tails)}}}")
    return out


def table(results):
    lines = ['| fault | what it breaks | C++ tests that fail | Python / script tests that fail |', '|---|---|---|---|']
    for r in results:
        if 'error' in r:
            lines.append(f"| `{r['id']}` | {r['what']} | ({r['error']}) | |")
            continue
        failed = [t for t in r['failed'] if t != NOT_A_CATCH]
        cpp = [t for t in failed if not python_test(t)]
        py = [t for t in failed if python_test(t)]
        short = lambda ts: ', '.join(f'`{t}`' for t in grouped(ts)) if ts else '**none**'
        lines.append(f"| `{r['id']}` | {r['what']} | {short(cpp)} | {short(py)} |")
    return '\n'.join(lines) + '\n'


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    repo = os.path.dirname(os.path.dirname(here))
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument('--worktree', default=os.path.join(os.path.dirname(repo), 'mppi-jump-faults'))
    p.add_argument('--build', default='build')
    p.add_argument('--results', default='wiring-faults.jsonl')
    p.add_argument('--only', nargs='*', default=[])
    p.add_argument('--table', help='write the markdown table of the results file here and stop')
    p.add_argument('--check', action='store_true',
                   help='only check that every fault can be planted (its text occurs once in its file)')
    a = p.parse_args()
    if a.check:  # code that moves must take its faults along (ctest mutation.faults_apply)
        bad = []
        for mid, path, old, _, _ in M:
            f = os.path.join(repo, path)
            n = open(f).read().count(old) if os.path.isfile(f) else -1
            if n != 1:
                bad.append(f'{mid}: {path} ' + ('does not exist' if n < 0 else f'holds its text {n} times'))
        print('\n'.join(bad) if bad else f'all {len(M)} faults can be planted')
        sys.exit(1 if bad else 0)
    known = {f[0] for f in M}
    for mid in a.only:
        if mid not in known: sys.exit(f'--only: no fault named {mid!r}')
    if a.table:
        results = [json.loads(l) for l in open(a.results)]
        latest = {r['id']: r for r in results}  # a rerun of a fault replaces its earlier record
        open(a.table, 'w').write(table([latest[f[0]] for f in M if f[0] in latest]))
        return
    done = set()
    if os.path.exists(a.results) and not a.only:
        done = {json.loads(l)['id'] for l in open(a.results)}
    prepare(repo, a.worktree, a.build)
    todo = [f for f in M if (f[0] in a.only if a.only else f[0] not in done)]
    for i, fault in enumerate(todo, 1):
        rec = plant(a.worktree, a.build, fault)
        with open(a.results, 'a') as out: out.write(json.dumps(rec) + '\n')
        caught = len(rec.get('failed', []))
        print(f"[{i}/{len(todo)}] {rec['id']}: {rec.get('error') or str(caught) + ' test(s) fail'}", file=sys.stderr, flush=True)
    run(['cmake', '--build', a.build, '-j2'], a.worktree)  # leave the worktree built unplanted


if __name__ == '__main__':
    main()
