# libFuzzer targets (clang only): -DMPPI_JUMP_FUZZ=ON -DMPPI_JUMP_SANITIZE=address,undefined with
# CXX=clang++; scripts/test.sh builds them in build-fuzz/ and runs each from fuzz/corpus/<name>/.
# The whole build carries -fsanitize=fuzzer-no-link (top-level CMakeLists.txt), so the program's
# code is coverage-instrumented; only these executables link libFuzzer's main.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "MPPI_JUMP_FUZZ needs clang++ (libFuzzer); configure with CXX=clang++")
endif()
# The engine's readers link the engine only; reproduce's (experiment files, a results folder's
# records and manifest) the experiment library.
foreach(target config csv checkpoint results experiment records)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  if(target MATCHES "^(experiment|records)$")
    target_link_libraries(fuzz_${target} PRIVATE mppi_jump::experiment)
  else()
    target_link_libraries(fuzz_${target} PRIVATE mppi_jump::engine)
  endif()
  target_include_directories(fuzz_${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
