# Scene and catalog files (YAML) and mesh files to SceneDesc, gem cut generators.
file(GLOB_RECURSE SCENEFORMAT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(sceneformat STATIC ${SCENEFORMAT_SOURCES})
target_include_directories(sceneformat PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sceneformat
  PUBLIC scenedesc nlohmann_json::nlohmann_json
  PRIVATE yaml-cpp OpenMeshCore spdlog::spdlog)
