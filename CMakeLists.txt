cmake_minimum_required(VERSION 3.25)
project(kdt VERSION 0.1.0 LANGUAGES CXX)

# Options ------------------------------------------------------------------------------------
option(KDT_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
set(KDT_CUDA "AUTO" CACHE STRING "Build the CUDA tracer: ON, OFF or AUTO (when nvcc is found)")
option(KDT_FUZZ "Build the libFuzzer target for the reader (needs clang)" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

# Warnings are errors, for our code only (targets add kdt_warnings).
add_library(kdt_warnings INTERFACE)
target_compile_options(kdt_warnings INTERFACE
  $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion -Werror>
  $<$<COMPILE_LANGUAGE:CUDA>:-Werror=all-warnings -Xcompiler=-Wall,-Wextra,-Werror>)

if(KDT_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

# CUDA ----------------------------------------------------------------------------------------
set(KDT_HAVE_CUDA OFF)
if(KDT_CUDA STREQUAL "AUTO")
  include(CheckLanguage)
  check_language(CUDA)
  if(CMAKE_CUDA_COMPILER AND NOT KDT_SANITIZE)
    set(KDT_HAVE_CUDA ON)
  endif()
elseif(KDT_CUDA)
  set(KDT_HAVE_CUDA ON)
endif()
if(KDT_HAVE_CUDA)
  if(NOT DEFINED CMAKE_CUDA_ARCHITECTURES)
    set(CMAKE_CUDA_ARCHITECTURES 90)
  endif()
  enable_language(CUDA)
  # CMake 3.25 predates nvcc's C++20 support: tell it the flag.
  set(CMAKE_CUDA20_STANDARD_COMPILE_OPTION "-std=c++20")
  set(CMAKE_CUDA20_EXTENSION_COMPILE_OPTION "-std=c++20")
  set(CMAKE_CUDA_STANDARD 20)
  set(CMAKE_CUDA_FLAGS "${CMAKE_CUDA_FLAGS} --expt-relaxed-constexpr")
  find_package(CUDAToolkit REQUIRED)
endif()
message(STATUS "kdt: CUDA tracer ${KDT_HAVE_CUDA}, sanitizers ${KDT_SANITIZE}")

# Dependencies (Debian packages; scripts/install-deps installs them) ---------------------------
find_package(Threads REQUIRED)
find_package(TBB REQUIRED)
find_package(CGAL REQUIRED)
find_package(OpenMesh CONFIG REQUIRED)  # CONFIG: CGAL ships a FindOpenMesh that misses Debian's layout
find_package(glm REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Catch2 2 REQUIRED)
find_path(XXHASH_INCLUDE_DIR xxhash.h REQUIRED)
find_path(STB_INCLUDE_DIR stb_image_write.h PATH_SUFFIXES stb REQUIRED)

enable_testing()

add_subdirectory(format)
add_subdirectory(builder)
add_subdirectory(tracer)
add_subdirectory(tools)
add_subdirectory(tests)
add_subdirectory(bench)
