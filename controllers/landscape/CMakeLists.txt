# Optimization landscapes of any env's objective.
add_library(sparring_landscape STATIC objective.cpp slice.cpp hessian.cpp)
target_link_libraries(sparring_landscape PUBLIC sparring_envs PRIVATE nlohmann_json::nlohmann_json)
