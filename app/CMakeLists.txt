# The command-line program.
add_library(mppi_jump_app STATIC config.cpp output.cpp)
target_include_directories(mppi_jump_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mppi_jump_app PUBLIC mppi_jump::reference nlohmann_json::nlohmann_json)

add_executable(mppi-jump main.cpp)
target_link_libraries(mppi-jump PRIVATE mppi_jump_app mppi_jump::optimized CLI11::CLI11 Boost::headers)
