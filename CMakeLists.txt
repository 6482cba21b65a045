cmake_minimum_required(VERSION 3.25)
project(gpm VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Release, RelWithDebInfo, Debug or Asan" FORCE)
endif()

# Asan: AddressSanitizer + UndefinedBehaviorSanitizer, optimised enough to run the suite; -g1
# (line tables) is all a sanitizer report needs and compiles ~25 % faster than -g.
set(CMAKE_CXX_FLAGS_ASAN "-O1 -g1 -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined")
set(CMAKE_C_FLAGS_ASAN "${CMAKE_CXX_FLAGS_ASAN}")
# --as-needed again after the sanitizer runtime (gcc's driver turns it off for libasan, and
# clang's does not turn it on): without it a test binary records every library it was linked
# with as needed, OpenImageIO's ~260 included, and an instrumented process spends 0.7 s loading
# them before its first test (13 libraries and 0.03 s with it).
set(CMAKE_EXE_LINKER_FLAGS_ASAN "-fsanitize=address,undefined -Wl,--as-needed")
set(CMAKE_SHARED_LINKER_FLAGS_ASAN "-fsanitize=address,undefined -Wl,--as-needed")
set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DNDEBUG")

# gold links the test binaries three to four times as fast as the default bfd linker (an ASan
# test binary: 1.0 s against 3.6 s), and binutils ships it wherever gcc is installed. Not with
# clang: gold warns on every symbol of clang's ASan runtime it cannot export.
find_program(GPM_GOLD_LINKER ld.gold)
if(GPM_GOLD_LINKER AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  add_link_options(-fuse-ld=gold)
endif()

add_compile_options(-Wall -Wextra -Wno-unused-parameter)
# CI's Release stage (scripts/test.sh) builds with warnings as errors; -Wshadow and -Wconversion
# are not on yet (docs/robustness.md says what they still find).
option(GPM_WERROR "Treat compiler warnings as errors" OFF)
if(GPM_WERROR)
  add_compile_options(-Werror)
endif()
# Unity builds (-DCMAKE_UNITY_BUILD=ON, as scripts/test.sh and scripts/install.sh build): eight
# sources per translation unit, about four times faster from a clean tree (the heavy headers are
# parsed once per batch). A source's anonymous-namespace types then sit in an included file,
# which gcc's -Wsubobject-linkage (meant for headers) flags; not a defect in a unity batch.
if(CMAKE_UNITY_BUILD AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  add_compile_options(-Wno-subobject-linkage)
endif()

find_package(PkgConfig REQUIRED)
find_package(embree 3 REQUIRED)
find_package(OpenMesh REQUIRED)
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
find_package(yaml-cpp REQUIRED)
find_package(spdlog REQUIRED)
find_package(TBB REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(Threads REQUIRED)

option(GPM_BUILD_TESTS "Build the test suite" ON)
option(GPM_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
# OFF builds the libraries and tests without the `gpm` binary: the sanitizer stage of CI skips the
# tests that drive it (scripts/test.sh), and the binary is a tenth of that build.
option(GPM_BUILD_CLI "Build the gpm binary" ON)

add_subdirectory(core)
add_subdirectory(scenedesc)
add_subdirectory(sceneformat)
add_subdirectory(engine)
add_subdirectory(experiments)
add_subdirectory(jobs)
add_subdirectory(server)
if(GPM_BUILD_CLI)
  add_subdirectory(cli)
endif()

if(GPM_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(GPM_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(benchmarks)
endif()
