# The single `gpm` binary with subcommands.
file(GLOB CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(gpm ${CLI_SOURCES})
target_link_libraries(gpm PRIVATE engine sceneformat experiments jobs server CLI11::CLI11 spdlog::spdlog
  PkgConfig::HTTPLIB)
