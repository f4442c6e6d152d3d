# Distributed runs (only with RIVULET_MPI): the GoogleTest binary rivulet_mpi_tests under mpirun with 1, 2,
# 3 and 4 ranks, and the command line under mpirun (one data set in .pvtp frames, bad input reported once).
# The machine may have fewer cores than ranks (--oversubscribe) and run as root (--allow-run-as-root).
if(RIVULET_MPI)
  find_program(MPIRUN_EXECUTABLE NAMES mpirun mpiexec REQUIRED)
  set(RIVULET_MPIRUN ${MPIRUN_EXECUTABLE} --allow-run-as-root --oversubscribe)
  add_executable(rivulet_mpi_tests ${CMAKE_CURRENT_SOURCE_DIR}/mpi/mpi_main.cpp ${CMAKE_CURRENT_SOURCE_DIR}/mpi/test_distributed.cpp)
  target_link_libraries(rivulet_mpi_tests PRIVATE rivulet_mpi rivulet_io rivulet GTest::gtest)
  foreach(np 1 2 3 4)
    add_test(NAME mpi.np${np} COMMAND ${RIVULET_MPIRUN} -np ${np} $<TARGET_FILE:rivulet_mpi_tests>)
    set_tests_properties(mpi.np${np} PROPERTIES TIMEOUT 300 PROCESSORS 2)
  endforeach()
  add_test(NAME mpi.cli.pvtp
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi/pvtp_frame.sh "${MPIRUN_EXECUTABLE} --allow-run-as-root --oversubscribe" $<TARGET_FILE:rivulet_cli>
                   ${CMAKE_CURRENT_SOURCE_DIR}/mpi/read_pvtp.py ${CMAKE_CURRENT_BINARY_DIR}/mpi_pvtp)
  add_test(NAME mpi.cli.bad_scene
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi/bad_scene.sh "${MPIRUN_EXECUTABLE} --allow-run-as-root --oversubscribe" $<TARGET_FILE:rivulet_cli>
                   ${CMAKE_CURRENT_SOURCE_DIR}/cli/bad_scenes/negative_spacing.json ${CMAKE_CURRENT_BINARY_DIR}/mpi_bad)
  set_tests_properties(mpi.cli.pvtp mpi.cli.bad_scene PROPERTIES TIMEOUT 120 PROCESSORS 2)
  # probes.csv under mpirun -np 2 against the run in one process, within the round-off of one ulp of gravity.
  add_test(NAME mpi.cli.probes
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi/probes_csv.sh "${MPIRUN_EXECUTABLE} --allow-run-as-root --oversubscribe" $<TARGET_FILE:rivulet_cli>
                   ${CMAKE_CURRENT_SOURCE_DIR}/mpi/compare_probes.py ${CMAKE_CURRENT_BINARY_DIR}/mpi_probes)
  set_tests_properties(mpi.cli.probes PROPERTIES TIMEOUT 120 PROCESSORS 2)
  # rivulet bench on two ranks against one process: one report, the whole particle count, the same steps.
  add_test(NAME mpi.cli.bench
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi/bench_json.sh "${MPIRUN_EXECUTABLE} --allow-run-as-root --oversubscribe" $<TARGET_FILE:rivulet_cli>
                   ${CMAKE_CURRENT_BINARY_DIR}/mpi_bench)
  set_tests_properties(mpi.cli.bench PROPERTIES TIMEOUT 120 PROCESSORS 2)
  # A checkpoint of a run on two ranks resumed on two ranks and in one process.
  add_test(NAME mpi.cli.checkpoint
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi/checkpoint_resume.sh "${MPIRUN_EXECUTABLE} --allow-run-as-root --oversubscribe" $<TARGET_FILE:rivulet_cli>
                   ${CMAKE_CURRENT_SOURCE_DIR}/mpi/compare_frames.py ${CMAKE_CURRENT_BINARY_DIR}/mpi_checkpoint)
  set_tests_properties(mpi.cli.checkpoint PROPERTIES TIMEOUT 120 PROCESSORS 2)
  # Validation cases under mpirun -np 2, judged as their GoogleTest cases are (validation_cases.py): the 2D
  # Martin & Moyce surge front and the 3D dam break's no leak, no explosion, no energy gain.
  foreach(case dam_break_2d dam_break_3d)
    add_test(NAME mpi.validation.${case}
             COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/mpi/validation_cases.py --case ${case} --np 2
                     --mpirun "${MPIRUN_EXECUTABLE} --allow-run-as-root --oversubscribe" --rivulet $<TARGET_FILE:rivulet_cli>
                     --work ${CMAKE_CURRENT_BINARY_DIR}/mpi_validation)
    set_tests_properties(mpi.validation.${case} PROPERTIES TIMEOUT 300 PROCESSORS 2)
  endforeach()
endif()
