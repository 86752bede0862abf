# The dependencies of the mppi_jump targets, found the same way by this project's build and by
# an installed package's mppi_jumpConfig.cmake, so both link the same imported targets:
#   Eigen3::Eigen, OpenMP::OpenMP_CXX, nlohmann_json::nlohmann_json (the engine's headers), and two of our own for libraries without CMake files:
#   mppi_jump_deps::random123 (header-only, Debian librandom123-dev; our headers include it) and
#   mppi_jump_deps::sleef (libsleef-dev; linked by the libraries, its header used only inside).
# Sets mppi_jump_DEPENDENCIES_FOUND and, when one is missing, mppi_jump_DEPENDENCIES_MESSAGE.
set(mppi_jump_DEPENDENCIES_FOUND TRUE)
set(mppi_jump_DEPENDENCIES_MESSAGE "")

find_package(Eigen3 3.4 QUIET NO_MODULE)
if(NOT Eigen3_FOUND)
  set(mppi_jump_DEPENDENCIES_FOUND FALSE)
  string(APPEND mppi_jump_DEPENDENCIES_MESSAGE "Eigen 3.4 (Debian libeigen3-dev) not found. ")
endif()
find_package(nlohmann_json 3 QUIET)
if(NOT nlohmann_json_FOUND)
  set(mppi_jump_DEPENDENCIES_FOUND FALSE)
  string(APPEND mppi_jump_DEPENDENCIES_MESSAGE "nlohmann-json 3 (Debian nlohmann-json3-dev) not found. ")
endif()
find_package(OpenMP QUIET COMPONENTS CXX)
if(NOT OpenMP_CXX_FOUND)
  set(mppi_jump_DEPENDENCIES_FOUND FALSE)
  string(APPEND mppi_jump_DEPENDENCIES_MESSAGE "OpenMP for C++ not found. ")
endif()

if(NOT TARGET mppi_jump_deps::random123)
  find_path(MPPI_JUMP_RANDOM123_INCLUDE_DIR Random123/philox.h)
  if(MPPI_JUMP_RANDOM123_INCLUDE_DIR)
    add_library(mppi_jump_deps::random123 INTERFACE IMPORTED)
    set_target_properties(mppi_jump_deps::random123 PROPERTIES
      INTERFACE_INCLUDE_DIRECTORIES "${MPPI_JUMP_RANDOM123_INCLUDE_DIR}")
  else()
    set(mppi_jump_DEPENDENCIES_FOUND FALSE)
    string(APPEND mppi_jump_DEPENDENCIES_MESSAGE
      "Random123 (Debian librandom123-dev; Random123/philox.h) not found. ")
  endif()
endif()

if(NOT TARGET mppi_jump_deps::sleef)
  find_path(MPPI_JUMP_SLEEF_INCLUDE_DIR sleef.h)
  find_library(MPPI_JUMP_SLEEF_LIBRARY sleef)
  if(MPPI_JUMP_SLEEF_INCLUDE_DIR AND MPPI_JUMP_SLEEF_LIBRARY)
    add_library(mppi_jump_deps::sleef UNKNOWN IMPORTED)
    set_target_properties(mppi_jump_deps::sleef PROPERTIES
      IMPORTED_LOCATION "${MPPI_JUMP_SLEEF_LIBRARY}"
      INTERFACE_INCLUDE_DIRECTORIES "${MPPI_JUMP_SLEEF_INCLUDE_DIR}")
  else()
    set(mppi_jump_DEPENDENCIES_FOUND FALSE)
    string(APPEND mppi_jump_DEPENDENCIES_MESSAGE "SLEEF (Debian libsleef-dev; sleef.h, libsleef) not found. ")
  endif()
endif()
