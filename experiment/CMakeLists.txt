# Experiments (mppi_jump::experiment): experiment files, success rules, trials, the results
# folder, schedule and shards, calibration, the report and merge (`mppi-jump reproduce`, and the
# Python module's reproduce helpers). Built on the engine; installed with the package.
mppi_jump_add_library(experiment SOURCES
  src/success_rules.cpp
  src/json_fields.cpp
  src/experiment_file.cpp
  src/trial.cpp
  src/records.cpp
  src/shard.cpp
  src/results_folder.cpp
  src/calibration.cpp
  src/progress.cpp
  src/schedule.cpp
  src/analysis.cpp
  src/report.cpp
  src/figures.cpp
  src/merge.cpp
  src/reproduce.cpp
)
target_link_libraries(mppi_jump_experiment PUBLIC mppi_jump::engine)

# The shipped experiments (experiments/*.json) compiled in, so the program carries its own.
set(_experiments "#pragma once\n")
foreach(_name table1 table2)
  set(_file ${PROJECT_SOURCE_DIR}/experiments/${_name}.json)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_file})
  file(READ ${_file} _text)
  string(APPEND _experiments "inline constexpr const char* kExperiment${_name}_raw = R\"mppijson(${_text})mppijson\";\n")
endforeach()
string(APPEND _experiments "#define kExperimentTable1 kExperimenttable1_raw\n#define kExperimentTable2 kExperimenttable2_raw\n")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/experiments.hpp "${_experiments}")
target_include_directories(mppi_jump_experiment PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
