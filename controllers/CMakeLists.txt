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
  learning/mlp.cpp
  learning/dense_kernels.cpp
  learning/adam.cpp
  learning/gaussian_policy.cpp
  learning/pendulum_env.cpp
  learning/quadratic_env.cpp
  learning/env_registry.cpp
  learning/locomotion_env.cpp
  learning/boxer_reach_env.cpp
  learning/vector_env.cpp
  learning/gae.cpp
  learning/losses.cpp
  learning/communicator.cpp
  learning/trainer.cpp
  learning/policy_file.cpp
  llc/exploration.cpp
  llc/llc.cpp
  llc/llc_env.cpp
  llc/llc_reinforcement.cpp
  llc/random_shooting.cpp
  llc/trajectory_optimization.cpp
  locomotion/gait_task.cpp
  locomotion/imitation_env.cpp
  locomotion/gait_actor.cpp
  locomotion/fdi_mcts.cpp
  locomotion/cycle.cpp
  locomotion/cycle_quality.cpp
  locomotion/cycle_search.cpp
  locomotion/walk_evaluation.cpp
  locomotion/gait_run.cpp
  landscape/objective.cpp
  landscape/slice.cpp
  landscape/hessian.cpp
)
target_include_directories(sparring_controllers PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sparring_controllers PUBLIC sparring_engine Eigen3::Eigen Boost::headers Threads::Threads PRIVATE nlohmann_json::nlohmann_json)
sparring_precompile(sparring_controllers <nlohmann/json.hpp>)

# MPI membership, only in the binaries that can run as a job (sparring-lab, tests):
# the Python module and the game never link MPI.
add_library(sparring_mpi STATIC learning/mpi_job.cpp)
target_link_libraries(sparring_mpi PUBLIC sparring_controllers)
if(SPARRING_MPI)
  target_compile_definitions(sparring_mpi PRIVATE SPARRING_HAVE_MPI)
  target_link_libraries(sparring_mpi PRIVATE MPI::MPI_CXX)
endif()
