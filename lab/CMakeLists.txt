# sparring-lab: one file per command, each a thin layer over the method libraries.
add_executable(sparring-lab
  main.cpp
  train.cpp
  train_parameters.cpp
  tools.cpp
  plot.cpp
  csv.cpp
  gait.cpp
  landscape.cpp
  explore.cpp
  llc.cpp
  hlc.cpp
  self_imitate.cpp
)
target_link_libraries(sparring-lab PRIVATE sparring_scenarios sparring_envs sparring_mpi sparring_cli nlohmann_json::nlohmann_json)
sparring_precompile(sparring-lab <nlohmann/json.hpp> <CLI/CLI.hpp>)
