# sparring-bench: the benchmarks, one file per area.
add_executable(sparring-bench
  main.cpp
  physics.cpp
  optimize.cpp
  control.cpp
  net.cpp
  net_figures.cpp
  proxy.cpp
  commitment.cpp
  learning.cpp
)
set_source_files_properties(optimize.cpp PROPERTIES COMPILE_DEFINITIONS SPARRING_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(sparring-bench PRIVATE sparring_scenarios sparring_envs sparring_cli nlohmann_json::nlohmann_json)
sparring_precompile(sparring-bench <nlohmann/json.hpp> <CLI/CLI.hpp>)
