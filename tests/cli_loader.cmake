# Bad input to the scene loader found by fuzzing it (fuzz/, scripts/fuzz.sh): each fails with exit code 2, a
# message naming the key and what would be valid, and nothing written. Uses rivulet_cli_error of cli.cmake,
# included before this file.
rivulet_cli_error(spacing_too_fine_to_count
                  "particle_spacing: 1e-300 m makes more particles than can be counted; the limit is max_particles"
                  run dam_break_2d --set particle_spacing=1e-300)
