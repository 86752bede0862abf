cmake_minimum_required(VERSION 3.20)
project(mppi_jump VERSION 0.2.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Eigen, OpenMP, Random123 and SLEEF: found by the same file the installed package uses.
include(cmake/mppi_jump-dependencies.cmake)
if(NOT mppi_jump_DEPENDENCIES_FOUND)
  message(FATAL_ERROR "${mppi_jump_DEPENDENCIES_MESSAGE}(bash scripts/setup.sh installs them)")
endif()
find_package(Boost 1.74 REQUIRED)           # header-only parts: Boost.Math (program and tests)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
include(GNUInstallDirs)
include(cmake/mppi_jump-library.cmake)
# The libraries are static by default; position-independent so that a shared object (the
# Python module, a user's plugin) can link them. It changes no floating-point operation.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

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
add_subdirectory(engine)
add_subdirectory(experiment)
add_subdirectory(app)
option(MPPI_JUMP_PYTHON "Build the Python module mppi_jump (python/; needs pybind11-dev)" ON)
if(MPPI_JUMP_PYTHON)
  add_subdirectory(python)
endif()
option(MPPI_JUMP_BENCHMARKS "Build the benchmarks in bench/" ON)
if(MPPI_JUMP_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(MPPI_JUMP_FUZZ)
  add_subdirectory(fuzz)
endif()

# The CMake package: headers, libraries, the program; mppi_jump::reference,
# mppi_jump::optimized, mppi_jump::engine and mppi_jump::experiment for find_package(mppi_jump 0.2 CONFIG REQUIRED) (docs/packaging.md).
include(CMakePackageConfigHelpers)
set(MPPI_JUMP_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/mppi_jump CACHE STRING
    "Where the package's CMake files are installed (relative to the prefix)")
install(DIRECTORY reference/include/mppi_jump optimized/include/mppi_jump engine/include/mppi_jump
                  experiment/include/mppi_jump DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS mppi_jump_reference mppi_jump_optimized mppi_jump_engine mppi_jump_experiment EXPORT mppi_jumpTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT mppi_jumpTargets NAMESPACE mppi_jump:: DESTINATION ${MPPI_JUMP_INSTALL_CMAKEDIR})
configure_package_config_file(cmake/mppi_jumpConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/mppi_jumpConfig.cmake
                              INSTALL_DESTINATION ${MPPI_JUMP_INSTALL_CMAKEDIR}
                              PATH_VARS CMAKE_INSTALL_INCLUDEDIR)
# 0.x: a minor version may change the API, so 0.2 accepts 0.2.y only.
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/mppi_jumpConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/mppi_jumpConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/mppi_jumpConfigVersion.cmake
              cmake/mppi_jump-dependencies.cmake DESTINATION ${MPPI_JUMP_INSTALL_CMAKEDIR})
install(FILES README.md CITATION.cff DESTINATION ${CMAKE_INSTALL_DOCDIR})

include(CTest)
if(BUILD_TESTING)
  find_package(GTest REQUIRED)
  find_package(rapidcheck REQUIRED)
  add_subdirectory(tests)
  # Off in the sanitizer builds of scripts/test.sh, for time: the proofs check derivations
  # (SymPy and quadratures of the paper's densities), not product code.
  option(MPPI_JUMP_PROOFS "Build and register the proofs/ checks" ON)
  if(MPPI_JUMP_PROOFS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/proofs/CMakeLists.txt)
    add_subdirectory(proofs)
  endif()
endif()
