# Headless game logic: no GL here, the server and the bot link it.
add_library(sparring_game STATIC
  hit_tracker.cpp
  ai_commander.cpp
  commander.cpp
  drag_commander.cpp
  offline_match.cpp
  match_rules.cpp
  match_core.cpp
  replay.cpp
  content.cpp
  net/net_common.cpp
  net/match_server.cpp
  net/net_player.cpp
  net/correction_smoother.cpp
  net/wire_commands.cpp
  net/net_match_runner.cpp
)
target_include_directories(sparring_game PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sparring_game PUBLIC sparring_controllers sparring_net sparring_engine PRIVATE nlohmann_json::nlohmann_json)
sparring_precompile(sparring_game <nlohmann/json.hpp>)
target_compile_definitions(sparring_game PRIVATE SPARRING_VERSION="${PROJECT_VERSION}")

# The boxer's controller scenarios (reach, punch, guard, duel, throughput, the reach
# landscape): for the benchmarks, the lab and the tests; the server never links them.
add_library(sparring_scenarios STATIC scenarios.cpp)
target_link_libraries(sparring_scenarios PUBLIC sparring_game sparring_landscape)

add_executable(sparring-bot apps/bot_main.cpp)
target_link_libraries(sparring-bot PRIVATE sparring_game sparring_cli)

# The server's option table, also read by the fuzz target of its config file.
add_library(sparring_server_options STATIC apps/server_options.cpp)
target_link_libraries(sparring_server_options PUBLIC sparring_game sparring_cli)
add_executable(sparring-server apps/server_main.cpp)
target_link_libraries(sparring-server PRIVATE sparring_server_options)

# The drawing (GL 3.3 core): the client's window, and offscreen images for Python's
# render_mode="rgb_array" where EGL is present (also without the client, for pip install).
find_path(GLM_INCLUDE_DIR glm/glm.hpp)
find_path(STB_INCLUDE_DIR stb_image_write.h PATH_SUFFIXES stb)
pkg_check_modules(RENDER_LIBS IMPORTED_TARGET glfw3 gl)
pkg_check_modules(EGL IMPORTED_TARGET egl)
if(RENDER_LIBS_FOUND AND GLM_INCLUDE_DIR AND STB_INCLUDE_DIR)
  add_library(sparring_render STATIC client/renderer.cpp client/follow_view.cpp client/stb_image_write.cpp)
  target_include_directories(sparring_render PUBLIC ${GLM_INCLUDE_DIR} PRIVATE ${STB_INCLUDE_DIR})
  target_link_libraries(sparring_render PUBLIC sparring_engine PkgConfig::RENDER_LIBS)
  if(EGL_FOUND)
    target_sources(sparring_render PRIVATE client/offscreen.cpp)
    target_link_libraries(sparring_render PUBLIC PkgConfig::EGL)
    set(SPARRING_OFFSCREEN ON PARENT_SCOPE)
  else()
    message(STATUS "sparring: no EGL (apt-get install libegl-dev libegl-mesa0): no offscreen rendering for Python")
  endif()
endif()

# The client: the only targets that link GL, GLFW and Dear ImGui (and the Python
# render module, which draws through the client's renderer).
option(SPARRING_CLIENT "Build the sparring game client (needs GLFW, Dear ImGui, OpenGL, OpenAL)" ON)
if(SPARRING_CLIENT)
  pkg_check_modules(CLIENT_LIBS REQUIRED IMPORTED_TARGET imgui glfw3 gl)
  pkg_check_modules(OPENAL REQUIRED IMPORTED_TARGET openal)
  if(NOT TARGET sparring_render)
    message(FATAL_ERROR "the client needs GLM, stb, GLFW and OpenGL (apt-get install libglm-dev libstb-dev libglfw3-dev libgl-dev)")
  endif()
  # What the client does without a window (sessions, pointer mapping, picking, keys,
  # input scripts, options, the report): no GL, so the tests link it.
  add_library(sparring_client_core STATIC
    client/client_options.cpp
    client/client_report.cpp
    client/key_map.cpp
    client/client_session.cpp
    client/practice_session.cpp
    client/net_session.cpp
    client/pointer_commands.cpp
    client/picking.cpp
    client/input_script.cpp
    client/cycle_playback.cpp
    client/policy_playback.cpp
    client/replay_playback.cpp
    client/lan_browser.cpp
    client/hit_feedback.cpp
    client/sound_synth.cpp
  )
  target_include_directories(sparring_client_core PUBLIC ${GLM_INCLUDE_DIR})
  target_link_libraries(sparring_client_core PUBLIC sparring_game sparring_envs sparring_cli nlohmann_json::nlohmann_json)
  sparring_precompile(sparring_client_core)
  # The window, the screens and what they draw.
  add_executable(sparring
    client/client_main.cpp
    client/client_app.cpp
    client/window_input.cpp
    client/match_context.cpp
    client/menu_screen.cpp
    client/practice_screen.cpp
    client/network_screen.cpp
    client/replay_screen.cpp
    client/cycle_screen.cpp
    client/policy_screen.cpp
    client/hud.cpp
    client/sound.cpp
  )
  target_link_libraries(sparring PRIVATE sparring_client_core sparring_render PkgConfig::CLIENT_LIBS PkgConfig::OPENAL sparring_cli nlohmann_json::nlohmann_json)
  sparring_precompile(sparring <nlohmann/json.hpp> <CLI/CLI.hpp>)
endif()
