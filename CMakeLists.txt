cmake_minimum_required(VERSION 3.25)
project(zipfab VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(ZIPFAB_WERROR "Treat warnings as errors" OFF)
add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor)
if(ZIPFAB_WERROR)
  add_compile_options(-Werror)
endif()

# A sanitizer build (CI runs every test under it): -DZIPFAB_SANITIZE=address,undefined.
set(ZIPFAB_SANITIZE "" CACHE STRING "Sanitizers to build with (-fsanitize=...), e.g. address,undefined")
if(ZIPFAB_SANITIZE)
  add_compile_options(-fsanitize=${ZIPFAB_SANITIZE} -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${ZIPFAB_SANITIZE})
endif()
# The libFuzzer targets under tests/fuzz/ (clang only): every library gets coverage
# instrumentation, and each target links libFuzzer's main.
option(ZIPFAB_FUZZ "Build the libFuzzer targets (tests/fuzz/, needs clang)" OFF)
if(ZIPFAB_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "ZIPFAB_FUZZ needs clang (CXX=clang++), not ${CMAKE_CXX_COMPILER_ID}")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

find_package(PkgConfig REQUIRED)
pkg_check_modules(CLIPPER REQUIRED IMPORTED_TARGET polyclipping)
pkg_check_modules(SERIALPORT REQUIRED IMPORTED_TARGET libserialport)
# 3MF parts (geometry/three_mf_reader): lib3mf reads them, libzip mends a package lib3mf refuses
# (a relationship to a part that is not there). lib3MF.pc names -lzip, which libzip-dev provides.
pkg_check_modules(LIB3MF REQUIRED IMPORTED_TARGET lib3MF)
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)
find_package(spdlog REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Boost REQUIRED)
find_package(GTest REQUIRED)
find_package(CGAL REQUIRED)                  # CGAL::CGAL, only in geometry/cgal/ (see there)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)  # Eigen3::Eigen; NO_MODULE: not CGAL's FindEigen3

# Headers are included from the repository root: #include "geometry/slicer.hpp". A library does
# not see the whole root, though: each layer sees it through a view of its own,
# build/layers/LAYER/, which links only its folder and those of the layers below it. An include
# that points upward (geometry/ including daemon/) then fails to compile. tests/ and bench/ see
# the root; tests/layering_check.py names an upward include by file and line, and also keeps
# CGAL inside geometry/cgal/.
set(ZIPFAB_LAYERS core profiles geometry printer output daemon tools)
function(zipfab_layer_view target layer)
  list(FIND ZIPFAB_LAYERS ${layer} rank)
  if(rank LESS 0)
    message(FATAL_ERROR "zipfab_layer_view(${target}): ${layer} is not one of ${ZIPFAB_LAYERS}")
  endif()
  set(view ${CMAKE_BINARY_DIR}/layers/${layer})
  foreach(index RANGE ${rank})
    list(GET ZIPFAB_LAYERS ${index} below)
    if(NOT IS_SYMLINK ${view}/${below})
      file(MAKE_DIRECTORY ${view})
      file(CREATE_LINK ${CMAKE_SOURCE_DIR}/${below} ${view}/${below} SYMBOLIC)
    endif()
  endforeach()
  target_include_directories(${target} PRIVATE ${view})
endfunction()

add_subdirectory(core)
add_subdirectory(profiles)
add_subdirectory(geometry)
add_subdirectory(printer)
add_subdirectory(output)
add_subdirectory(daemon)
add_subdirectory(tools)
add_subdirectory(bench)

enable_testing()
add_subdirectory(tests)
