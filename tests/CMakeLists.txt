# One GoogleTest binary per area (tests/<area>/*_test.cpp), each test registered with CTest.
include(GoogleTest)
set(GPM_TEST_DATA ${CMAKE_CURRENT_SOURCE_DIR}/data)
foreach(area sceneformat engine photon grouping experiments jobs server robustness)
  file(GLOB AREA_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/*.cpp)
  if(AREA_SOURCES)
    add_executable(${area}_tests ${AREA_SOURCES})
    target_link_libraries(${area}_tests PRIVATE engine sceneformat experiments jobs server GTest::gtest
      GTest::gtest_main GTest::gmock embree OpenMeshCore OpenMeshTools PkgConfig::OIIO
      PkgConfig::HTTPLIB spdlog::spdlog yaml-cpp SQLite::SQLite3 TBB::tbb)
    target_include_directories(${area}_tests PRIVATE ${PROJECT_SOURCE_DIR})
    target_compile_definitions(${area}_tests PRIVATE
      GPM_TEST_DATA="${GPM_TEST_DATA}" GPM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    if(GPM_BUILD_CLI)
      target_compile_definitions(${area}_tests PRIVATE GPM_BINARY="$<TARGET_FILE:gpm>")
      add_dependencies(${area}_tests gpm)
    else()
      # Tests that run the binary fail clearly (they are skipped where it is not built).
      target_compile_definitions(${area}_tests PRIVATE GPM_BINARY="gpm-not-built")
    endif()
    # The tests' own code is compiled less optimised than the code they exercise (the libraries):
    # unoptimised under the sanitizers, which halves their compile time, the bulk of that build;
    # -O1 in Release, a third less compile time than -O2 for the same suite time.
    target_compile_options(${area}_tests PRIVATE $<$<CONFIG:Asan>:-O0> $<$<CONFIG:Release>:-O1>)
    # CTest starts the costliest tests first, by the last run's times; a clean clone (CI) has
    # none, and would start the photon area's minute-long convergence tests a third of the way
    # through the suite, where they end the run alone. Their area starts first.
    set(area_cost 0)
    if(area STREQUAL "photon")
      set(area_cost 1)
    endif()
    gtest_discover_tests(${area}_tests DISCOVERY_TIMEOUT 60
      PROPERTIES LABELS ${area} ENVIRONMENT "GPM_SOURCE_DIR=${PROJECT_SOURCE_DIR}" COST ${area_cost})
  endif()
endforeach()

# The layering check (scripts/check_layers.py): includes point down, no source file over 600 lines.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME Layers.IncludesPointDown
  COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/check_layers.py ${PROJECT_SOURCE_DIR})
set_tests_properties(Layers.IncludesPointDown PROPERTIES LABELS layers)
