# The serial reference implementation of the paper.
mppi_jump_add_library(reference PEDANTIC SOURCES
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
target_compile_features(mppi_jump_reference PUBLIC cxx_std_20)
target_link_libraries(mppi_jump_reference PUBLIC Eigen3::Eigen mppi_jump_deps::random123
                      PRIVATE mppi_jump_deps::sleef)
