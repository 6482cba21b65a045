# The renderer: Embree scene, materials, spectral transport, photon maps, grouping, integrators and
# outputs. It reads a SceneDesc and links no parser.
file(GLOB_RECURSE ENGINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(engine STATIC ${ENGINE_SOURCES})
target_include_directories(engine PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(engine
  PUBLIC scenedesc core nlohmann_json::nlohmann_json TBB::tbb
  PRIVATE embree OpenMeshCore OpenMeshTools spdlog::spdlog Threads::Threads)
