cmake_minimum_required(VERSION 3.20)
project(mien VERSION 0.1.0 LANGUAGES CXX)

# mien: annotated speech -> rules -> facial actions -> muscles -> springs -> wrinkled skin -> EXR.
# One library per stage (anim, surface, render, scenes), the `mien` program wires them together.

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

option(MIEN_WERROR "Treat warnings as errors" OFF)
add_compile_options(-Wall -Wextra -Wpedantic -Wno-unused-parameter)
# GCC 12 reports false -Wrestrict positives inside std::string concatenation at -O2/-O3 (GCC bug 105329).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  add_compile_options(-Wno-restrict)
endif()
if(MIEN_WERROR)
  add_compile_options(-Werror)
endif()

# -DMIEN_SANITIZE=address,undefined builds everything (libraries, tests, the mien binary) with
# those sanitizers, with any compiler (gcc too). Any report fails the test: UBSan does not
# recover, ASan's leak checker is on. (CI's sanitizer build is the clang one of MIEN_FUZZ below.)
set(MIEN_SANITIZE "" CACHE STRING "Comma-separated -fsanitize= list, e.g. address,undefined")
if(MIEN_SANITIZE)
  add_compile_options(-fsanitize=${MIEN_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${MIEN_SANITIZE})
  add_compile_definitions(MIEN_SANITIZED=1)
endif()

# -DMIEN_FUZZ=ON (clang only) builds everything (libraries, tests, the mien binary) with ASan and
# UBSan and instruments it for libFuzzer's coverage, and adds the libFuzzer target tests/fuzz
# (mien_fuzz). scripts/test builds this once into build-sanitize/, runs the suite there, then
# scripts/fuzz runs every format's parser from the same build for a bounded time.
option(MIEN_FUZZ "Build the libFuzzer targets (clang only)" OFF)
if(MIEN_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "MIEN_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
  add_compile_definitions(MIEN_SANITIZED=1)
endif()

include(GNUInstallDirs)

# --- Dependencies (Debian bookworm packages; see ../shared reference notes in the README) ---
find_package(embree 3 REQUIRED)
find_package(OpenEXR 3 REQUIRED)
find_package(Imath REQUIRED)
find_package(TBB REQUIRED)
find_package(glm REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(PNG REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
# OpenColorIO's CMake config is broken on Debian: use pkg-config.
pkg_check_modules(OCIO REQUIRED IMPORTED_TARGET OpenColorIO)
# OpenSubdiv's CMake config names a static libosdCPU.a that Debian does not ship.
find_path(OSD_INCLUDE_DIR opensubdiv/far/topologyRefiner.h REQUIRED)
find_library(OSD_CPU_LIBRARY osdCPU REQUIRED)
add_library(OpenSubdiv::osdCPU UNKNOWN IMPORTED)
set_target_properties(OpenSubdiv::osdCPU PROPERTIES
  IMPORTED_LOCATION "${OSD_CPU_LIBRARY}"
  INTERFACE_INCLUDE_DIRECTORIES "${OSD_INCLUDE_DIR}")

# Data files (rules, tables, profiles, OCIO config, default scenes) are found at run time:
# $MIEN_DATA, else <prefix>/share/mien next to the installed binary, else the source tree.
set(MIEN_INSTALL_DATADIR "${CMAKE_INSTALL_DATADIR}/mien")

enable_testing()
find_package(GTest REQUIRED)
include(GoogleTest)

# mien_add_stage(NAME DIR DEPS...) builds DIR/*.cpp (not *_test.cpp) into the library mien_NAME and
# DIR/*_test.cpp into the test executable NAME_tests, registered with CTest.
function(mien_add_stage name)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  file(GLOB srcs CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
  file(GLOB tests CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp")
  if(tests)
    list(REMOVE_ITEM srcs ${tests})
  endif()
  if(srcs)
    add_library(mien_${name} STATIC ${srcs})
    target_include_directories(mien_${name} PUBLIC "${PROJECT_SOURCE_DIR}")
    target_link_libraries(mien_${name} PUBLIC ${ARG_DEPS})
  else()
    add_library(mien_${name} INTERFACE)
    target_include_directories(mien_${name} INTERFACE "${PROJECT_SOURCE_DIR}")
    target_link_libraries(mien_${name} INTERFACE ${ARG_DEPS})
  endif()
  if(tests)
    add_executable(${name}_tests ${tests})
    target_link_libraries(${name}_tests PRIVATE mien_${name} GTest::gtest_main GTest::gmock)
    target_compile_definitions(${name}_tests PRIVATE
      MIEN_SOURCE_DIR="${PROJECT_SOURCE_DIR}" MIEN_BINARY_DIR="${PROJECT_BINARY_DIR}")
    gtest_discover_tests(${name}_tests
      WORKING_DIRECTORY "${PROJECT_BINARY_DIR}"
      PROPERTIES ENVIRONMENT "MIEN_DATA=${PROJECT_SOURCE_DIR}/scenes"
      DISCOVERY_TIMEOUT 60)
  endif()
endfunction()

add_subdirectory(core)
add_subdirectory(anim)
add_subdirectory(surface)
add_subdirectory(scenes)
add_subdirectory(render)
add_subdirectory(cmd)
add_subdirectory(tests)
if(MIEN_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
