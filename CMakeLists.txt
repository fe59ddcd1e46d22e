cmake_minimum_required(VERSION 3.22)
project(tetrast VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# ccache (installed by scripts/install-deps.sh) shares object files between build trees and
# between runs: the sanitizer and release builds of an unchanged file are compiled once.
find_program(TETRAST_CCACHE ccache)
if(TETRAST_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  # base_dir: absolute paths below the checkout's parent become relative in the cache key.
  get_filename_component(_tetrast_parent "${CMAKE_CURRENT_SOURCE_DIR}/.." ABSOLUTE)
  set(CMAKE_C_COMPILER_LAUNCHER env CCACHE_BASEDIR=${_tetrast_parent} CCACHE_NOHASHDIR=1 ${TETRAST_CCACHE})
  set(CMAKE_CXX_COMPILER_LAUNCHER env CCACHE_BASEDIR=${_tetrast_parent} CCACHE_NOHASHDIR=1 ${TETRAST_CCACHE})
endif()

option(TETRAST_WERROR "Treat warnings as errors" OFF)
option(TETRAST_BUILD_TESTS "Build the GoogleTest suites" ON)
option(TETRAST_BUILD_BENCH "Build the Google Benchmark units" ON)
option(TETRAST_FUZZ "Build the libFuzzer targets (clang; see the fuzz preset)" OFF)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(TetrastWarnings)
include(TetrastDependencies)
include(TetrastModule)
include(TetrastResources)

set(TETRAST_SOURCE_DIR "${CMAKE_CURRENT_SOURCE_DIR}")
# The source folder reaches only the tests and benchmarks that use it (an interface target),
# so the libraries' compile lines do not depend on where the checkout is and ccache shares
# their objects between checkouts.
add_library(tetrast_paths INTERFACE)
target_compile_definitions(tetrast_paths INTERFACE TETRAST_SOURCE_DIR="${TETRAST_SOURCE_DIR}"
  TETRAST_IMAGEIO_MODULE="$<TARGET_FILE:tetrast_imageio>")

# Modules: dependencies run one way (docs/architecture.md §1).
tetrast_module(core      EXCLUDE imageio PUBLIC_DEPS glm::glm TBB::tbb nlohmann_json::nlohmann_json fmt::fmt ${CMAKE_DL_LIBS})
# Image codecs: OpenImageIO (and the ~250 shared libraries it pulls in) sit behind a small
# shared module that core/image.cpp loads with dlopen on the first image read or write, so
# commands that touch no image start without loading them (core/imageio/image_io_module.h).
# It is built next to the tetrast binary, where image.cpp looks first; every program linking
# core also gets that folder in its run path (the test binaries live one folder down).
add_library(tetrast_imageio MODULE core/imageio/oiio_module.cpp)
target_include_directories(tetrast_imageio PRIVATE ${CMAKE_SOURCE_DIR})
target_link_libraries(tetrast_imageio PRIVATE OpenImageIO::OpenImageIO tetrast_warnings)
set_target_properties(tetrast_imageio PROPERTIES PREFIX "lib" OUTPUT_NAME tetrast_imageio
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR} CXX_VISIBILITY_PRESET hidden)
add_dependencies(tetrast_core tetrast_imageio)
target_link_options(tetrast_core INTERFACE "LINKER:-rpath,${CMAKE_BINARY_DIR}")
tetrast_module(raster    PUBLIC_DEPS tetrast::core)
tetrast_module(pipeline  PUBLIC_DEPS tetrast::raster)
tetrast_module(sort      PUBLIC_DEPS tetrast::core)
tetrast_module(tetra     PUBLIC_DEPS tetrast::pipeline tetrast::sort PRIVATE_DEPS TetGen::TetGen)
tetrast_embed_programs(tetrast_tetra tetra/programs)
tetrast_module(reference PUBLIC_DEPS tetrast::core PRIVATE_DEPS embree)

# The scene / experiment loader is an apps/ library reused by tests and benchmarks.
tetrast_module(scene DIR apps/scene PUBLIC_DEPS tetrast::tetra tetrast::reference)
# The data root's default, the repository's data/ (apps/scene/data_root.h: scene paths
# "data:REL"; $TETRAST_DATA overrides it at run time). Defined for that one file only.
set_source_files_properties(apps/scene/data_root.cpp PROPERTIES
  COMPILE_DEFINITIONS "TETRAST_REPO_DATA=\"${CMAKE_CURRENT_SOURCE_DIR}/data\"")

file(GLOB TETRAST_CLI_SOURCES CONFIGURE_DEPENDS apps/tetrast/*.cpp)
add_executable(tetrast ${TETRAST_CLI_SOURCES})
target_link_libraries(tetrast PRIVATE tetrast::scene CLI11::CLI11 tetrast_warnings)

if(TETRAST_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(TETRAST_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(TETRAST_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
