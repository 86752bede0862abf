#!/usr/bin/env bash
# The README's test command and CI's (.ci/run). Stages, each timed (a summary is printed at the
# end; docs/testing.md, "Sanitizers, valgrind and fuzzing", says what each one guarantees):
#   1. normal   scripts/build.sh (setup + Release build in build/) and the whole ctest suite
#   2. asan     gcc, -fsanitize=address,undefined, build-asan/: the whole ctest suite
#   3. tsan     clang + LLVM's libomp (+ Archer), -fsanitize=thread, build-tsan/: label crosscheck
#   4. valgrind memcheck on build/'s program: a short run, run --checkpoint (save and resume),
#               a compare --results; MPPI_JUMP_ISA=avx2 (valgrind has no AVX-512)
#   5. fuzz     clang libFuzzer + ASan/UBSan, build-fuzz/: each target in fuzz/ for
#               MPPI_JUMP_FUZZ_SECONDS (default 30) seconds from fuzz/corpus/<target>/
# Usage: bash scripts/test.sh [--quick | --only STAGE[,STAGE...]]
#   --quick          stage 1 only (what the README's command ran before the sanitizer stages)
#   --only asan,fuzz the named stages only (stage 1's build is still made when valgrind needs it)
# Environment: MPPI_JUMP_FUZZ_SECONDS=600 for longer fuzzing (docs/testing.md).
set -euo pipefail
cd "$(dirname "$0")/.."

stages="normal,asan,tsan,valgrind,fuzz"
case "${1:-}" in
  "") ;;
  --quick) stages="normal" ;;
  --only) stages="${2:?--only needs a list of stages}" ;;
  *) echo "usage: bash scripts/test.sh [--quick | --only normal,asan,tsan,valgrind,fuzz]" >&2; exit 2 ;;
esac
wants() { [[ ",$stages," == *",$1,"* ]]; }

summary=()
stage() {  # stage NAME COMMAND...: runs and times it; a failure stops the script.
  local name=$1 start end
  shift
  echo "=== test.sh: stage $name ==="
  start=$(date +%s)
  "$@"
  end=$(date +%s)
  summary+=("$(printf '%-9s %5d s' "$name" $((end - start)))")
  echo "=== test.sh: stage $name passed in $((end - start)) s ==="
}

# --- 1. the normal suite, exactly as before ------------------------------------------------------
normal() {
  bash scripts/build.sh && ctest --test-dir build --output-on-failure -j2
}

# --- 2. AddressSanitizer + UndefinedBehaviorSanitizer (gcc) -------------------------------------
# -O2 -g without NDEBUG: Eigen's and nlohmann's assertions (index bounds, a const operator[] of
# a missing key) are on as well. Leak checking (LSan) is on by default.
asan() {
  bash scripts/setup.sh >/dev/null
  cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g" \
    -DMPPI_JUMP_SANITIZE=address,undefined -DMPPI_JUMP_BENCHMARKS=OFF -DMPPI_JUMP_PYTHON=OFF -DMPPI_JUMP_PROOFS=OFF >/dev/null
  cmake --build build-asan -j2
  # abort_on_error: a report ends the process by SIGABRT, which no test can mistake for the
  # program's own exit 1 (numerical failure) or 2 (bad input).
  ASAN_OPTIONS=abort_on_error=1:detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1 \
  UBSAN_OPTIONS=abort_on_error=1:print_stacktrace=1:halt_on_error=1 \
    ctest --test-dir build-asan --output-on-failure -j2 --timeout 900 -E "$asan_excluded"
}
# Left out of stage 2 for time only (docs/testing.md): under ASan on 2 shared cores they took
# 8 min, > 5 min (its 300 s timeout) and > 3 min. The kill -9 test repeats run --checkpoint and
# compare --results, which RunResumesFromItsCheckpointBitIdentically and
# CompareResumesFromItsResultsFile run under ASan; the two quadratures integrate the proofs' own
# densities (no product code). reproduce.pipeline is the only test of reproduce's resume, merge
# and figures: that code is not run under ASan (a stated gap).
# package.install_and_example installs this build and links an outside project against it, which
# would need the sanitizer flags too; the Python module is not built here (an ASan-instrumented
# module cannot be loaded into a Python without the ASan runtime): both run in stage 1.
asan_excluded='^(package\.install_and_example|Cli\.KilledRunsAndComparesResumeToTheSameOutput|reproduce\.pipeline|proof\.numeric\.MixtureDensity\.(Eq42TwoDimensionalIntegratesToOne|Eq41ProductOfStepsIntegratesToOne))$'

# --- 3. ThreadSanitizer on optimized/ (clang, LLVM's libomp with the Archer OMPT tool) -----------
# libgomp is not TSan-instrumented (its barriers are invisible to TSan: false reports). LLVM's
# libomp loads libarcher.so, which tells TSan about OpenMP's synchronisation. OMP_NUM_THREADS=4
# (more threads than cores: interleavings the 2-core machine would otherwise rarely show); the
# tests themselves also set 1, 2 and 3 threads. ignore_noninstrumented_modules=1, as Archer asks:
# accesses made inside uninstrumented libraries (libomp's own, SLEEF, libstdc++.so) are not
# checked; every access of our code is. No suppression file.
tsan() {
  bash scripts/setup.sh >/dev/null
  CC=clang CXX=clang++ cmake -S . -B build-tsan -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g" -DMPPI_JUMP_SANITIZE=thread -DMPPI_JUMP_BENCHMARKS=OFF -DMPPI_JUMP_PYTHON=OFF >/dev/null
  cmake --build build-tsan -j2 --target mppi-jump crosscheck_reference_vs_optimized
  OMP_NUM_THREADS=4 TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1:ignore_noninstrumented_modules=1 \
    ctest --test-dir build-tsan -L crosscheck --output-on-failure -j2 --timeout 900
}

