cmake_minimum_required(VERSION 3.25)
project(mpm_service VERSION 0.1.0 LANGUAGES CXX)

option(MPM_BUILD_SERVER "Build the daemon and its libraries" ON)
option(MPM_BUILD_CLIENT "Build the command-line client" ON)
option(MPM_BUILD_TESTS "Build the tests" ON)
option(MPM_BUILD_BENCH "Build the benchmark programs" ON)
option(MPM_NATIVE "Optimise for this machine's CPU (-march=native); not for images" OFF)
option(MPM_DOUBLE "Build the engine in double precision (reference runs)" OFF)
option(MPM_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; scripts/fuzz.sh)" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)

# Warnings and precision for every target of ours.
add_library(mpm_options INTERFACE)
target_compile_options(mpm_options INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wno-sign-compare)
if(MPM_NATIVE)
  target_compile_options(mpm_options INTERFACE -march=native)
endif()
if(MPM_DOUBLE)
  target_compile_definitions(mpm_options INTERFACE MPM_DOUBLE)
endif()

# Sanitizer trees (scripts/test.sh --sanitize): every target, generated code included, is
# built with MPM_SANITIZE=address (ASan + UBSan, any undefined behaviour aborts) or thread
# (TSan). TSan needs clang: clang's OpenMP runtime (libomp) reports its barriers and locks to
# TSan through its Archer tool, while GCC's libgomp is not instrumented and every OpenMP
# barrier would read as a race. ASan builds with GCC too; test.sh takes clang for both (its
# ASan tree builds in about two thirds of GCC's time). tests/CMakeLists.txt gives the tests
# the runtime options and suppressions of tests/sanitizers/.
#
# The hot kernels are built once, for plain x86-64 (MPM_NO_CLONES): instrumented three times
# over with everything inlined (target_clones + flatten), transfer.cc alone took a fifth of
# the ASan tree's build.
set(MPM_SANITIZE "" CACHE STRING "Sanitizers for every target: address (ASan + UBSan) or thread (TSan)")
if(NOT MPM_SANITIZE STREQUAL "")
  add_compile_definitions(MPM_NO_CLONES)
endif()
if(MPM_SANITIZE STREQUAL "address")
  add_compile_options(-fsanitize=address,undefined,float-cast-overflow
                      -fno-sanitize-recover=undefined,float-cast-overflow -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined,float-cast-overflow)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    # GCC 12 (scripts/test.sh uses clang): its vptr check tests a lambda's closure instead of
    # `this` when a [&] lambda in a member function calls a member function pointer on a
    # member (simulation_service.cc, Act) and reports every such call; instrumented,
    # libstdc++'s std::regex warns of its own std::function members (-Wmaybe-uninitialized).
    add_compile_options(-fno-sanitize=vptr -Wno-maybe-uninitialized)
  endif()
elseif(MPM_SANITIZE STREQUAL "thread")
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "MPM_SANITIZE=thread needs clang (libomp with Archer); "
                        "configure with -DCMAKE_CXX_COMPILER=clang++-14")
  endif()
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
elseif(NOT MPM_SANITIZE STREQUAL "")
  message(FATAL_ERROR "MPM_SANITIZE must be address, thread or empty, not \"${MPM_SANITIZE}\"")
endif()

# The version, from project(VERSION) above only: mpmd and mpmctl include mpm_version.h
# (mpm::kVersion) generated into the build tree; client/python writes it for mpm_client.
configure_file(server/base/version.h.in ${PROJECT_BINARY_DIR}/generated/mpm_version.h @ONLY)
add_library(mpm_version INTERFACE)
target_include_directories(mpm_version INTERFACE ${PROJECT_BINARY_DIR}/generated)

# Fuzzing: every target of ours (generated proto code included) with ASan and UBSan (UB aborts)
# and libFuzzer's coverage hooks; tests/fuzz links the fuzzers. Line tables only (enough for
# stack traces); asserts stay on (scripts/fuzz.sh configures CMAKE_BUILD_TYPE=None).
if(MPM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "MPM_FUZZ needs clang (libFuzzer), e.g. -DCMAKE_CXX_COMPILER=clang++-14")
  endif()
  add_compile_options(-O1 -gline-tables-only -fno-omit-frame-pointer -fsanitize=address,undefined
                      -fno-sanitize-recover=undefined -fsanitize=fuzzer-no-link -D_GLIBCXX_ASSERTIONS)
  add_link_options(-fsanitize=address,undefined)
endif()

add_subdirectory(proto)
if(MPM_BUILD_SERVER)
  add_subdirectory(server)
  target_link_libraries(mpmd PRIVATE mpm_version)
endif()
if(MPM_BUILD_CLIENT)
  add_subdirectory(client/cli)
  target_link_libraries(mpmctl PRIVATE mpm_version)
  add_subdirectory(client/python)  # Python stubs (mpm_client_stubs) and mpm_client_version.py
endif()
if(MPM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(MPM_BUILD_BENCH)
  add_subdirectory(tests/bench)
endif()
if(MPM_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
