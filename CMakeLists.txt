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
target_link_libraries(vw_volume PUBLIC ${OPENVDB_LIBRARY} TBB::tbb OpenEXR::OpenEXR Threads::Threads)

# ---- the C engine ----------------------------------------------------------------------
file(GLOB CORE_SOURCES CONFIGURE_DEPENDS src/core/*.c src/engine/*.c src/warps/*.c src/scene/*.c
     src/preview/*.c src/sequence/*.c)
add_library(voxwarp_core STATIC ${CORE_SOURCES})
target_include_directories(voxwarp_core PUBLIC src ${NANOVDB_INCLUDE_DIR} ${JANSSON_INCLUDE_DIR})
target_compile_definitions(voxwarp_core PUBLIC VOXWARP_VERSION="${PROJECT_VERSION}")
target_link_libraries(voxwarp_core PUBLIC vw_volume OpenEXR::OpenEXRCore ${JANSSON_LIBRARY} ${MATH_LIBRARY} Threads::Threads)
add_subdirectory(src/cage) # tetrahedral cages (TetGen optional)

file(GLOB CLI_SOURCES CONFIGURE_DEPENDS src/cli/*.c)
add_executable(voxwarp ${CLI_SOURCES})
target_link_libraries(voxwarp PRIVATE voxwarp_core)
set_target_properties(voxwarp PROPERTIES LINKER_LANGUAGE CXX)

enable_testing()
add_subdirectory(tests)
