#!/usr/bin/env bash
# The whole `reproduce` pipeline on tiny experiments (tiny_table{1,2}.json: the pipeline, not
# the numbers): one uninterrupted run as the oracle; a run killed with -9 and resumed, and an
# append cut mid-line, each byte-identical to it; other arguments in the same folder refused;
# GNU parallel running 3 shards (Table II's reusing one --calibration-only run) and `merge`
# byte-identical to it; a folder grown by a controller; every report number
# recomputed by check_report.py; the six figures drawn; a tiny matched-regime experiment
# (tiny_matched.json): its rule re-derived, --calibration-only and --calibration-from shards,
# resume, and no eligible candidate; a study of the three files in one run, killed and resumed.
# Usage: test_pipeline.sh MPPI_JUMP_BINARY SOURCE_DIR WORK_DIR
set -euo pipefail
bin=$1 src=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
t1="$src/tiny_table1.json" t2="$src/tiny_table2.json"
fail() { echo "FAIL: $*" >&2; exit 1; }
# The files that must be the same bytes (timing.jsonl and provenance.json hold wall times).
same() {
  for e in table1 table2; do
    [ -d "$2/$e" ] || continue
    for f in manifest.json calibration.jsonl trials.jsonl report.md summary.json trials.csv bands.csv \
             total_variance.csv figure1_new.csv figure1_old.csv; do
      [ -f "$1/$e/$f" ] || continue
      cmp -s "$1/$e/$f" "$2/$e/$f" || fail "$1/$e/$f differs from $2/$e/$f"
    done
  done
}
# Kills process $1 with -9 once file $2 holds $3 lines (or after about 20 s).
kill_when() {
  for _ in $(seq 1 4000); do
    [ "$(cat "$2" 2>/dev/null | wc -l)" -ge "$3" ] && break
    sleep 0.005
  done
  kill -9 "$1" 2>/dev/null || true
  wait "$1" 2>/dev/null || true
}

# 1. The oracle, and the figures from it.
"$bin" reproduce table1 --experiment "$t1" --out "$work/one" 2>/dev/null
"$bin" reproduce table2 --experiment "$t2" --out "$work/one" 2>/dev/null
/usr/bin/python3 "$src/check_report.py" "$work/one"
"$bin" reproduce figures --out "$work/one" >/dev/null
for n in 1 2 3 4 5 6; do
  for x in png svg; do [ -s "$work/one/figures/figure$n.$x" ] || fail "figure$n.$x not drawn"; done
done
for f in figure1_new.csv figure1_old.csv; do [ -s "$work/one/table1/$f" ] || fail "$f missing"; done
for f in bands.csv total_variance.csv; do [ -s "$work/one/table2/$f" ] || fail "$f missing"; done

# 2. Killed with -9 after some trials, then resumed: the same bytes (24 trials, so that the
#    kill lands mid-run; the oracle for it is an uninterrupted 24-trial run).
"$bin" reproduce table1 --experiment "$t1" --out "$work/one24" --trials 24 --no-figures 2>/dev/null
"$bin" reproduce table1 --experiment "$t1" --out "$work/killed" --trials 24 --no-figures 2>/dev/null &
kill_when $! "$work/killed/table1/trials.jsonl" 40
[ ! -f "$work/killed/table1/report.md" ] || fail "the run finished before the kill: resume untested"
"$bin" reproduce table1 --experiment "$t1" --out "$work/killed" --trials 24 --no-figures 2>/dev/null
same "$work/one24" "$work/killed"

# 3. An append cut mid-line (a kill during the write): the partial record is dropped and rerun.
mkdir -p "$work/cut/table1"
cp "$work/one/table1/manifest.json" "$work/one/table1/calibration.jsonl" "$work/cut/table1/"
head -c $(( $(head -n 40 "$work/one/table1/trials.jsonl" | wc -c) + 25 )) "$work/one/table1/trials.jsonl" \
  > "$work/cut/table1/trials.jsonl"
"$bin" reproduce table1 --experiment "$t1" --out "$work/cut" --no-figures 2>/dev/null
same "$work/one" "$work/cut"

