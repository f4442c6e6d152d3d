# Unit and validation tests: every tests/test_*.cpp goes into one GoogleTest binary; each TEST becomes a
# ctest case. Script tests (Python, shell) are registered in the .cmake files beside this one.
find_package(GTest REQUIRED)
file(GLOB RIVULET_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(rivulet_tests ${RIVULET_TEST_SOURCES})
target_link_libraries(rivulet_tests PRIVATE rivulet rivulet_io GTest::gtest_main)
target_compile_definitions(rivulet_tests PRIVATE RIVULET_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
include(GoogleTest)
gtest_discover_tests(rivulet_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

file(GLOB RIVULET_TEST_SCRIPTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(script ${RIVULET_TEST_SCRIPTS})
  include(${script})
endforeach()
