# libFuzzer targets for the scene parser, GemCad designs, the mesh loaders and the HTTP API. A separate project so
# the main build stays gcc: cmake -S fuzz -B build-fuzz -G Ninja -DCMAKE_CXX_COMPILER=clang++
# -DCMAKE_C_COMPILER=clang (scripts/fuzz.sh does this and runs every target).
cmake_minimum_required(VERSION 3.25)
project(gpm_fuzz LANGUAGES C CXX)

if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "the fuzz targets need clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
# No build type: the flags below are the whole story (asserts stay on; they are findings too).
get_filename_component(GPM_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/.. ABSOLUTE)

# Project code is instrumented for coverage and ASan/UBSan; only the executables link libFuzzer.
set(GPM_FUZZ_SAN -fsanitize=address,undefined -fno-sanitize-recover=undefined)
add_compile_options(-O1 -g1 -fno-omit-frame-pointer -fsanitize=fuzzer-no-link ${GPM_FUZZ_SAN}
  -Wno-unused-parameter)

find_package(PkgConfig REQUIRED)
find_package(OpenMesh REQUIRED)
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
pkg_check_modules(LIBPQ IMPORTED_TARGET libpq) # the PostgreSQL job store, when jobs/ has one
find_package(yaml-cpp REQUIRED)
find_package(spdlog REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(Threads REQUIRED)

# The parser, catalogs, gem generators and mesh loading, as in sceneformat/CMakeLists.txt, with
# the layers below it (scenedesc, core).
file(GLOB_RECURSE FUZZ_SCENEFORMAT_SOURCES CONFIGURE_DEPENDS ${GPM_ROOT}/sceneformat/*.cpp
  ${GPM_ROOT}/scenedesc/*.cpp ${GPM_ROOT}/core/*.cpp)
list(FILTER FUZZ_SCENEFORMAT_SOURCES EXCLUDE REGEX "/core/oiio_plugin/") # the module below
add_library(fuzz_sceneformat STATIC ${FUZZ_SCENEFORMAT_SOURCES})
target_include_directories(fuzz_sceneformat PUBLIC ${GPM_ROOT})
target_link_libraries(fuzz_sceneformat
  PUBLIC nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS}
  PRIVATE yaml-cpp OpenMeshCore spdlog::spdlog)
# Image files go through the OpenImageIO plugin core/image_file.cpp loads, as in core/.
add_library(gpm_oiio MODULE ${GPM_ROOT}/core/oiio_plugin/oiio_image_plugin.cpp)
target_include_directories(gpm_oiio PRIVATE ${GPM_ROOT})
target_link_libraries(gpm_oiio PRIVATE PkgConfig::OIIO)
set_target_properties(gpm_oiio PROPERTIES CXX_VISIBILITY_PRESET hidden)
target_compile_definitions(fuzz_sceneformat PRIVATE
  GPM_IMAGE_PLUGIN_BUILD_PATH="$<TARGET_FILE:gpm_oiio>")
add_dependencies(fuzz_sceneformat gpm_oiio)

# The HTTP layer: server/ and jobs/ without the engine backend (renders are faked by the target),
# plus the memory estimate and a shard's pass sums (engine: jobs/ stores and merges shards as
# bytes) and what the server takes from experiments/: the catalog's
# captioned contact sheet and the stats tables.
file(GLOB FUZZ_SERVER_SOURCES CONFIGURE_DEPENDS ${GPM_ROOT}/server/*.cpp)
file(GLOB FUZZ_JOBS_SOURCES CONFIGURE_DEPENDS ${GPM_ROOT}/jobs/*.cpp)
list(FILTER FUZZ_JOBS_SOURCES EXCLUDE REGEX "engine_backend\\.cpp$")
file(READ ${GPM_ROOT}/server/openapi.yaml GPM_OPENAPI_YAML)
file(READ ${GPM_ROOT}/server/dashboard.html GPM_DASHBOARD_HTML)
configure_file(${GPM_ROOT}/server/embedded.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/embedded.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
  ${GPM_ROOT}/server/openapi.yaml ${GPM_ROOT}/server/dashboard.html
  ${GPM_ROOT}/server/embedded.cpp.in)
add_library(fuzz_server STATIC ${FUZZ_SERVER_SOURCES} ${FUZZ_JOBS_SOURCES}
  ${CMAKE_CURRENT_BINARY_DIR}/embedded.cpp ${GPM_ROOT}/experiments/contact_sheet.cpp
  ${GPM_ROOT}/experiments/catalog_contact_sheet.cpp ${GPM_ROOT}/experiments/stats_table.cpp
  ${GPM_ROOT}/experiments/table.cpp ${GPM_ROOT}/engine/memory_estimate.cpp
  ${GPM_ROOT}/engine/progressive/pass_sums.cpp ${GPM_ROOT}/engine/progressive/pass_accumulator.cpp)
target_include_directories(fuzz_server PUBLIC ${GPM_ROOT})
target_compile_definitions(fuzz_sceneformat PRIVATE GPM_VERSION="fuzz")
target_link_libraries(fuzz_server PUBLIC fuzz_sceneformat nlohmann_json::nlohmann_json
  PkgConfig::HTTPLIB PkgConfig::OIIO spdlog::spdlog SQLite::SQLite3 Threads::Threads)
if(LIBPQ_FOUND)
  target_link_libraries(fuzz_server PUBLIC PkgConfig::LIBPQ)
endif()

# Fixture files the scene and catalog inputs may reference (copied to a temp folder per run).
set(FUZZ_DEFS GPM_FUZZ_FIXTURE="${CMAKE_CURRENT_SOURCE_DIR}/fixture")

function(gpm_fuzz_target name lib)
  add_executable(${name} ${CMAKE_CURRENT_SOURCE_DIR}/${ARGN})
  target_link_libraries(${name} PRIVATE ${lib} spdlog::spdlog)
  target_compile_definitions(${name} PRIVATE ${FUZZ_DEFS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer ${GPM_FUZZ_SAN})
endfunction()

gpm_fuzz_target(fuzz_scene fuzz_sceneformat fuzz_scene.cpp)
gpm_fuzz_target(fuzz_catalog fuzz_sceneformat fuzz_catalog.cpp)
gpm_fuzz_target(fuzz_design fuzz_sceneformat fuzz_design.cpp)
# One binary per mesh format: the extension picks OpenMesh's reader (and our pre-checks).
foreach(fmt obj ply off stl)
  gpm_fuzz_target(fuzz_mesh_${fmt} fuzz_sceneformat fuzz_mesh.cpp)
  target_compile_definitions(fuzz_mesh_${fmt} PRIVATE GPM_FUZZ_MESH_EXT=".${fmt}")
endforeach()
gpm_fuzz_target(fuzz_http fuzz_server fuzz_http.cpp)
