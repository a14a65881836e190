add_executable(sparring-bench apps/bench_main.cpp apps/bench_physics.cpp)
target_link_libraries(sparring-bench PRIVATE sparring_engine sparring_controllers CLI11::CLI11 nlohmann_json::nlohmann_json)
