# The serial reference implementation of the paper.
add_library(mppi_jump_reference
  src/noise.cpp
  src/system.cpp
  src/dynamics.cpp
  src/cost.cpp
  src/rollout.cpp
  src/update.cpp
  src/mpc.cpp
  src/cartpole.cpp
  src/quadrotor.cpp
  src/linear.cpp
  src/validation.cpp
  src/elementary.cpp
)
add_library(mppi_jump::reference ALIAS mppi_jump_reference)
target_include_directories(mppi_jump_reference PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_include_directories(mppi_jump_reference SYSTEM PUBLIC ${RANDOM123_INCLUDE_DIR})
target_include_directories(mppi_jump_reference SYSTEM PRIVATE ${SLEEF_INCLUDE_DIR})
target_link_libraries(mppi_jump_reference PUBLIC Eigen3::Eigen PRIVATE ${SLEEF_LIBRARY})
target_compile_options(mppi_jump_reference PRIVATE -Wall -Wextra -Wpedantic)
