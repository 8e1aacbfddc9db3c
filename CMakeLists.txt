cmake_minimum_required(VERSION 3.18)
project(voxwarp VERSION 0.1.0 LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# Everything may end up in the shared libvoxwarp, which exports only what voxwarp.h
# declares VOXWARP_API: the C code is compiled with hidden visibility, and the linker's
# version script src/lib/voxwarp.map keeps the C++ volume layer's symbols local too. (The
# C++ code is not compiled hidden: OpenVDB's classes carry default visibility, and hiding
# their inline members but not their static data splits OpenVDB's registries in two: the
# command crashed in openvdb::initialize.)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_C_VISIBILITY_PRESET hidden)
include(GNUInstallDirs)

option(VOXWARP_WERROR "Treat warnings as errors" OFF)
option(VOXWARP_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(VOXWARP_TSAN "Build with ThreadSanitizer" OFF)
option(VOXWARP_FUZZ "Build libFuzzer targets (clang)" OFF)

add_compile_options(-Wall -Wextra)
add_compile_definitions(_POSIX_C_SOURCE=200809L)
# Error messages and JSON paths are cut at a fixed length on purpose.
add_compile_options($<$<AND:$<COMPILE_LANGUAGE:C>,$<C_COMPILER_ID:GNU>>:-Wno-format-truncation>)
if(VOXWARP_WERROR)
  add_compile_options(-Werror)
endif()
if(VOXWARP_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  # gcc's -fsanitize=undefined leaves out float-cast-overflow (clang's includes it): the C
  # engine casts positions to voxel indices, where a NaN or huge value must never reach
  add_compile_options($<$<COMPILE_LANGUAGE:C>:-fsanitize=float-cast-overflow>
                      $<$<COMPILE_LANGUAGE:C>:-fno-sanitize-recover=float-cast-overflow>)
  add_link_options(-fsanitize=address,undefined)
endif()
if(VOXWARP_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

find_package(Threads REQUIRED)
find_package(TBB CONFIG REQUIRED)
find_package(OpenEXR CONFIG REQUIRED)
find_library(OPENVDB_LIBRARY openvdb REQUIRED)
find_path(OPENVDB_INCLUDE_DIR openvdb/openvdb.h REQUIRED)
find_path(NANOVDB_INCLUDE_DIR nanovdb/PNanoVDB.h REQUIRED)
find_library(JANSSON_LIBRARY jansson REQUIRED)
find_path(JANSSON_INCLUDE_DIR jansson.h REQUIRED)
find_library(MATH_LIBRARY m REQUIRED)

# ---- volume/: the only C++ of the engine, behind vw_volume.h -------------------------
file(GLOB VOLUME_SOURCES CONFIGURE_DEPENDS volume/*.cpp)
add_library(vw_volume STATIC ${VOLUME_SOURCES})
target_include_directories(vw_volume PUBLIC volume ${OPENVDB_INCLUDE_DIR} ${NANOVDB_INCLUDE_DIR})
# OpenVDB 10's headers trip -Wextra in places we do not own.
target_compile_options(vw_volume PRIVATE -Wno-deprecated-declarations)
# NanoVDB's conversion runs its loops on TBB's thread pool; without this it starts new
# std::threads for every loop of every grid it converts (a dozen per opened grid).
target_compile_definitions(vw_volume PRIVATE NANOVDB_USE_TBB)
target_link_libraries(vw_volume PUBLIC ${OPENVDB_LIBRARY} TBB::tbb OpenEXR::OpenEXR Threads::Threads)

# ---- the C engine: one library per layer ---------------------------------------------
#   core (libm) <- warps (core, jansson) <- scene (warps, core, jansson)
#   volume (C++, OpenVDB) ; engine (core, volume, scene*) ; sequence (engine, scene)
#   preview (volume, engine*) ; lib (the public API over them all) ; cli (lib and the rest)
# A layer sees only its own headers and those of the layers it links: its include root
# build/layers/NAME/ holds one link, NAME -> src/NAME, so that e.g. #include "scene/scene.h"
# in src/core fails to compile. (* These two contradict the intended layering and are kept
# as they are in the code: engine/warp.h takes a vw_scene and builds its stack per group,
# preview_render.c reads grids through engine/nano_reader.h. notes-14.md reports them.)
add_library(vw_jansson INTERFACE)
target_include_directories(vw_jansson INTERFACE ${JANSSON_INCLUDE_DIR})
target_link_libraries(vw_jansson INTERFACE ${JANSSON_LIBRARY})
add_library(vw_version INTERFACE)
target_compile_definitions(vw_version INTERFACE VOXWARP_VERSION="${PROJECT_VERSION}")
set(VW_LAYERS "")
function(vw_layer name kind)
  file(GLOB srcs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/${name}/*.c)
  set(root ${PROJECT_BINARY_DIR}/layers/${name})
  file(MAKE_DIRECTORY ${root})
  file(CREATE_LINK ${PROJECT_SOURCE_DIR}/src/${name} ${root}/${name} SYMBOLIC)
  add_library(vw_${name} ${kind} ${srcs})
  target_include_directories(vw_${name} PUBLIC ${root})
  target_link_libraries(vw_${name} PUBLIC ${ARGN})
  set(VW_LAYERS ${VW_LAYERS} vw_${name} PARENT_SCOPE)
endfunction()
vw_layer(core STATIC ${MATH_LIBRARY} Threads::Threads)
vw_layer(warps STATIC vw_core vw_jansson)
# the field warp reads its map through the volume layer; PRIVATE, so the scene layer above
# still cannot include vw_volume.h
target_link_libraries(vw_warps PRIVATE vw_volume)
add_subdirectory(src/cage) # tetrahedral cages for the warps layer (TetGen optional)
vw_layer(scene STATIC vw_warps vw_core vw_jansson)
vw_layer(engine STATIC vw_core vw_volume vw_scene Threads::Threads)
vw_layer(sequence STATIC vw_engine vw_scene vw_warps)
vw_layer(preview STATIC vw_volume vw_engine OpenEXR::OpenEXRCore vw_version)
# src/lib/: the public API (include/voxwarp.h) and the file-to-file pipeline; OBJECT, so
# that the same objects make libvoxwarp.so and the static copy the command links.
add_library(vw_lib_deps INTERFACE)
target_link_libraries(vw_lib_deps INTERFACE vw_engine vw_scene vw_preview vw_sequence vw_volume
                      vw_jansson vw_version)
vw_layer(lib OBJECT vw_lib_deps)
target_include_directories(vw_lib PUBLIC include)
set(VW_LAYERS ${VW_LAYERS} vw_volume)
# Everything, for the unit tests, benchmarks and fuzz targets (they test the layers inside).
add_library(voxwarp_core INTERFACE)
target_link_libraries(voxwarp_core INTERFACE vw_lib_static vw_sequence vw_preview vw_engine
                      vw_scene vw_warps vw_core vw_volume)

# ---- src/lib/: the library's own layer (public API voxwarp.h, the file-to-file pipeline) --
add_library(vw_lib_static STATIC $<TARGET_OBJECTS:vw_lib>)
target_include_directories(vw_lib_static PUBLIC include ${PROJECT_BINARY_DIR}/layers/lib)
target_link_libraries(vw_lib_static PUBLIC vw_lib_deps)

# libvoxwarp.so.MAJOR: the same objects, only the voxwarp_* symbols exported.
add_library(voxwarp_shared SHARED $<TARGET_OBJECTS:vw_lib>)
target_link_libraries(voxwarp_shared PRIVATE vw_lib_deps)
target_include_directories(voxwarp_shared INTERFACE $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_options(voxwarp_shared PRIVATE
                    -Wl,--version-script=${PROJECT_SOURCE_DIR}/src/lib/voxwarp.map)
if(NOT (VOXWARP_SANITIZE OR VOXWARP_TSAN OR VOXWARP_FUZZ)) # sanitizer runtimes come with the program
  target_link_options(voxwarp_shared PRIVATE -Wl,--no-undefined)
endif()
set_target_properties(voxwarp_shared PROPERTIES
  OUTPUT_NAME voxwarp EXPORT_NAME voxwarp LINKER_LANGUAGE CXX
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
  LINK_DEPENDS ${PROJECT_SOURCE_DIR}/src/lib/voxwarp.map)
add_library(voxwarp::voxwarp ALIAS voxwarp_shared)

# voxwarp.h spells the version out for the preprocessor: it must be the project's.
file(STRINGS include/voxwarp.h vw_version_lines REGEX "#define VOXWARP_VERSION_(MAJOR|MINOR|PATCH) ")
string(REGEX REPLACE "[^0-9;]*([0-9]+)[^;]*" "\\1" vw_header_version "${vw_version_lines}")
string(REPLACE ";" "." vw_header_version "${vw_header_version}")
if(NOT vw_header_version STREQUAL PROJECT_VERSION)
  message(FATAL_ERROR "include/voxwarp.h says ${vw_header_version}, the project ${PROJECT_VERSION}")
endif()

file(GLOB CLI_SOURCES CONFIGURE_DEPENDS src/cli/*.c)
add_executable(voxwarp ${CLI_SOURCES})
file(MAKE_DIRECTORY ${PROJECT_BINARY_DIR}/layers/cli)
file(CREATE_LINK ${PROJECT_SOURCE_DIR}/src/cli ${PROJECT_BINARY_DIR}/layers/cli/cli SYMBOLIC)
target_include_directories(voxwarp PRIVATE ${PROJECT_BINARY_DIR}/layers/cli)
target_link_libraries(voxwarp PRIVATE vw_lib_static vw_sequence vw_preview vw_engine vw_scene
                      vw_warps vw_core vw_version)
set_target_properties(voxwarp PROPERTIES LINKER_LANGUAGE CXX)

# ---- install: cmake --install BUILD --prefix PREFIX (docs/library.md) -----------------
set(VW_PYTHON_DIR lib/python3/dist-packages CACHE STRING "where the Python module is installed")
install(TARGETS voxwarp RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS voxwarp_shared EXPORT voxwarpTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES include/voxwarp.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
# relocatable: pkg-config finds the prefix from where the .pc file lies
file(RELATIVE_PATH VW_PC_TO_PREFIX /prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig /prefix)
configure_file(src/lib/voxwarp.pc.in voxwarp.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/voxwarp.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
include(CMakePackageConfigHelpers)
set(VW_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/voxwarp)
install(EXPORT voxwarpTargets NAMESPACE voxwarp:: DESTINATION ${VW_CMAKE_DIR})
configure_package_config_file(src/lib/voxwarpConfig.cmake.in voxwarpConfig.cmake
                              INSTALL_DESTINATION ${VW_CMAKE_DIR})
write_basic_package_version_file(voxwarpConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/voxwarpConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/voxwarpConfigVersion.cmake DESTINATION ${VW_CMAKE_DIR})
# The Python module finds the library relative to itself.
file(RELATIVE_PATH VW_PYTHON_TO_LIB /prefix/${VW_PYTHON_DIR}/voxwarp /prefix/${CMAKE_INSTALL_LIBDIR})
configure_file(python/voxwarp/_location.py.in python/voxwarp/_location.py @ONLY)
install(FILES python/voxwarp/__init__.py ${CMAKE_CURRENT_BINARY_DIR}/python/voxwarp/_location.py
        DESTINATION ${VW_PYTHON_DIR}/voxwarp)

enable_testing()
add_subdirectory(tests)
