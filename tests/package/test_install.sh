#!/usr/bin/env bash
# The CMake package as a user meets it (issue 11): install the build into a prefix, move the
# prefix (the package must be relocatable), then build examples/double_integrator against it
# and run it; find_package's version rule (0.2 accepts 0.2.y, refuses 0.1 and 0.3); a consumer
# of mppi_jump::reference alone; the installed program.
# Usage: test_install.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1
source=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

cmake --install "$build" --prefix "$work/first" >/dev/null
mv "$work/first" "$work/prefix"   # nothing may point into the first location
prefix=$work/prefix
grep -rq "$work/first" "$prefix/lib/cmake" && fail "the installed CMake files name the install location"
for f in include/mppi_jump/mpc.hpp include/mppi_jump/optimized/mpc.hpp lib/libmppi_jump_reference.a \
         lib/libmppi_jump_optimized.a lib/cmake/mppi_jump/mppi_jumpConfig.cmake \
         lib/cmake/mppi_jump/mppi_jumpConfigVersion.cmake bin/mppi-jump share/mppi_jump/figures.py; do
  [ -e "$prefix/$f" ] || fail "$f is not installed"
done
"$prefix/bin/mppi-jump" --version | grep -q "^mppi-jump 0\.2\." || fail "installed program's --version"

# The example, built against the moved prefix.
cmake -S "$source/examples/double_integrator" -B "$work/example" -DCMAKE_PREFIX_PATH="$prefix" \
      -DCMAKE_BUILD_TYPE=Release >"$work/configure.log" 2>&1 || { cat "$work/configure.log"; fail "example configure"; }
cmake --build "$work/example" -j2 >"$work/build.log" 2>&1 || { cat "$work/build.log"; fail "example build"; }
"$work/example/double_integrator" >"$work/run.log" || { cat "$work/run.log"; fail "example run (exit $?)"; }
cat "$work/run.log"
[ "$(grep -c "bit for bit" "$work/run.log")" -eq 4 ] || fail "expected 4 episodes equal bit for bit"
grep -q "DIFFERENT" "$work/run.log" && fail "reference and optimized differ"
grep -q "batched kernel for this system: yes" "$work/run.log" || fail "the example's model did not get the batched kernel"
# Its settings are read by the installed engine, as the program reads --config: a bad one is
# refused with exit 2 and the engine's message naming the field.
echo '{"samples": 128, "horizon": 0}' >"$work/bad-settings.json"
set +e
"$work/example/double_integrator" "$work/bad-settings.json" >"$work/bad.out" 2>"$work/bad.err"
status=$?
set -e
[ "$status" -eq 2 ] || fail "example with horizon 0: exit $status, expected 2"
grep -q "invalid horizon: must be >= 1" "$work/bad.err" || { cat "$work/bad.err"; fail "example's message does not name horizon"; }
[ -s "$work/bad.out" ] && fail "example printed results for bad settings"

# Version rule and a reference-only consumer: configure-only projects.
consumer() {  # consumer NAME VERSION TARGET
  mkdir -p "$work/$1"
  cat >"$work/$1/CMakeLists.txt" <<CMAKE
cmake_minimum_required(VERSION 3.20)
project($1 LANGUAGES CXX)
find_package(mppi_jump $2 CONFIG REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE $3)
CMAKE
  cat >"$work/$1/main.cpp" <<'CPP'
#include <mppi_jump/cartpole.hpp>
#include <mppi_jump/mpc.hpp>
int main() {
  mppi_jump::CartPole system;
  mppi_jump::MpcSettings s;
  s.sampler.samples = 8; s.sampler.horizon = 5; s.steps = 3;
  s.sampler.sigma_d = mppi_jump::Matrix::Identity(1, 1); s.sampler.sigma_j = s.sampler.sigma_d;
  s.true_noise.sigma_d = s.sampler.sigma_d; s.true_noise.sigma_j = s.sampler.sigma_j;
  const auto e = mppi_jump::reference::run_episode(system, s);
  return e.controls.cols() == 3 ? 0 : 1;
}
CPP
  cmake -S "$work/$1" -B "$work/$1/build" -DCMAKE_PREFIX_PATH="$prefix" >"$work/$1.log" 2>&1
}
consumer wants_0_1 0.1 mppi_jump::reference && fail "find_package(mppi_jump 0.1) accepted 0.2"
consumer wants_0_3 0.3 mppi_jump::reference && fail "find_package(mppi_jump 0.3) accepted 0.2"
consumer wants_0_2 0.2 mppi_jump::reference || { cat "$work/wants_0_2.log"; fail "find_package(mppi_jump 0.2)"; }
cmake --build "$work/wants_0_2/build" >"$work/ref.log" 2>&1 || { cat "$work/ref.log"; fail "reference-only build"; }
"$work/wants_0_2/build/consumer" || fail "reference-only consumer run"
# The installed Python module: import it from the moved prefix and reproduce the installed
# program's `update --trace` bit for bit.
python=${MPPI_JUMP_PYTHON:-/usr/bin/python3}
if [ -d "$prefix/lib/python3/dist-packages/mppi_jump" ]; then
  "$prefix/bin/mppi-jump" update --samples 12 --horizon 5 --nu 4 --seed 8 --exploration 1.5 \
      --trace "$work/trace.json" >/dev/null || fail "installed program's update"
  PYTHONPATH="$prefix/lib/python3/dist-packages" "$python" - "$work/trace.json" "$prefix" <<'PY' || fail "installed Python module"
import json, sys
import numpy as np
import mppi_jump as mj
assert mj.__file__.startswith(sys.argv[2]), mj.__file__   # the installed copy, not the build's
trace = json.load(open(sys.argv[1]))
ours = mj.update({"samples": 12, "horizon": 5, "nu": 4.0, "seed": 8, "exploration": 1.5})
assert np.array_equal(ours["controls_after"], np.array(trace["controls_after"]))
assert np.array_equal(ours["weights"], np.array([s["weight"] for s in trace["samples"]]))
assert np.array_equal(ours["noise"], np.array([s["noise"] for s in trace["samples"]]))
assert ours["diagnostics"] == trace["diagnostics"]
print("installed Python module: update --trace reproduced bit for bit")
PY
else
  echo "package: no Python module installed (pybind11 missing?)" >&2
  [ -z "${MPPI_JUMP_REQUIRE_PYTHON:-}" ] || fail "the Python module was required"
fi
echo "package: installed, relocated, example and consumers built and run"
