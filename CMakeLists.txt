cmake_minimum_required(VERSION 3.20)
project(mppi_jump VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED)           # header-only parts: Boost.Math
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_path(RANDOM123_INCLUDE_DIR Random123/philox.h REQUIRED)
# SLEEF (libsleef-dev): deterministic elementary functions, the same bits in scalar and vector form.
find_path(SLEEF_INCLUDE_DIR sleef.h REQUIRED)
find_library(SLEEF_LIBRARY sleef REQUIRED)

# Every floating-point operation is the one written: no fused multiply-add contraction (it
# changes the last bit, and only where the target has FMA), no -march=native. The reference and
# optimized/ then give the same bits on every x86-64 machine (docs/performance.md).
add_compile_options(-ffp-contract=off)

# Sanitizer builds (docs/testing.md, "Sanitizers, valgrind and fuzzing"): e.g.
#   -DMPPI_JUMP_SANITIZE=address,undefined   (gcc or clang; build-asan/ in scripts/test.sh)
#   -DMPPI_JUMP_SANITIZE=thread              (clang with LLVM's libomp; build-tsan/)
# Every target, the tests included, is built and linked with it; any report aborts the process
# (-fno-sanitize-recover=all), so a test that triggers one fails.
set(MPPI_JUMP_SANITIZE "" CACHE STRING "comma-separated -fsanitize= list for the whole build (empty: none)")
if(MPPI_JUMP_SANITIZE)
  add_compile_options(-fsanitize=${MPPI_JUMP_SANITIZE} -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${MPPI_JUMP_SANITIZE})
endif()

# libFuzzer targets in fuzz/ (clang): coverage instrumentation for every target of the build.
option(MPPI_JUMP_FUZZ "Build the libFuzzer targets in fuzz/ (clang++ only)" OFF)
if(MPPI_JUMP_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

add_subdirectory(reference)
add_subdirectory(optimized)
add_subdirectory(app)
option(MPPI_JUMP_BENCHMARKS "Build the benchmarks in bench/" ON)
if(MPPI_JUMP_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(MPPI_JUMP_FUZZ)
  add_subdirectory(fuzz)
endif()

include(CTest)
if(BUILD_TESTING)
  find_package(GTest REQUIRED)
  find_package(rapidcheck REQUIRED)
  add_subdirectory(tests)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/proofs/CMakeLists.txt)
    add_subdirectory(proofs)
  endif()
endif()
