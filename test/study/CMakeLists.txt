trailpatch_add_test(study_test
  SRCS measures_test.cc experiment_display_test.cc
  DEPS trailpatch_study trailpatch_io)

# End to end on datasets/synth_ci.json through the CLI. The report's scene renders with VTK's
# X11/GLX backend, so like report_scene_test the whole binary runs as one ctest entry inside
# `xvfb-run -a` (a free server number; 24-bit screen). It fails, never skips, without a display.
add_executable(study_experiment_test experiment_test.cc)
target_link_libraries(study_experiment_test PRIVATE trailpatch_sensor trailpatch_util trailpatch_test_main)
trailpatch_set_warnings(study_experiment_test)
set_target_properties(study_experiment_test PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/test)
add_dependencies(study_experiment_test trailpatch)
add_test(NAME study_experiment_test
  COMMAND xvfb-run -a -s "-screen 0 1280x1024x24" $<TARGET_FILE:study_experiment_test>
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(study_experiment_test PROPERTIES
  ENVIRONMENT "TRAILPATCH_BIN=${PROJECT_BINARY_DIR}/bin"
  TIMEOUT 600)

# `trailpatch check` against reports/baseline (CLI; experiments with the scene off).
trailpatch_add_test(study_check_test
  SRCS check_test.cc
  DEPS trailpatch_util)
add_dependencies(study_check_test trailpatch)

# `trailpatch accuracy`: known answers on a small noise-free synthetic trail (library), and the
# command end to end with its one-line errors.
trailpatch_add_test(study_accuracy_test
  SRCS accuracy_test.cc
  DEPS trailpatch_study trailpatch_io)
trailpatch_add_test(study_cli_accuracy_test
  SRCS cli_accuracy_test.cc
  DEPS trailpatch_util)
add_dependencies(study_cli_accuracy_test trailpatch)

# The experiment in stages and shards (study/shards.h): joined outputs byte-identical to one
# machine's for N = 1, 2, 7; requeued shards redo only what was lost; the one-line errors.
trailpatch_add_test(study_shards_test
  SRCS shards_test.cc
  DEPS trailpatch_study trailpatch_io)

# `experiment --slurm`: the generated batch scripts and sbatch commands (library, known answers).
trailpatch_add_test(study_slurm_test
  SRCS slurm_test.cc
  DEPS trailpatch_study trailpatch_util)

# `experiment --slurm --submit` on a real one-node Slurm cluster (test/slurm/cluster.sh): the
# joined outputs against a one-machine run, and a resubmission that reruns only a lost piece.
add_test(NAME slurm_experiment
  COMMAND ${PROJECT_SOURCE_DIR}/test/slurm/slurm_experiment_test.sh ${PROJECT_BINARY_DIR}/bin)
set_tests_properties(slurm_experiment PROPERTIES TIMEOUT 900 RUN_SERIAL TRUE)
