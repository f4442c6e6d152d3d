# The `rivulet` Python module: build/python/rivulet.cpython-*.so, from Debian's pybind11 (pybind11-dev).
# `PYTHONPATH=build/python /usr/bin/python3 -c "import rivulet"`.
pybind11_add_module(rivulet_python MODULE NO_EXTRAS rivulet_module.cpp)
set_target_properties(rivulet_python PROPERTIES OUTPUT_NAME rivulet
                                                LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
target_include_directories(rivulet_python PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(rivulet_python PRIVATE rivulet_io rivulet)
