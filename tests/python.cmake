# The Python module (src/python): its pytest suite under the interpreter it was built for, against the
# `rivulet` tool, and the worked example of docs/python.md at a coarse spacing.
if(TARGET rivulet_python)
  add_test(NAME python.module
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
  add_test(NAME python.surge_front_example
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/validation/python/surge_front.py
                   --out ${CMAKE_CURRENT_BINARY_DIR}/python_surge_front --spacing 0.008 --until 0.3 --threads 1)
  set_tests_properties(python.module python.surge_front_example PROPERTIES TIMEOUT 120
                       ENVIRONMENT "PYTHONPATH=$<TARGET_FILE_DIR:rivulet_python>;RIVULET_CLI=$<TARGET_FILE:rivulet_cli>;PYTHONDONTWRITEBYTECODE=1")
endif()
