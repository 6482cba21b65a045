# The HTTP API and dashboard on top of jobs/. openapi.yaml and dashboard.html are embedded in
# the binary through a generated source (no files to install next to gpm).
file(GLOB_RECURSE SERVER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/openapi.yaml GPM_OPENAPI_YAML)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/dashboard.html GPM_DASHBOARD_HTML)
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/embedded.cpp.in
  ${CMAKE_CURRENT_BINARY_DIR}/embedded.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/openapi.yaml ${CMAKE_CURRENT_SOURCE_DIR}/dashboard.html
  ${CMAKE_CURRENT_SOURCE_DIR}/embedded.cpp.in)
add_library(server STATIC ${SERVER_SOURCES} ${CMAKE_CURRENT_BINARY_DIR}/embedded.cpp)
target_include_directories(server PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(server PUBLIC jobs experiments PRIVATE PkgConfig::HTTPLIB spdlog::spdlog)
