add_executable(sparring-bench apps/bench_main.cpp apps/bench_physics.cpp apps/bench_optimize.cpp)
target_compile_definitions(sparring-bench PRIVATE SPARRING_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(sparring-bench PRIVATE sparring_engine sparring_controllers CLI11::CLI11 nlohmann_json::nlohmann_json)
