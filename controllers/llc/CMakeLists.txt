# Low-level controllers: exploration data, LLCs, and the high-level controllers over them.
add_library(sparring_llc STATIC
  exploration.cpp
  llc.cpp
  llc_env.cpp
  llc_reinforcement.cpp
  random_shooting.cpp
  trajectory_optimization.cpp
)
target_link_libraries(sparring_llc PUBLIC sparring_learning PRIVATE nlohmann_json::nlohmann_json)
sparring_precompile(sparring_llc <nlohmann/json.hpp>)
