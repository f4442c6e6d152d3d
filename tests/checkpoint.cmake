# Checkpoint tests of the `rivulet` tool: for every solver a run killed with SIGKILL after its checkpoint and
# resumed writes the uninterrupted run's files byte for byte; a run killed while writing a checkpoint keeps the
# previous one; damaged or foreign checkpoints are refused.
set(RIVULET_CHECKPOINT_CLI $<TARGET_FILE:rivulet_cli>)
set(RIVULET_CHECKPOINT_SCRIPTS ${CMAKE_CURRENT_SOURCE_DIR}/cli)
foreach(solver wcsph pcisph iisph dfsph pbf)
  add_test(NAME cli.checkpoint_kill_resume_${solver}
           COMMAND bash ${RIVULET_CHECKPOINT_SCRIPTS}/checkpoint_resume.sh ${RIVULET_CHECKPOINT_CLI} ${solver})
  set_tests_properties(cli.checkpoint_kill_resume_${solver} PROPERTIES TIMEOUT 120)
endforeach()
add_test(NAME cli.checkpoint_refused COMMAND bash ${RIVULET_CHECKPOINT_SCRIPTS}/checkpoint_refused.sh ${RIVULET_CHECKPOINT_CLI})
set_tests_properties(cli.checkpoint_refused PROPERTIES TIMEOUT 120)
add_test(NAME cli.checkpoint_killed_mid_write
         COMMAND bash ${RIVULET_CHECKPOINT_SCRIPTS}/checkpoint_killed_mid_write.sh ${RIVULET_CHECKPOINT_CLI})
set_tests_properties(cli.checkpoint_killed_mid_write PROPERTIES TIMEOUT 120)
