cmake_minimum_required(VERSION 3.18...3.30)
project(geodesia LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(Python 3.11 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(nanobind CONFIG REQUIRED)
find_package(Threads REQUIRED)

nanobind_add_module(_core NB_STATIC src/cpp/bindings.cpp src/cpp/bindings_paths.cpp src/cpp/bindings_mesh.cpp src/cpp/bindings_filters.cpp src/cpp/bindings_shapes.cpp src/cpp/bindings_raster.cpp src/cpp/bindings_coder.cpp src/cpp/bindings_relocate.cpp)
target_include_directories(_core PRIVATE src/cpp)
target_link_libraries(_core PRIVATE Threads::Threads)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  # -O3 without -ffast-math: the solvers rely on IEEE inf/NaN semantics.
  target_compile_options(_core PRIVATE -O3 -fno-math-errno -Wall -Wextra)
  # The vesselness terms' selects vectorise only if FP compares may be assumed not to trap
  # (tube_terms3.hpp); no result changes.
  set_source_files_properties(src/cpp/bindings_filters.cpp PROPERTIES COMPILE_OPTIONS -fno-trapping-math)
endif()

install(TARGETS _core LIBRARY DESTINATION geodesia)
install(DIRECTORY sample_data/ DESTINATION geodesia/sample_data)
