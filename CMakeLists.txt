cmake_minimum_required(VERSION 3.20)
project(gransol VERSION 0.1.0 LANGUAGES C CXX)

# gransol: DEM granular flow coupled to per-particle heat transfer.
# Every dependency is a Debian 12 package found with find_package; see docs/dependencies.md.
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
# sqrt without errno: the code never reads errno, and with it GCC cannot vectorize the contact
# batches (dem/contact_batch.hpp) because each sqrt might write memory. Results are unchanged.
add_compile_options(-fno-math-errno)
# No floating-point traps: the code never enables FP exceptions (no feenableexcept), so an
# operation whose result a select then discards may be computed anyway. Without this, GCC will not
# if-convert the contact batches' selects (`c > 0 ? a * b : 0`) without AVX-512's masked operations,
# and on an AVX2-only machine (AMD EPYC Zen 3) left contact_batch.hpp wholly scalar: "not vectorized:
# control flow in loop", no vsqrtpd in system.o (docs/performance.md, session 27). IEEE results of
# every operation are unchanged; only which lanes are computed changes.
add_compile_options(-fno-trapping-math)
# The contact batches use the machine's widest vector units (AVX2/AVX-512 on the CI kind) when
# built for the build machine itself; switch off for a binary that must run on older x86-64.
option(GRANSOL_NATIVE "Compile for the build machine's instruction set (-march=native)" ON)
if(GRANSOL_NATIVE)
  include(CheckCXXCompilerFlag)
  check_cxx_compiler_flag("-march=native" GRANSOL_HAS_MARCH_NATIVE)
  if(GRANSOL_HAS_MARCH_NATIVE)
    add_compile_options(-march=native)
  endif()
endif()

option(GRANSOL_SANITIZE "Build with AddressSanitizer + UBSan" OFF)
if(GRANSOL_FUZZ_INSTRUMENT)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(GRANSOL_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(SUNDIALS REQUIRED)
find_package(Catch2 2 REQUIRED)
find_package(CLI11 QUIET)
find_package(Git QUIET)

# The revision recorded in each run's metadata, refreshed at every build (cmake/git_revision.cmake).
set(GRANSOL_GENERATED_DIR ${CMAKE_BINARY_DIR}/generated)
set(GRANSOL_GIT_HEADER ${GRANSOL_GENERATED_DIR}/git_revision.hpp)
add_custom_target(gransol_git_revision
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR} -DOUT=${GRANSOL_GIT_HEADER} -DGIT=${GIT_EXECUTABLE}
          -P ${CMAKE_SOURCE_DIR}/cmake/git_revision.cmake
  BYPRODUCTS ${GRANSOL_GIT_HEADER}
  COMMENT "git revision")

add_compile_options(-Wall -Wextra -Wno-unused-parameter)

add_subdirectory(materials)
add_subdirectory(dem)
add_subdirectory(thermal)
add_subdirectory(coupling)
add_subdirectory(io)
add_subdirectory(analysis)
add_subdirectory(app)

enable_testing()
add_subdirectory(tests)

# libFuzzer targets for the case reader and the observation reader (scripts/fuzz.sh configures this with clang).
option(GRANSOL_FUZZ "Build the libFuzzer targets (clang only)" OFF)
if(GRANSOL_FUZZ)
  add_executable(fuzz_case tests/fuzz/fuzz_case.cpp)
  target_link_libraries(fuzz_case PRIVATE gransol_app)
  target_link_options(fuzz_case PRIVATE -fsanitize=fuzzer)
  add_executable(fuzz_observations tests/fuzz/fuzz_observations.cpp)
  target_link_libraries(fuzz_observations PRIVATE gransol_analysis)
  target_link_options(fuzz_observations PRIVATE -fsanitize=fuzzer)
endif()
