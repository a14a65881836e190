add_library(sparring_engine STATIC
  asset_error.cpp
  json_fields.cpp
  character_def.cpp
  scene_def.cpp
  ode_runtime.cpp
  joint_angles.cpp
  pose.cpp
  world.cpp
  world_contacts.cpp
  world_state.cpp
  observation.cpp
  reference_motion.cpp
)
target_include_directories(sparring_engine PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sparring_engine
  PUBLIC PkgConfig::ODE Eigen3::Eigen Threads::Threads
  PRIVATE nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})
sparring_precompile(sparring_engine <nlohmann/json.hpp>)
# ODE's QuickStep draws from a process-wide RNG; the engine replaces it with a
# per-thread one (see ode_runtime.cpp). Export the replacement so libode binds to it.
target_link_options(sparring_engine INTERFACE
  "LINKER:--export-dynamic-symbol=dRand"
  "LINKER:--export-dynamic-symbol=dRandGetSeed"
  "LINKER:--export-dynamic-symbol=dRandSetSeed")
# The source tree's path only where it is read (assetDir()): a path on every command line
# would keep a clone in another folder from hitting the compiler cache.
set_source_files_properties(scene_def.cpp PROPERTIES COMPILE_DEFINITIONS SPARRING_ASSET_DIR="${PROJECT_SOURCE_DIR}/assets")