# 4. A corrupted record in the middle is refused, naming the file and line; nothing changes.
cp -r "$work/cut" "$work/corrupt"
sed -i '5s/.*/{"key": broken/' "$work/corrupt/table1/trials.jsonl"
before=$(md5sum "$work/corrupt/table1/trials.jsonl")
set +e
msg=$("$bin" reproduce table1 --experiment "$t1" --out "$work/corrupt" --no-figures 2>&1); rc=$?
set -e
[ $rc -eq 2 ] || fail "corrupted record: exit $rc"
echo "$msg" | grep -q "trials.jsonl' line 5 is corrupted" || fail "corrupted record: message '$msg'"
[ "$before" = "$(md5sum "$work/corrupt/table1/trials.jsonl")" ] || fail "corrupted file was changed"

# 5. Other arguments in the same folder are refused, not mixed: another experiment (here the
#    seed changed), or a shard of it.
sed 's/"seed": 20170101/"seed": 20170102/' "$t1" > "$work/other_seed.json"
for args in "$work/other_seed.json|" "$t1|0/2"; do
  exp=${args%|*} sh=${args#*|}
  set +e
  msg=$("$bin" reproduce table1 --experiment "$exp" ${sh:+--shard "$sh"} --out "$work/one" --no-figures 2>&1); rc=$?
  set -e
  [ $rc -eq 2 ] || fail "mixed arguments ($args): exit $rc"
  echo "$msg" | grep -q "holds a run with other arguments" || fail "mixed arguments ($args): '$msg'"
done
same "$work/one24" "$work/killed"

# 5b. A folder grown from 2 to 4 trials (trial t does not depend on the count): the same bytes.
"$bin" reproduce table1 --experiment "$t1" --out "$work/grown" --trials 2 --no-figures 2>/dev/null
grep -q "2 trials per row" "$work/grown/table1/report.md" || fail "a 2-trial report does not say so"
"$bin" reproduce table1 --experiment "$t1" --out "$work/grown" --no-figures 2>/dev/null
same "$work/one" "$work/grown"

# 5c. A folder grown by a controller (old-sg appended; new-sg gains its baseline): the records
#     kept are valid (a trial's noise does not depend on the controller list) and the result is
#     the bytes of one run with every controller. Going back to fewer controllers is refused.
/usr/bin/python3 - "$t1" "$work/without_old_sg.json" <<'PY'
import json, sys
e = json.load(open(sys.argv[1]))
e["controllers"] = [c for c in e["controllers"] if c["name"] != "old-sg"]
for c in e["controllers"]:
    c.pop("baseline", None)
json.dump(e, open(sys.argv[2], "w"), indent=1, ensure_ascii=False)
PY
"$bin" reproduce table1 --experiment "$work/without_old_sg.json" --out "$work/grown-ctl" --no-figures 2>/dev/null
grep -q "old-sg" "$work/grown-ctl/table1/report.md" && fail "old-sg ran before it was added"
"$bin" reproduce table1 --experiment "$t1" --out "$work/grown-ctl" --no-figures 2>/dev/null
same "$work/one" "$work/grown-ctl"
set +e
msg=$("$bin" reproduce table1 --experiment "$work/without_old_sg.json" --out "$work/grown-ctl" --no-figures 2>&1); rc=$?
set -e
[ $rc -eq 2 ] && echo "$msg" | grep -q "holds a run with other arguments" || fail "fewer controllers: exit $rc, '$msg'"

# 5d. Planted outcomes: Table II's trials.jsonl rewritten so that, in row 0, new succeeds in
#     trials 0 and 2 and old only in trial 1. The report is then rebuilt from the records alone
#     (nothing is rerun): successes 2 and 1, McNemar pairs b = 2 (only new), c = 1 (only old),
#     p = 2·P(X ≤ 1 | 3, ½) = 1. A report that paired trial t with another trial, or read the
#     wrong controller's records, says otherwise; check_report.py recomputes the rest.
mkdir -p "$work/planted" && cp -r "$work/one/table2" "$work/planted/"
rm "$work/planted/table2/report.md" "$work/planted/table2/summary.json"
/usr/bin/python3 - "$work/planted/table2/trials.jsonl" <<'PY'
import json, sys
path = sys.argv[1]
plan = {'new': [True, False, True], 'old': [False, True, False]}
out = []
for line in open(path):
    r = json.loads(line)
    if r.get('phase') == 'table' and r['row'] == 0 and r['controller'] in plan:
        r['success'] = plan[r['controller']][r['trial']]
    out.append(json.dumps(r, sort_keys=True, separators=(',', ':')))
open(path, 'w').write('\n'.join(out) + '\n')
PY
"$bin" reproduce table2 --experiment "$t2" --out "$work/planted" --no-figures 2>/dev/null
/usr/bin/python3 - "$work/planted/table2/summary.json" <<'PY'
import json, sys
row = json.load(open(sys.argv[1]))['rows'][0]['controllers']
got = (row['new']['successes'], row['old']['successes'], row['new']['mcnemar_vs_old'])
want = (2, 1, {'b': 2, 'c': 1, 'p': 1.0})
if got != want: sys.exit(f'FAIL: planted outcomes: got {got}, want {want}')
PY
/usr/bin/python3 "$src/check_report.py" "$work/planted"

# 5e. Trial t of a reproduce row is trial t of `compare` with the same settings (both derive
#     trial t's noise from (seed, t) through the same layer), and the trials of a row differ:
#     a reproduce that ran every trial as trial 0 would record one episode three times.
/usr/bin/python3 - "$bin" "$work/one/table2" "$t2" <<'PY'
import json, subprocess, sys
binary, folder, experiment = sys.argv[1:]
e = json.load(open(experiment))
summary = json.load(open(folder + '/summary.json'))
settings = dict(system=e['system'], seed=e['seed'], **e['settings'], **summary['candidate'], **e['rows'][0]['settings'])
open(folder + '/../compare-settings.json', 'w').write(json.dumps(settings))
out = json.loads(subprocess.run([binary, 'compare', '--config', folder + '/../compare-settings.json', '--trials', '3',
                                 '--json'], capture_output=True, text=True, check=True).stdout)
compare = {(r['trial'], r['controller']): r for r in out['episodes']}
records = {(r['trial'], r['controller']): r for r in map(json.loads, open(folder + '/trials.jsonl'))
           if r.get('phase') == 'table' and r['row'] == 0}
for key, c in compare.items():
    r = records[key]
    if (r['running_cost'], r['final_state']) != (c['running_cost'], c['final_state']):
        sys.exit(f'FAIL: reproduce row 0 {key} is not compare\'s: {r["running_cost"]} vs {c["running_cost"]}')
for controller in ('new', 'old'):
    costs = [records[(t, controller)]['running_cost'] for t in range(3)]
    if len(set(costs)) != 3: sys.exit(f'FAIL: the trials of row 0 ({controller}) are not distinct: {costs}')
PY

# 6. Three shards run by GNU parallel, then merged: the same bytes as one process.
parallel --will-cite --halt now,fail=1 -j2 \
  "$bin" reproduce table1 --experiment {2} --out "$work/shard{1}" --shard {1}/3 --no-figures \
  ::: 0 1 2 ::: "$t1" 2>/dev/null
#    Table II's shards calibrate once: --calibration-only, then --calibration-from in each shard,
#    which then runs no calibration episode of its own (its timing.jsonl has none).
"$bin" reproduce table2 --experiment "$t2" --out "$work/calibrated" --calibration-only 2>/dev/null
[ ! -s "$work/calibrated/table2/trials.jsonl" ] || fail "--calibration-only ran table trials"
cmp -s "$work/calibrated/table2/calibration.jsonl" "$work/one/table2/calibration.jsonl" \
  || fail "--calibration-only: calibration.jsonl differs from one run's"
parallel --will-cite --halt now,fail=1 -j2 \
  "$bin" reproduce table2 --experiment {2} --out "$work/shard{1}" --shard {1}/3 --no-figures \
  --calibration-from "$work/calibrated" ::: 0 1 2 ::: "$t2" 2>/dev/null
for i in 0 1 2; do
  ! grep -q '"key":"c/' "$work/shard$i/table2/timing.jsonl" || fail "shard $i reran the calibration"
done
#    Refused: a calibration of another experiment, an incomplete one (nothing is written).
"$bin" reproduce table1 --experiment "$work/other_seed.json" --out "$work/other" --calibration-only 2>/dev/null
mkdir -p "$work/halfcal/table2" && cp "$work/calibrated/table2/manifest.json" "$work/halfcal/table2/"
head -n 3 "$work/calibrated/table2/calibration.jsonl" > "$work/halfcal/table2/calibration.jsonl"
for args in "table1|$t1|$work/other|ran another experiment" "table2|$t2|$work/halfcal|calibration episodes; finish it first"; do
  IFS='|' read -r tab exp from want <<<"$args"
  set +e
  msg=$("$bin" reproduce "$tab" --experiment "$exp" --out "$work/refused" --shard 0/3 --calibration-from "$from" 2>&1); rc=$?
  set -e
  [ $rc -eq 2 ] && echo "$msg" | grep -q "$want" || fail "--calibration-from $from: exit $rc, '$msg'"
  [ ! -f "$work/refused/$tab/calibration.jsonl" ] || fail "--calibration-from $from wrote records"
done
set +e
msg=$("$bin" reproduce merge --out "$work/partial" --from "$work/shard0" --from "$work/shard1" 2>&1); rc=$?
set -e
[ $rc -eq 2 ] && echo "$msg" | grep -q "2 of 3 shards" || fail "merge of 2 of 3 shards: exit $rc '$msg'"
"$bin" reproduce merge --out "$work/merged" --from "$work/shard0" --from "$work/shard1" --from "$work/shard2" >/dev/null 2>&1
same "$work/one" "$work/merged"
cmp -s "$work/one/table2/bands.csv" "$work/merged/table2/bands.csv" || fail "merged bands.csv differs"
[ -s "$work/merged/figures/figure6.png" ] || fail "merge did not draw the figures"
# 7. A matched-regime experiment (preregistration §1; tiny_matched.json, three candidates of the
#    design's knobs): its calibration runs in units of (candidate, mild or target row) whose
#    records name both, and check_report.py re-derives the matched_regime choice from them (the
#    tie of candidates 1 and 2 goes to 1). --calibration-only once, then two shards with
#    --calibration-from and a merge: the bytes of one run. A calibration cut mid-way resumes to
#    the same bytes. With no candidate eligible, the report's first line says so.
tm="$src/tiny_matched.json"
same_matched() {
  for f in manifest.json calibration.jsonl trials.jsonl report.md summary.json trials.csv; do
    cmp -s "$1/$3/$f" "$2/$3/$f" || fail "$1/$3/$f differs from $2/$3/$f"
  done
}
"$bin" reproduce table1 --experiment "$tm" --out "$work/matched" --no-figures 2>/dev/null
/usr/bin/python3 "$src/check_report.py" "$work/matched"
/usr/bin/python3 - "$work/matched/tiny-matched" <<'PY'
import json, sys
d = sys.argv[1]
s = json.load(open(d + '/summary.json'))
if (s['chosen_candidate'], s['no_candidate_eligible']) != (1, False):
    sys.exit(f"FAIL: matched regime chose {s['chosen_candidate']} (none eligible: {s['no_candidate_eligible']}), want 1")
cal = [json.loads(l) for l in open(d + '/calibration.jsonl')]
if len(cal) != 3 * 2 * 2 * 2 or {(r['candidate'], r['calibration_row']) for r in cal} != {(k, i) for k in range(3) for i in (0, 1)}:
    sys.exit('FAIL: the matched calibration records do not cover every candidate on both rows')
if any(r['steps_executed'] != 60 for r in map(json.loads, open(d + '/trials.jsonl'))):
    sys.exit("FAIL: the table's trials did not run the chosen candidate's 60 steps")
PY
"$bin" reproduce table1 --experiment "$tm" --out "$work/matched-cal" --calibration-only 2>/dev/null
[ ! -s "$work/matched-cal/tiny-matched/trials.jsonl" ] || fail "matched --calibration-only ran table trials"
cmp -s "$work/matched-cal/tiny-matched/calibration.jsonl" "$work/matched/tiny-matched/calibration.jsonl" \
  || fail "matched --calibration-only: calibration.jsonl differs from one run's"
for i in 0 1; do
  "$bin" reproduce table1 --experiment "$tm" --out "$work/matched-shard$i" --shard $i/2 --no-figures \
    --calibration-from "$work/matched-cal" 2>/dev/null
  ! grep -q '"key":"c/' "$work/matched-shard$i/tiny-matched/timing.jsonl" || fail "matched shard $i reran the calibration"
done
"$bin" reproduce merge --out "$work/matched-merged" --from "$work/matched-shard0" --from "$work/matched-shard1" >/dev/null 2>&1
same_matched "$work/matched" "$work/matched-merged" tiny-matched
mkdir -p "$work/matched-cut/tiny-matched"
cp "$work/matched/tiny-matched/manifest.json" "$work/matched-cut/tiny-matched/"
head -n 7 "$work/matched/tiny-matched/calibration.jsonl" > "$work/matched-cut/tiny-matched/calibration.jsonl"
"$bin" reproduce table1 --experiment "$tm" --out "$work/matched-cut" --no-figures 2>/dev/null
same_matched "$work/matched" "$work/matched-cut" tiny-matched
sed 's/3\.2/0.01/g; s/"name": "tiny-matched"/"name": "tiny-matched-none"/' "$tm" > "$work/matched-none.json"
"$bin" reproduce table1 --experiment "$work/matched-none.json" --out "$work/matched-none" --no-figures 2>/dev/null
/usr/bin/python3 "$src/check_report.py" "$work/matched-none"
head -n 1 "$work/matched-none/tiny-matched-none/report.md" | grep -q '^\*\*No candidate was eligible' \
  || fail "no eligible candidate, and the report's first line does not say so"

# 8. A study: the three experiments above in one invocation (the multiverse's way), killed -9
#    in its second experiment and resumed. Each folder holds the bytes of its own run; the first
#    line counts the whole study's episodes (every calibration and table record of the three).
"$bin" reproduce table1 --experiment "$t1" "$t2" --experiment "$tm" --out "$work/study" --no-figures \
  2>"$work/study.log" &
kill_when $! "$work/study/table2/trials.jsonl" 5
[ ! -f "$work/study/tiny-matched/report.md" ] || fail "the study finished before the kill: resume untested"
want=$(cat "$work"/one/table{1,2}/{calibration,trials}.jsonl "$work"/matched/tiny-matched/{calibration,trials}.jsonl | wc -l)
head -n 1 "$work/study.log" | grep -q "^\[study\] 3 experiments into $work/study: $want episodes to run$" \
  || fail "study's first line: '$(head -n 1 "$work/study.log")', want $want episodes"
grep -q "; study: [0-9]*/$want episodes, [0-9:-]* left)$" "$work/study.log" || fail "no study progress in the log"
# The resumed study counts only what the folders do not hold (complete records; a cut line is not).
held=$(cat "$work"/study/*/{calibration,trials}.jsonl 2>/dev/null | wc -l)
"$bin" reproduce table1 --experiment "$t1" "$t2" "$tm" --out "$work/study" --no-figures 2>"$work/study2.log"
head -n 1 "$work/study2.log" | grep -q "^\[study\] 3 experiments into $work/study: $(( want - held )) episodes to run$" \
  || fail "resumed study's first line: '$(head -n 1 "$work/study2.log")', want $(( want - held )) episodes"
same "$work/one" "$work/study"
same_matched "$work/matched" "$work/study" tiny-matched
# The same study through scripts/reproduce-slurm.sh's three jobs (the array's two tasks run here
# one after the other): the merged folders hold one run's records and summaries.
slurm="$src/../../scripts/reproduce-slurm.sh"
export MPPI_JUMP="$bin" MPPI_JUMP_EXPERIMENTS="$t1 $t2 $tm"
bash "$slurm" calibrate "$work/slurm" 2>/dev/null
for i in 0 1; do SLURM_ARRAY_TASK_ID=$i SLURM_ARRAY_TASK_COUNT=2 bash "$slurm" run "$work/slurm" 2>/dev/null; done
bash "$slurm" merge "$work/slurm" 2 >/dev/null 2>&1
unset MPPI_JUMP MPPI_JUMP_EXPERIMENTS
for e in table1 table2 tiny-matched; do
  for f in calibration.jsonl trials.jsonl summary.json trials.csv; do
    cmp -s "$work/study/$e/$f" "$work/slurm/merged/$e/$f" || fail "slurm study: $e/$f differs from one run's"
  done
done
# Two files naming one experiment would share a folder: refused before anything is written.
set +e
msg=$("$bin" reproduce table1 --experiment "$t1" "$t1" --out "$work/twice" --no-figures 2>&1); rc=$?
set -e
[ $rc -eq 2 ] && echo "$msg" | grep -q "two files name the experiment 'table1'" && [ ! -e "$work/twice" ] \
  || fail "one experiment given twice: exit $rc '$msg'"

# 8b. Trajectories missing from a complete folder (a fresh checkout of committed results): the
#    episodes are rerun to write them, and the progress counts exactly those reruns.
cp -r "$work/one" "$work/notraj"
rm "$work/notraj/table2/trajectories/r0-new-t1.csv" "$work/notraj/table2/trajectories/r0-old-t2.csv"
"$bin" reproduce table2 --experiment "$t2" --out "$work/notraj" --no-figures 2>"$work/notraj.log"
grep -q "(2/2 episodes this run" "$work/notraj.log" || fail "missing trajectories: '$(grep 'episodes this run' "$work/notraj.log" | tail -1)', want 2/2"
cmp -s "$work/one/table2/trajectories/r0-new-t1.csv" "$work/notraj/table2/trajectories/r0-new-t1.csv" \
  || fail "a rerun trajectory differs from the first run's"

# 9. A quadrotor run that crashes is frozen at its first kept time below the floor (issue 19 §4):
#    one trajectory of the oracle's Table II made to fall through z = 0 half-way, the report
#    rewritten from the folder; check_report.py recomputes both totals (frozen, and with the
#    post-crash states) and the count of frozen runs, which must be 1 and change the total.
cp -r "$work/one" "$work/crash"
traj="$work/crash/table2/trajectories/r0-new-t0.csv"
[ -f "$traj" ] || fail "no trajectory $traj to plant a crash in"
/usr/bin/python3 - "$traj" <<'PY'
import csv, sys
rows = list(csv.reader(open(sys.argv[1])))
z = rows[0].index("pz")
body = rows[1:]
for k, r in enumerate(body[len(body) // 2:]):
    r[z] = repr(-0.5 - 0.3 * k)  # below the floor from half-way, falling on
csv.writer(open(sys.argv[1], "w", newline=""), lineterminator="\n").writerows([rows[0]] + body)
PY
"$bin" reproduce table2 --experiment "$t2" --out "$work/crash" --no-figures 2>/dev/null
/usr/bin/python3 "$src/check_report.py" "$work/crash"
/usr/bin/python3 - "$work/crash/table2/summary.json" <<'PY'
import json, sys
cell = json.load(open(sys.argv[1]))["rows"][0]["controllers"]["new"]
if cell["variance_trials"]["frozen_at_crash"] != 1:
    sys.exit(f"FAIL: frozen_at_crash {cell['variance_trials']['frozen_at_crash']}, want 1")
if not cell["total_variance"] < cell["total_variance_with_post_crash"]:
    sys.exit("FAIL: freezing the crashed run did not lower its row's total variance")
PY
grep -q "frozen\]" "$work/crash/table2/report.md" || fail "the report's Fig. 6 table does not count the frozen runs"

echo "reproduce pipeline: all checks passed"
