# Headless game logic: no GL here, the server and the bench link it.
add_library(sparring_game STATIC
  hit_tracker.cpp
  ai_commander.cpp
  local_match.cpp
  scenarios.cpp
  match_rules.cpp
)
target_include_directories(sparring_game PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sparring_game PUBLIC sparring_controllers sparring_engine PRIVATE nlohmann_json::nlohmann_json)

add_executable(sparring-bench
  apps/bench_main.cpp
  apps/bench_physics.cpp
  apps/bench_optimize.cpp
  apps/bench_control.cpp
  apps/bench_match.cpp
)
target_compile_definitions(sparring-bench PRIVATE SPARRING_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(sparring-bench PRIVATE sparring_game CLI11::CLI11 nlohmann_json::nlohmann_json)
