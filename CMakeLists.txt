cmake_minimum_required(VERSION 3.20)
project(rivulet VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(RIVULET_NATIVE_ARCH "Optimise for the build machine (-march=native)" OFF)
option(RIVULET_BUILD_TESTS "Build the test suite" ON)
option(RIVULET_BUILD_BENCH "Build the benchmarks" ON)

if(EMSCRIPTEN)
  set(RIVULET_BUILD_TESTS OFF)
  set(RIVULET_BUILD_BENCH OFF)
endif()

add_compile_options(-Wall -Wextra)
if(RIVULET_NATIVE_ARCH AND NOT EMSCRIPTEN)
  add_compile_options(-march=native)
endif()

find_package(Threads REQUIRED)

# Core library: no file I/O, no global state.
file(GLOB_RECURSE RIVULET_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/rivulet/*.cpp)
add_library(rivulet STATIC ${RIVULET_CORE_SOURCES})
target_include_directories(rivulet PUBLIC ${CMAKE_SOURCE_DIR}/src/rivulet)
target_link_libraries(rivulet PUBLIC Threads::Threads)
target_compile_definitions(rivulet PUBLIC RIVULET_VERSION="${PROJECT_VERSION}")

if(EMSCRIPTEN)
  if(EXISTS ${CMAKE_SOURCE_DIR}/src/web/CMakeLists.txt)
    add_subdirectory(src/web)
  endif()
  return()
endif()

# Scene loading and writers (JSON, CSV, VTK).
find_package(nlohmann_json 3 REQUIRED)
file(GLOB RIVULET_IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/scene/*.cpp ${CMAKE_SOURCE_DIR}/src/io/*.cpp)
if(NOT RIVULET_IO_SOURCES)
  message(WARNING "src/scene and src/io have no sources yet: building the core only")
  return()
endif()
add_library(rivulet_io STATIC ${RIVULET_IO_SOURCES})
target_include_directories(rivulet_io PUBLIC ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(rivulet_io PUBLIC rivulet nlohmann_json::nlohmann_json)
target_compile_definitions(rivulet_io PUBLIC RIVULET_SCENES_DIR="${CMAKE_SOURCE_DIR}/scenes")

# Mesh obstacles (OBJ, STL) are read through Assimp when it is installed (libassimp-dev); a build without it
# refuses them with a message saying so.
option(RIVULET_MESH_FILES "Read mesh obstacles (OBJ, STL) through Assimp when it is found" ON)
if(RIVULET_MESH_FILES)
  find_package(assimp CONFIG QUIET)
endif()
if(RIVULET_MESH_FILES AND assimp_FOUND)
  target_link_libraries(rivulet_io PRIVATE assimp::assimp)
  target_compile_definitions(rivulet_io PRIVATE RIVULET_HAVE_ASSIMP=1)
else()
  message(STATUS "Mesh obstacles: off (Assimp not found or RIVULET_MESH_FILES=OFF; apt-get install libassimp-dev)")
endif()

# Distributed runs over MPI ranks (mpirun -np N rivulet run SCENE): on by default when MPI is found
# (Debian: libopenmpi-dev, openmpi-bin). The core library makes no MPI call; src/mpi holds the
# Communicator over MPI (rivulet_mpi), linked into the command-line tool and the MPI tests.
find_package(MPI COMPONENTS CXX QUIET)
option(RIVULET_MPI "Build distributed runs over MPI (needs an MPI implementation)" ${MPI_CXX_FOUND})
if(RIVULET_MPI)
  if(NOT MPI_CXX_FOUND)
    message(FATAL_ERROR "RIVULET_MPI needs MPI (Debian: libopenmpi-dev openmpi-bin)")
  endif()
  add_library(rivulet_mpi STATIC ${CMAKE_SOURCE_DIR}/src/mpi/mpi_communicator.cpp)
  target_include_directories(rivulet_mpi PUBLIC ${CMAKE_SOURCE_DIR}/src)
  target_link_libraries(rivulet_mpi PUBLIC rivulet MPI::MPI_CXX)
  target_compile_definitions(rivulet_mpi PUBLIC RIVULET_HAVE_MPI=1)
else()
  message(STATUS "MPI: off (MPI not found or RIVULET_MPI=OFF; apt-get install libopenmpi-dev openmpi-bin)")
endif()

if(EXISTS ${CMAKE_SOURCE_DIR}/src/cli/CMakeLists.txt)
  add_subdirectory(src/cli)
endif()

# The Python module (src/python, into build/python/), for Debian's /usr/bin/python3 when it exists; on by
# default when pybind11 is found, so that a machine without it still builds the rest.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter of the rivulet module and its tests")
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module)
if(Python3_FOUND)
  find_package(pybind11 2.6 CONFIG QUIET)
endif()
set(RIVULET_PYTHON_DEFAULT ${pybind11_FOUND})
if(CMAKE_CXX_FLAGS MATCHES "-fsanitize")
  set(RIVULET_PYTHON_DEFAULT OFF)  # a sanitized module does not load into an uninstrumented interpreter
endif()
option(RIVULET_BUILD_PYTHON "Build the rivulet Python module (needs pybind11)" ${RIVULET_PYTHON_DEFAULT})
if(RIVULET_BUILD_PYTHON)
  if(NOT pybind11_FOUND)
    message(FATAL_ERROR "RIVULET_BUILD_PYTHON needs pybind11 (Debian: pybind11-dev) and Python 3 headers")
  endif()
  # The module links the static libraries into a shared object, so they are position independent;
  # without semantic interposition they are compiled as they would be for the executables alone.
  set_target_properties(rivulet rivulet_io PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_compile_options(rivulet PRIVATE -fno-semantic-interposition)
  target_compile_options(rivulet_io PRIVATE -fno-semantic-interposition)
  add_subdirectory(src/python)
endif()

if(RIVULET_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(RIVULET_BUILD_BENCH AND EXISTS ${CMAKE_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()

# libFuzzer targets of the scene loader (clang; the `fuzz` preset, scripts/fuzz.sh).
option(RIVULET_BUILD_FUZZ "Build the libFuzzer targets in fuzz/ (clang only)" OFF)
if(RIVULET_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()
