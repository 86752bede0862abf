# mppi_jump_add_library(<part> [PEDANTIC] SOURCES <files>...): the installed libraries
# (reference, optimized, engine, experiment) are built alike: the target mppi_jump_<part>, its
# alias mppi_jump::<part> (the name the package exports, docs/packaging.md), its public headers
# in <folder>/include (installed under include/), and warnings on (-Wpedantic where asked).
function(mppi_jump_add_library part)
  cmake_parse_arguments(ARG "PEDANTIC" "" "SOURCES" ${ARGN})
  add_library(mppi_jump_${part} ${ARG_SOURCES})
  add_library(mppi_jump::${part} ALIAS mppi_jump_${part})
  set_target_properties(mppi_jump_${part} PROPERTIES EXPORT_NAME ${part})
  target_include_directories(mppi_jump_${part} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  if(ARG_PEDANTIC)
    target_compile_options(mppi_jump_${part} PRIVATE -Wall -Wextra -Wpedantic)
  else()
    target_compile_options(mppi_jump_${part} PRIVATE -Wall -Wextra)
  endif()
endfunction()
