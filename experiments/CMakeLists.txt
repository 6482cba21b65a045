# Experiments and reports on top of the engine and the scene files: batch runs and resume checks,
# image metrics, plots, tables, contact sheets, caustic masks; the dissertation's experiments as
# data, the measures and findings they check, the report model (Markdown, JSON) and the study.
file(GLOB EXPERIMENTS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(experiments STATIC ${EXPERIMENTS_SOURCES})
target_include_directories(experiments PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(experiments
  PUBLIC engine sceneformat nlohmann_json::nlohmann_json
  PRIVATE spdlog::spdlog TBB::tbb)
