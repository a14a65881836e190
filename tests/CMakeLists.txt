find_package(Catch2 2 REQUIRED)
# The test binaries stay beside their CTest files (the product's go to build/bin).
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
include(Catch)
add_executable(sparring-tests
  main.cpp
  engine_loader_test.cpp
  engine_world_test.cpp
  engine_determinism_test.cpp
  optimizer_test.cpp
  controller_test.cpp
  match_rules_test.cpp
  net_protocol_test.cpp
  cpace_test.cpp
  net_match_test.cpp
  net_hostile_test.cpp
  net_status_test.cpp
  learning_test.cpp
  locomotion_test.cpp
  imitation_test.cpp
  landscape_test.cpp
  data_parallel_test.cpp
  engine_pose_test.cpp
  llc_test.cpp
  replay_test.cpp
  dense_kernels_test.cpp
  self_imitation_test.cpp
  fuzz_corpus_test.cpp
  server_options_test.cpp
  commitment_test.cpp
  match_fault_test.cpp
  test_data.cpp
)
target_link_libraries(sparring-tests PRIVATE sparring_scenarios sparring_envs sparring_server_options Catch2::Catch2 nlohmann_json::nlohmann_json)
sparring_precompile(sparring-tests <nlohmann/json.hpp> <catch2/catch.hpp>)
# main.cpp defines CATCH_CONFIG_MAIN before it includes Catch: a precompiled Catch would come first.
set_source_files_properties(main.cpp PROPERTIES SKIP_PRECOMPILE_HEADERS ON)
# The source tree's path in one file only, so the others hit the compiler cache from any clone.
set_source_files_properties(test_data.cpp PROPERTIES COMPILE_DEFINITIONS SPARRING_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
if(SPARRING_CLIENT)
  target_sources(sparring-tests PRIVATE client_core_test.cpp client_screens_test.cpp)
  target_link_libraries(sparring-tests PRIVATE sparring_client_core)
endif()
# The few networked tests over real UDP run in wall time: alone, so that a CPU-heavy
# test beside them cannot make their bots miss ticks. The rest of the network logic
# runs over the simulated network in virtual time ([netsim]) beside everything else.
# --warn NoTests: a test whose name CTest cannot pass back intact (a ';' splits it)
# matches nothing, and must fail rather than pass without running.
# [trains]: tests of what a training loop learns run in the release build only; under the
# sanitizers the same code runs in the shorter training tests (a sanitizer run of a
# minute-long loop finds nothing a two-iteration one does not).
set(SPARRING_UNIT_SPEC "~[udp]")
if(SPARRING_SANITIZE)
  set(SPARRING_UNIT_SPEC "~[udp]~[trains]")
endif()
catch_discover_tests(sparring-tests TEST_SPEC "${SPARRING_UNIT_SPEC}" EXTRA_ARGS --warn NoTests)
catch_discover_tests(sparring-tests TEST_SPEC "[udp]" EXTRA_ARGS --warn NoTests PROPERTIES RUN_SERIAL TRUE)

find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME lab_trains_resumes_rolls_out_and_plots
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/lab_cli_test.py $<TARGET_FILE:sparring-lab>)
set_tests_properties(lab_trains_resumes_rolls_out_and_plots PROPERTIES TIMEOUT 600 COST 20)
add_test(NAME deploy_unit_is_sandboxed
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/deploy_unit_test.py)
add_test(NAME includes_respect_the_layers
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/layering_test.py)
# A hosted match over real UDP in wall time: alone, as the [udp] tests.
add_test(NAME server_writes_replays_that_verify
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/server_replay_test.py
                 $<TARGET_FILE:sparring-server> $<TARGET_FILE:sparring-bot> $<TARGET_FILE:sparring-bench>)
set_tests_properties(server_writes_replays_that_verify PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)
# The host's chaos: the server killed and restarted, stopped 10 s, its replay folder
# full, a player killed (scripts/chaos.py; full-disk is skipped where no tmpfs mounts).
add_test(NAME chaos_server_killed_stopped_full_and_a_client_killed
         COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/chaos.py --bin $<TARGET_FILE_DIR:sparring-server>)
set_tests_properties(chaos_server_killed_stopped_full_and_a_client_killed PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)
add_test(NAME bench_proxy_forwards_and_impairs
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/bench_proxy_test.py $<TARGET_FILE:sparring-bench>)
set_tests_properties(bench_proxy_forwards_and_impairs PROPERTIES TIMEOUT 120)
if(SPARRING_MPI)
  # Two ranks on two cores: alone, so that the ranks are not starved by other tests.
  add_test(NAME lab_mpi_job_trains_as_one_process
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/lab_mpi_test.py ${MPIEXEC_EXECUTABLE} $<TARGET_FILE:sparring-lab>)
  set_tests_properties(lab_mpi_job_trains_as_one_process PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)
