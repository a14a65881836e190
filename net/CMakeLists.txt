# The network layer: protocol, serializers, ENet set-up, the link simulator. Depends
# on the engine only (world states); the match server and clients live in game/.
pkg_check_modules(ENET REQUIRED IMPORTED_TARGET libenet)
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET libsodium)
add_library(sparring_net STATIC
  messages.cpp
  state_codec.cpp
  enet_host.cpp
  link_proxy.cpp
  enet_transport.cpp
  sim_transport.cpp
  status_query.cpp
  cpace.cpp
  join_password.cpp
  wire_text.cpp
  host_log_limiter.cpp
  ban_list.cpp
  server_connections.cpp
  client_handshake.cpp
)
target_include_directories(sparring_net PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sparring_net PUBLIC sparring_engine PkgConfig::ENET PRIVATE PkgConfig::SODIUM)
sparring_precompile(sparring_net)
