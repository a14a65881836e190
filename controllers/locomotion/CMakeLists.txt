# Self-imitation: the gait task, FDI-MCTS, cycles, the imitation env, the walking test.
add_library(sparring_locomotion STATIC
  gait_task.cpp
  imitation_env.cpp
  imitation_env_options.cpp
  gait_actor.cpp
  fdi_mcts.cpp
  cycle.cpp
  cycle_quality.cpp
  cycle_search.cpp
  walk_evaluation.cpp
  gait_run.cpp
)
target_link_libraries(sparring_locomotion PUBLIC sparring_learning PRIVATE nlohmann_json::nlohmann_json)
sparring_precompile(sparring_locomotion <nlohmann/json.hpp>)
