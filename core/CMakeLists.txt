# The ground every layer stands on: math, random numbers, sample warps, images, statistics and the
# version. No dependency beyond the standard library and nlohmann-json (statistics as JSON); image
# files go through the plugin below, which core loads with dlopen when one is first read or
# written.
file(GLOB CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(core STATIC ${CORE_SOURCES})
target_include_directories(core PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(core PRIVATE GPM_VERSION="${PROJECT_VERSION}"
  GPM_IMAGE_PLUGIN_BUILD_PATH="$<TARGET_FILE:gpm_oiio>")
target_link_libraries(core PUBLIC nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})

# libgpm_oiio.so: core/image_file.h on OpenImageIO, which with its ~260 shared libraries would
# otherwise load at every start of every program (docs/engine.md, "Start-up"). In build/lib/,
# where ../lib/ beside build/cli/gpm and the test binaries finds it.
add_library(gpm_oiio MODULE ${CMAKE_CURRENT_SOURCE_DIR}/oiio_plugin/oiio_image_plugin.cpp)
target_include_directories(gpm_oiio PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(gpm_oiio PRIVATE PkgConfig::OIIO)
set_target_properties(gpm_oiio PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib
  CXX_VISIBILITY_PRESET hidden)
add_dependencies(core gpm_oiio)
