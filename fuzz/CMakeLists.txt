# libFuzzer target of the scene loader and the --set overrides (clang only; the `fuzz` preset builds it with
# AddressSanitizer and UndefinedBehaviorSanitizer). scripts/fuzz.sh builds it, makes the seed corpus and runs it.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "RIVULET_BUILD_FUZZ needs clang (libFuzzer): configure with the `fuzz` preset")
endif()
add_executable(rivulet_fuzz_scene fuzz_scene.cpp)
target_link_libraries(rivulet_fuzz_scene PRIVATE rivulet_io rivulet)
target_compile_options(rivulet_fuzz_scene PRIVATE -fsanitize=fuzzer)
target_link_options(rivulet_fuzz_scene PRIVATE -fsanitize=fuzzer)
