# The `rivulet` command-line tool (build/bin/rivulet). CLI11 is header-only (Debian libcli11-dev).
find_path(CLI11_INCLUDE_DIR CLI/CLI.hpp REQUIRED)
add_executable(rivulet_cli main.cpp run_command.cpp bench_command.cpp info_commands.cpp progress.cpp)
set_target_properties(rivulet_cli PROPERTIES OUTPUT_NAME rivulet)
target_include_directories(rivulet_cli PRIVATE ${CLI11_INCLUDE_DIR} ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(rivulet_cli PRIVATE rivulet_io rivulet)
if(RIVULET_MPI)
  target_link_libraries(rivulet_cli PRIVATE rivulet_mpi)
endif()
