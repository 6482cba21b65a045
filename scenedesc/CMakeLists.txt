# The plain scene description (SceneDesc), its printer and its hash: what the parser produces and
# the engine consumes, with no dependency on either.
file(GLOB SCENEDESC_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(scenedesc STATIC ${SCENEDESC_SOURCES})
target_include_directories(scenedesc PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(scenedesc PUBLIC core)
