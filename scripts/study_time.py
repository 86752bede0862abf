#!/usr/bin/env python3
"""The whole study's time, measured: every results folder under docs/reproduction/ (a folder with
manifest.json and timing.jsonl), its episodes and their summed wall time from timing.jsonl.

Each timing record is one episode as it ran (reruns after an interruption included), with the
OpenMP threads it had. "core-seconds" is seconds × threads: what the episode cost a machine, an
upper bound where two threads ran at less than twice the speed. The projection to 2 cores is
core-seconds / 2 (two one-thread processes, e.g. `parallel -j2` over shards or experiments).

Writes docs/reproduction/study_time.md; `--check` exits 1 if the committed file is not what the
records give (ctest reproduce.study_time).
Usage: study_time.py [--check] [ROOT]
"""
import json
import os
import statistics
import sys

SLOW = 10  # an episode longer than SLOW times its cell's median episode is counted as slow


def folders(root):
    for d, _, files in sorted(os.walk(root)):
        if 'manifest.json' in files and 'timing.jsonl' in files:
            yield d


def measure(d):
    manifest = json.load(open(os.path.join(d, 'manifest.json')))
    system = manifest['experiment']['system']
    seconds = core_seconds = 0.0
    episodes = {'calibration': 0, 'table': 0}
    keys = set()
    durations = []  # (cell, seconds, threads); a cell is a key without its trial: row and controller
    for line in open(os.path.join(d, 'timing.jsonl')):
        if not line.strip():
            continue
        r = json.loads(line)
        seconds += r['seconds']
        durations.append((r['key'].rsplit('/', 1)[0], r['seconds'], r['threads']))
        core_seconds += r['seconds'] * r['threads']
        episodes['calibration' if r['key'].startswith('c/') else 'table'] += 1
        keys.add(r['key'])
    return system, episodes, len(keys), seconds, core_seconds, durations


def hours(s):
    return f'{s / 3600:.2f}'


def page(root):
    rows, total = [], [0, 0, 0, 0.0, 0.0]
    per_system = {}
    fresh = 0.0  # core-seconds of one run of each folder's distinct episodes
    slow_total, slow_excess = 0, 0.0  # slow episodes, and their core-seconds above the median
    for d in folders(root):
        system, ep, distinct, s, cs, durations = measure(d)
        name = os.path.relpath(d, root)
        timed = ep['calibration'] + ep['table']
        reruns = timed - distinct
        cells = {}
        for cell, x, _ in durations:
            cells.setdefault(cell, []).append(x)
        cell_median = {cell: statistics.median(xs) for cell, xs in cells.items()}
        # One entry per slow episode: its core-seconds above its cell's median.
        slow_excesses = [(x - cell_median[cell]) * threads for cell, x, threads in durations if x > SLOW * cell_median[cell]]
        excess = sum(slow_excesses)
        seconds = [x for _, x, _ in durations]
        median = statistics.median(seconds) if seconds else 0.0
        rows.append(f'| `{name}` | {system} | {ep["calibration"]} | {ep["table"]} | {reruns} | {hours(s)} | {hours(cs)} '
                    f'| {median:.2f} | {max(seconds, default=0.0):.0f} | {len(slow_excesses)} |')
        total = [total[0] + ep['calibration'], total[1] + ep['table'], total[2] + reruns, total[3] + s, total[4] + cs]
        fresh += (cs - excess) * distinct / max(timed, 1)
        slow_total += len(slow_excesses)
        slow_excess += excess
        n, c = per_system.get(system, (0, 0.0))
        per_system[system] = (n + ep['calibration'] + ep['table'], c + cs)
    out = ['# The whole study\'s time, measured', '',
           'Written by `scripts/study_time.py` from every results folder\'s `timing.jsonl` (one record per',
           'episode as it ran, reruns after an interruption included, with its OpenMP threads); ctest',
           '`reproduce.study_time` checks that this page is what the records give. Machine: the one in each',
           'folder\'s `provenance.json` (AMD EPYC, 2 cores, AVX-512 kernels). "Core-hours" multiply each',
           'episode\'s wall time by its threads: an upper bound on what it cost, since two threads ran at',
           'less than twice one\'s speed. Folders nested in another (a first calibration, a reading) are',
           'their own rows. "Reruns" are episodes timed more than once (after an interruption, or rerun',
           'to write trajectories that are not committed). An episode\'s time is its elapsed (wall) time, so',
           'an episode in progress while its process was stopped (e.g. `kill -STOP` to let a CI run finish)',
           'or beside heavy other work counts that time too: "slow" counts the episodes longer than',
           f'{SLOW} times the median episode of their cell (the same row, or calibration candidate, and',
           'controller in the same folder), and "longest" shows the folder\'s longest.', '',
           '| folder | system | calibration episodes | table episodes | of them reruns | wall hours (summed) | core-hours '
           '| median episode (s) | longest episode (s) | slow episodes |',
           '|---|---|---:|---:|---:|---:|---:|---:|---:|---:|']
    out += rows
    out.append(f'| **all** | | {total[0]} | {total[1]} | {total[2]} | {hours(total[3])} | {hours(total[4])} | | | {slow_total} |')
    out += ['', '| system | episodes | core-seconds per episode |', '|---|---:|---:|']
    for system, (n, cs) in sorted(per_system.items()):
        out.append(f'| {system} | {n} | {cs / max(n, 1):.2f} |')
    out += ['', f'On 2 cores, two one-thread processes side by side (`parallel -j2` over experiments or',
            f'shards), the whole study as committed took about {total[4] / 2 / 3600:.1f} h of wall clock',
            f'(core-hours / 2), and one run of it without reruns would take about {fresh / 2 / 3600:.1f} h (each',
            'folder\'s core-hours, less its slow episodes\' time above their cells\' medians, '
            f'{slow_excess / 3600:.2f} core-hours in all,',
            'scaled by its distinct episodes over its timed ones); on a Slurm array of n one-core tasks, about core-hours / n plus the',
            'calibrations, which run once per experiment before its shards (`scripts/reproduce-slurm.sh`).', '']
    return '\n'.join(out)


def main(argv):
    check = '--check' in argv
    args = [a for a in argv if a != '--check']
    here = os.path.dirname(os.path.abspath(__file__))
    root = args[0] if args else os.path.join(here, '..', 'docs', 'reproduction')
    text = page(root)
    target = os.path.join(root, 'study_time.md')
    if check:
        if not os.path.exists(target) or open(target).read() != text:
            print(f'study_time: {target} is not what the records give; rerun scripts/study_time.py', file=sys.stderr)
            return 1
        print('study_time: the page is what the records give')
        return 0
    open(target, 'w').write(text)
    print(f'wrote {target}')
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
