# A real Slurm job array on this machine (tests/slurm/test_slurm.sh): in the default run when
# slurm-wlm and munge are installed (.ci/setup installs them) and ctest runs as root; it
# skips (77) otherwise. ctest -L slurm runs it alone.
add_test(NAME slurm.array COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_slurm.sh)
set_tests_properties(slurm.array PROPERTIES LABELS slurm TIMEOUT 600 SKIP_RETURN_CODE 77
  ENVIRONMENT "VOXWARP=$<TARGET_FILE:voxwarp>;VW_REF=$<TARGET_FILE:vw_ref>;VW_SRC=${PROJECT_SOURCE_DIR};VW_SCRATCH=${CMAKE_CURRENT_BINARY_DIR}/array")
