# The command-line program: parses flags, calls the engine, renders text or JSON.
add_executable(mppi-jump main.cpp cli.cpp command_run.cpp command_compare.cpp command_simulate.cpp command_sample.cpp
               command_update.cpp command_bench.cpp command_reproduce.cpp)
target_link_libraries(mppi-jump PRIVATE mppi_jump::experiment mppi_jump::engine CLI11::CLI11)
target_compile_options(mppi-jump PRIVATE -Wall -Wextra)
install(TARGETS mppi-jump RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# reproduce draws the figures with this script: installed beside the program's share/ folder.
install(FILES ${PROJECT_SOURCE_DIR}/scripts/figures.py DESTINATION ${CMAKE_INSTALL_DATADIR}/mppi_jump)