# --- 4. valgrind memcheck ------------------------------------------------------------------------
valgrind_runs() {
  [ -x build/app/mppi-jump ] || bash scripts/build.sh
  local dir=build/valgrind-runs vg
  rm -rf "$dir" && mkdir -p "$dir"
  vg=(valgrind -q --error-exitcode=99 --leak-check=full --show-leak-kinds=definite,indirect,possible
      --errors-for-leak-kinds=definite,indirect,possible --track-origins=yes
      --suppressions=scripts/valgrind-libgomp.supp)
  local small=(--samples 32 --horizon 10 --steps 6)
  export MPPI_JUMP_ISA=avx2 OMP_NUM_THREADS=2
  "${vg[@]}" build/app/mppi-jump run "${small[@]}" --law sg --trajectory "$dir/t.csv" --json >/dev/null
  "${vg[@]}" build/app/mppi-jump run --system quadrotor "${small[@]}" --checkpoint "$dir/ck.json" \
    --checkpoint-every 2 >/dev/null
  # Resume: a checkpoint of 3 steps, then the rest of a 6-step run from it.
  "${vg[@]}" build/app/mppi-jump run --system quadrotor --samples 32 --horizon 10 --steps 3 \
    --checkpoint "$dir/ck3.json" >/dev/null
  # The first 3 steps of a 6-step episode are that 3-step episode: the same file, steps 6.
  /usr/bin/python3 -c 'import json, sys; p = sys.argv[1]; ck = json.load(open(p)); ck["settings"]["steps"] = 6
json.dump(ck, open(p, "w"))' "$dir/ck3.json"
  "${vg[@]}" build/app/mppi-jump run --system quadrotor "${small[@]}" --checkpoint "$dir/ck3.json" >/dev/null
  "${vg[@]}" build/app/mppi-jump compare "${small[@]}" --trials 2 --results "$dir/r.json" >/dev/null
  "${vg[@]}" build/app/mppi-jump compare "${small[@]}" --trials 3 --results "$dir/r.json" >/dev/null
  "${vg[@]}" build/app/mppi-jump update --samples 16 --horizon 5 --trace "$dir/trace.json" >/dev/null
  printf 'u0\n1\n-2\n0.5\n' >"$dir/u.csv"
  "${vg[@]}" build/app/mppi-jump simulate --controls "$dir/u.csv" --output "$dir/sim.csv" >/dev/null
  # An error path (exit 2) must not leak either.
  local status=0
  "${vg[@]}" build/app/mppi-jump run --config "$dir/u.csv" >/dev/null 2>&1 || status=$?
  [ "$status" -eq 2 ] || { echo "valgrind: expected exit 2 for a bad config, got $status" >&2; return 1; }
  rm -rf "$dir"
  echo "valgrind: no errors, no leaks"
}

# --- 5. libFuzzer --------------------------------------------------------------------------------
fuzz() {
  bash scripts/setup.sh >/dev/null
  local seconds=${MPPI_JUMP_FUZZ_SECONDS:-30} t work dict
  CC=clang CXX=clang++ cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" -DMPPI_JUMP_SANITIZE=address,undefined -DMPPI_JUMP_FUZZ=ON \
    -DBUILD_TESTING=OFF -DMPPI_JUMP_BENCHMARKS=OFF -DMPPI_JUMP_PYTHON=OFF >/dev/null
  cmake --build build-fuzz -j2 --target fuzz_config fuzz_csv fuzz_checkpoint fuzz_results fuzz_experiment fuzz_records
  mkdir -p build-fuzz/artifacts
  for t in config csv checkpoint results experiment records; do
    # New inputs go to a scratch corpus (the repository's seeds are read, never written).
    work=build-fuzz/corpus/$t
    mkdir -p "$work"
    echo "fuzz_$t: $seconds s"
    dict=()
    [ -f fuzz/$t.dict ] && dict=(-dict=fuzz/$t.dict)
    if ! ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
      build-fuzz/fuzz/fuzz_$t -max_total_time="$seconds" -print_final_stats=1 "${dict[@]}" \
      -artifact_prefix=build-fuzz/artifacts/fuzz_$t- "$work" fuzz/corpus/$t >build-fuzz/fuzz_$t.log 2>&1; then
      tail -n 60 build-fuzz/fuzz_$t.log
      echo "fuzz_$t found a crash (input in build-fuzz/artifacts/, log build-fuzz/fuzz_$t.log)" >&2
      return 1
    fi
    grep -E '^(#[0-9]+.*DONE|stat::number_of_executed_units|stat::peak_rss_mb)' build-fuzz/fuzz_$t.log || true
  done
}

wants normal && stage normal normal
wants asan && stage asan asan
wants tsan && stage tsan tsan
wants valgrind && stage valgrind valgrind_runs
wants fuzz && stage fuzz fuzz
echo "=== test.sh: all stages passed ==="
printf '  %s\n' "${summary[@]}"
