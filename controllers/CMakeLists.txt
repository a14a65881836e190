# The optimizers and the boxer's model-predictive controller: what the game links.
add_library(sparring_controllers STATIC
  optimizer.cpp
  cmaes.cpp
  sep_cmaes.cpp
  step_size_path.cpp
  lmmaes.cpp
  predictive_sampling.cpp
  minimize.cpp
  test_functions.cpp
  target_spline.cpp
  hits.cpp
  boxer_tasks.cpp
  rollout_pool.cpp
  boxer_settings.cpp
  boxer_controller.cpp
  arm_reach.cpp
)
target_include_directories(sparring_controllers PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sparring_controllers PUBLIC sparring_engine Eigen3::Eigen Boost::headers Threads::Threads PRIVATE nlohmann_json::nlohmann_json)
sparring_precompile(sparring_controllers <nlohmann/json.hpp>)

# One library per method, each over the ones it builds on (scripts/check_layers.py).
add_subdirectory(learning)
add_subdirectory(locomotion)
add_subdirectory(llc)
add_subdirectory(envs)
add_subdirectory(landscape)
