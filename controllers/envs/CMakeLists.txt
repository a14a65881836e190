# Every env by name, above the methods that define them.
add_library(sparring_envs STATIC env_registry.cpp)
target_link_libraries(sparring_envs PUBLIC sparring_learning sparring_locomotion sparring_llc)
