# The ground every layer stands on: math, random numbers, sample warps, images, statistics and the
# version. No dependency beyond the standard library and nlohmann-json (statistics as JSON).
file(GLOB CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(core STATIC ${CORE_SOURCES})
target_include_directories(core PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(core PRIVATE GPM_VERSION="${PROJECT_VERSION}")
target_link_libraries(core PUBLIC nlohmann_json::nlohmann_json)