endif()

# The sanitizer build runs the unit tests and the shorter end-to-end scripts. The two
# multi-process sessions in wall time (a hosted match with a bot joining, a 20-s match
# watched live) run in the release build only: under ASan they take over two minutes,
# and their code (server, network player, client sessions) runs under ASan in the
# [netsim] and [udp] tests and in the other client scripts.
set(SPARRING_RELEASE_ONLY_SESSIONS ON)
if(SPARRING_SANITIZE)
  set(SPARRING_RELEASE_ONLY_SESSIONS OFF)
endif()

if(SPARRING_CLIENT)
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
  add_test(NAME client_under_xvfb_punches_and_draws
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/client_xvfb_test.py
                   $<TARGET_FILE:sparring> ${CMAKE_CURRENT_SOURCE_DIR}/data/punch.script)
  set_tests_properties(client_under_xvfb_punches_and_draws PROPERTIES TIMEOUT 900 COST 30)
  if(SPARRING_RELEASE_ONLY_SESSIONS)
    add_test(NAME client_hosts_a_match_a_bot_joins
             COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/client_host_xvfb_test.py
                     $<TARGET_FILE:sparring> $<TARGET_FILE:sparring-bot> ${CMAKE_CURRENT_SOURCE_DIR}/data/net_punch.script)
    # COST: the longest tests start first, so that no long one is left running alone at the end.
    set_tests_properties(client_hosts_a_match_a_bot_joins PROPERTIES TIMEOUT 900 COST 60)
  endif()
  add_test(NAME client_views_a_gait_cycle_a_policy_and_an_hlc_result
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/client_view_xvfb_test.py
                   $<TARGET_FILE:sparring> ${CMAKE_CURRENT_SOURCE_DIR}/data/mech-cycle.json
                   $<TARGET_FILE:sparring-lab>)
  set_tests_properties(client_views_a_gait_cycle_a_policy_and_an_hlc_result PROPERTIES TIMEOUT 600 COST 20)
  add_test(NAME client_saves_plays_and_reenters_a_replay
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/client_replay_xvfb_test.py
                   $<TARGET_FILE:sparring> $<TARGET_FILE:sparring-bench>)
  set_tests_properties(client_saves_plays_and_reenters_a_replay PROPERTIES TIMEOUT 600 COST 30)
  if(SPARRING_RELEASE_ONLY_SESSIONS)
    # Over real UDP in wall time: alone, as the [udp] tests.
    add_test(NAME client_spectates_a_hosted_match
             COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/client_spectate_xvfb_test.py
                     $<TARGET_FILE:sparring> $<TARGET_FILE:sparring-server> $<TARGET_FILE:sparring-bot>)
    set_tests_properties(client_spectates_a_hosted_match PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)
    add_test(NAME client_plays_through_a_wan_proxy
             COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/client_proxy_xvfb_test.py
                     $<TARGET_FILE:sparring> $<TARGET_FILE:sparring-server> $<TARGET_FILE:sparring-bot> $<TARGET_FILE:sparring-bench>)
    set_tests_properties(client_plays_through_a_wan_proxy PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)
  endif()
endif()

# Every parser of outside bytes has a fuzz target (fuzz/*_fuzzer.cpp): a libFuzzer
# binary in a clang build with -DSPARRING_FUZZ=ON (docs/hosting.md); in every
# other build the same code replays its seed corpus (data/fuzz/NAME) under CTest.
set(SPARRING_FUZZ_TARGETS decode status replay ban_list files server server_config client)
foreach(name ${SPARRING_FUZZ_TARGETS})
  add_executable(sparring-fuzz-${name} fuzz/${name}_fuzzer.cpp)
  target_link_libraries(sparring-fuzz-${name} PRIVATE sparring_game sparring_envs sparring_server_options)
  if(SPARRING_FUZZ)
    target_link_options(sparring-fuzz-${name} PRIVATE -fsanitize=fuzzer)
  else()
    target_sources(sparring-fuzz-${name} PRIVATE fuzz/replay_corpus.cpp)
    add_test(NAME fuzz_corpus_${name} COMMAND sparring-fuzz-${name} ${CMAKE_CURRENT_SOURCE_DIR}/data/fuzz/${name})
  endif()
endforeach()
