# What every binary's command line shares: how main() turns errors into exit codes.
add_library(sparring_cli INTERFACE)
target_include_directories(sparring_cli INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(sparring_cli INTERFACE sparring_engine CLI11::CLI11)
