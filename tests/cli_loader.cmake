# Bad input at the edges of the scene loader, most of it found by fuzzing (fuzz/, scripts/fuzz.sh): each fails
# with exit code 2, a message naming the key or value and what would be valid, and nothing written. Uses
# rivulet_cli_error of cli.cmake, which tests/CMakeLists.txt includes before this file (alphabetical order).
rivulet_cli_error(spacing_too_fine_to_count
                  "particle_spacing: 1e-300 m makes more particles than can be counted; the limit is max_particles"
                  run dam_break_2d --set particle_spacing=1e-300)
rivulet_cli_error(number_overflow
                  "number_overflow\\.json: number 1e400 at line 6, column 44 is out of range"
                  run ${BAD}/number_overflow.json)
rivulet_cli_error(set_number_overflow
                  "--set fluid\\.viscosity\\.alpha=1e999: number 1e999 is out of range"
                  run dam_break_2d --set fluid.viscosity.alpha=1e999)
rivulet_cli_error(set_version "--set version=2: \"version\" is the scene file's format"
                  run dam_break_2d --set version=2)
