find_package(Catch2 2 REQUIRED)
include(Catch)
add_executable(sparring-tests
  main.cpp
  engine_loader_test.cpp
  engine_world_test.cpp
  engine_determinism_test.cpp
  optimizer_test.cpp
  controller_test.cpp
  match_rules_test.cpp
)
target_link_libraries(sparring-tests PRIVATE sparring_game sparring_engine sparring_controllers Catch2::Catch2 nlohmann_json::nlohmann_json)
target_compile_definitions(sparring-tests PRIVATE SPARRING_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
catch_discover_tests(sparring-tests)
