# Google Benchmark micro-benchmarks of the core hot paths (Debian libbenchmark-dev): neighbour search
# (counting sort + reorder), density, boundary density, non-pressure and pressure passes, on 2D and 3D
# dam-break blocks. Run: build/bin/rivulet_microbench (see docs/benchmarks.md).
find_package(benchmark QUIET)
if(NOT benchmark_FOUND)
  message(WARNING "Google Benchmark not found (apt install libbenchmark-dev): rivulet_microbench is not built")
  return()
endif()
add_executable(rivulet_microbench micro_benchmarks.cpp)
target_include_directories(rivulet_microbench PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(rivulet_microbench PRIVATE rivulet rivulet_io benchmark::benchmark)
