# Networks, policies, PPO and PPO-CMA, and the envs that need no other method.
add_library(sparring_learning STATIC
  env.cpp
  mlp.cpp
  dense_kernels.cpp
  adam.cpp
  gaussian_policy.cpp
  pendulum_env.cpp
  quadratic_env.cpp
  locomotion_env.cpp
  boxer_reach_env.cpp
  vector_env.cpp
  gae.cpp
  losses.cpp
  communicator.cpp
  trainer.cpp
  policy_file.cpp
)
target_link_libraries(sparring_learning PUBLIC sparring_controllers PRIVATE nlohmann_json::nlohmann_json)
sparring_precompile(sparring_learning <nlohmann/json.hpp>)

# MPI membership, only in the binaries that can run as a job (sparring-lab, tests):
# the Python module and the game never link MPI.
add_library(sparring_mpi STATIC mpi_job.cpp)
target_link_libraries(sparring_mpi PUBLIC sparring_learning)
if(SPARRING_MPI)
  target_compile_definitions(sparring_mpi PRIVATE SPARRING_HAVE_MPI)
  target_link_libraries(sparring_mpi PRIVATE MPI::MPI_CXX)
endif()
