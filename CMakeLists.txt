cmake_minimum_required(VERSION 3.20)
project(vdwgran VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(VDWGRAN_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(VDWGRAN_NATIVE "Tune for this CPU (-march=native): results may differ across machines" OFF)

# Bit-exact results: no fused multiply-add contraction, no fast-math.
# -fno-math-errno only drops the errno write of sqrt(negative): it changes no result.
# -fno-trapping-math lets the compiler evaluate both sides of a select (floating-point traps
# are never enabled here), which the vectorised pair loop needs: it changes no result either
# (the golden hash and the pinned smoke-scale hashes are those of builds without it).
set(VDWGRAN_FP_FLAGS -ffp-contract=off -fno-fast-math -fno-math-errno -fno-trapping-math)
add_compile_options(${VDWGRAN_FP_FLAGS} -Wall -Wextra)
if(VDWGRAN_NATIVE)
  add_compile_options(-march=native)
endif()
if(VDWGRAN_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(GSL REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 CONFIG QUIET)

# Provenance baked into the binary: the commit and whether the tree was dirty at configure
# time are refreshed on every build by cmake/provenance.cmake.
add_custom_target(provenance_header
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR} -DOUT=${CMAKE_BINARY_DIR}/generated/build_info.hpp
          -DCXX=${CMAKE_CXX_COMPILER_ID}-${CMAKE_CXX_COMPILER_VERSION}
          "-DFLAGS=${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_RELEASE} ${VDWGRAN_FP_FLAGS}"
          -DVERSION=${PROJECT_VERSION} -DBUILD_TYPE=${CMAKE_BUILD_TYPE}
          -P ${CMAKE_SOURCE_DIR}/cmake/provenance.cmake
  BYPRODUCTS ${CMAKE_BINARY_DIR}/generated/build_info.hpp
  VERBATIM)

add_subdirectory(h5)
add_subdirectory(sim)
add_subdirectory(analysis)
add_subdirectory(export)
add_subdirectory(app)
add_subdirectory(bench)

enable_testing()
add_subdirectory(tests)
