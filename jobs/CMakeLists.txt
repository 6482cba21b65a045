# A render job: its run, its outputs, the job stores (SQLite, PostgreSQL) and the queue.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBPQ REQUIRED IMPORTED_TARGET libpq)
file(GLOB_RECURSE JOBS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(JOBS_SOURCES)
  add_library(jobs STATIC ${JOBS_SOURCES})
else()
  add_library(jobs INTERFACE)
endif()
if(JOBS_SOURCES)
  target_include_directories(jobs PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(jobs PUBLIC engine sceneformat experiments nlohmann_json::nlohmann_json
    PRIVATE SQLite::SQLite3 PkgConfig::LIBPQ spdlog::spdlog)
endif()
