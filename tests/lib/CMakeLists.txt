# The installable library (docs/library.md) and the Python module over it (docs/python.md).
add_test(NAME lib.symbols
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_symbols.sh $<TARGET_FILE:voxwarp_shared>
                 ${PROJECT_SOURCE_DIR}/include/voxwarp.h ${PROJECT_VERSION_MAJOR})
add_test(NAME lib.install COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_install.sh)
set_tests_properties(lib.symbols lib.install PROPERTIES LABELS lib TIMEOUT 600
  ENVIRONMENT "VW_BUILD=${PROJECT_BINARY_DIR};VW_SRC=${PROJECT_SOURCE_DIR};VW_SCRATCH=${CMAKE_CURRENT_BINARY_DIR}/install;VW_REF=$<TARGET_FILE:vw_ref>")

# pytest from Debian (python3-pytest), against the build tree's library
find_program(VW_SYSTEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
add_test(NAME python.pytest
         COMMAND ${VW_SYSTEM_PYTHON} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/tests/python)
set_tests_properties(python.pytest PROPERTIES LABELS "lib;python" TIMEOUT 600
  ENVIRONMENT "PYTHONPATH=${PROJECT_SOURCE_DIR}/python;VOXWARP_LIBRARY=$<TARGET_FILE:voxwarp_shared>;VOXWARP=$<TARGET_FILE:voxwarp>;VW_REF=$<TARGET_FILE:vw_ref>;VW_SCRATCH=${CMAKE_CURRENT_BINARY_DIR}/python")

# The layering: each layer's include path, as CMake computes it (usage requirements included).
set(vw_layer_flags "")
foreach(layer core warps scene engine sequence preview lib)
  string(APPEND vw_layer_flags
         "${layer};$<JOIN:$<TARGET_PROPERTY:vw_${layer},INCLUDE_DIRECTORIES>,:>\n")
endforeach()
file(GENERATE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/layer_includes.txt CONTENT "${vw_layer_flags}")
add_test(NAME build.layers
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_layers.sh ${CMAKE_CURRENT_BINARY_DIR}/layer_includes.txt)
set_tests_properties(build.layers PROPERTIES LABELS "lib;unit" TIMEOUT 120)
