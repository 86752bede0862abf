#!/usr/bin/env bash
# Installs every build and test dependency of mppi-jump from Debian packages.
# Idempotent: safe to run again; does nothing when everything is present.
set -euo pipefail

packages=(
  build-essential cmake
  libeigen3-dev          # Eigen 3.4: dynamic-size linear algebra
  libboost-math-dev      # Boost.Math: distributions and quadrature used as oracles
  librapidcheck-dev      # RapidCheck property tests (with rapidcheck/gtest.h)
  libgtest-dev           # GoogleTest
  libbenchmark-dev       # Google Benchmark
  librandom123-dev       # Random123: counter-based Philox streams
  libcli11-dev           # CLI11: the command-line program
  nlohmann-json3-dev     # JSON configs and traces
  libsleef-dev           # SLEEF: deterministic vector math (same bits scalar and SIMD)
  python3 python3-sympy  # symbolic proofs (proofs/), run with /usr/bin/python3
  python3-matplotlib python3-numpy  # reproduce: the figures, drawn from the saved CSV
  parallel               # GNU parallel: reproduce --shard across processes or ssh hosts
  python3-dev pybind11-dev python3-pybind11  # the Python module mppi_jump (python/)
  python3-pytest         # its tests (tests/python)
  # scripts/test.sh's sanitizer stages (docs/testing.md, "Sanitizers, valgrind and fuzzing"):
  clang                  # clang++ 14: ThreadSanitizer with libomp, libFuzzer
  libclang-rt-14-dev     # clang's sanitizer and libFuzzer runtimes
  libomp-14-dev          # LLVM's OpenMP runtime and its Archer tool (TSan-aware OpenMP)
  valgrind               # memcheck of short runs
)
# SymPy version the golden files in proofs/golden were generated with.
SYMPY_VERSION_PREFIX="1.11"

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}"
  if [ "$(id -u)" -ne 0 ]; then SUDO=sudo; else SUDO=; fi
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

v=$(/usr/bin/python3 -c 'import sympy; print(sympy.__version__)')
case "$v" in
  "$SYMPY_VERSION_PREFIX"*) ;;
  *) echo "setup: warning: SymPy $v found, proofs were generated with $SYMPY_VERSION_PREFIX.x" >&2 ;;
esac
echo "setup: all dependencies present (SymPy $v)"
