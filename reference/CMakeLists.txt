# The serial reference implementation of the paper.
add_library(mppi_jump_reference
  src/noise.cpp
  src/system.cpp
  src/dynamics.cpp
  src/cost.cpp
  src/rollout.cpp
  src/lockstep.cpp
  src/update.cpp
  src/mpc.cpp
  src/cartpole.cpp
  src/quadrotor.cpp
  src/linear.cpp
  src/validation.cpp
  src/elementary.cpp
)
add_library(mppi_jump::reference ALIAS mppi_jump_reference)
set_target_properties(mppi_jump_reference PROPERTIES EXPORT_NAME reference)
target_include_directories(mppi_jump_reference PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(mppi_jump_reference PUBLIC cxx_std_20)
target_link_libraries(mppi_jump_reference PUBLIC Eigen3::Eigen mppi_jump_deps::random123
                      PRIVATE mppi_jump_deps::sleef)
target_compile_options(mppi_jump_reference PRIVATE -Wall -Wextra -Wpedantic)
