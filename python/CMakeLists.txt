# The Python package: its native module (pybind11 from Debian) beside the package's
# Python files in build/python/sparring, so PYTHONPATH=build/python imports the build.
set(PYBIND11_FINDPYTHON ON)
pybind11_add_module(_sparring MODULE src/sparring_module.cpp)
target_link_libraries(_sparring PRIVATE sparring_envs)
# The libraries it links go into a shared object.
set_target_properties(sparring_engine sparring_controllers sparring_learning sparring_locomotion sparring_llc sparring_envs
                      PROPERTIES POSITION_INDEPENDENT_CODE ON)
set_target_properties(_sparring PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/sparring)
# Offscreen rendering (render_mode="rgb_array"): a second module, with the client's renderer.
if(TARGET sparring_render AND SPARRING_OFFSCREEN)
  pybind11_add_module(_render MODULE src/render_module.cpp)
  target_link_libraries(_render PRIVATE sparring_render)
  set_target_properties(sparring_render PROPERTIES POSITION_INDEPENDENT_CODE ON)
  set_target_properties(_render PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/sparring)
  install(TARGETS _render LIBRARY DESTINATION sparring COMPONENT python)
else()
  message(STATUS "sparring: no sparring._render (needs the client and EGL): render_mode is unavailable from Python")
endif()
# What pip install builds (pyproject.toml): the modules this machine can build.
add_custom_target(sparring_python_modules)
add_dependencies(sparring_python_modules _sparring)
if(TARGET _render)
  add_dependencies(sparring_python_modules _render)
endif()
add_custom_target(sparring_python_files ALL
  COMMAND ${CMAKE_COMMAND} -E copy_directory ${CMAKE_CURRENT_SOURCE_DIR}/sparring ${CMAKE_CURRENT_BINARY_DIR}/sparring
  COMMENT "Python package files into ${CMAKE_CURRENT_BINARY_DIR}/sparring")

# pip install . (scikit-build-core): the module and the package's files, and the
# assets the envs load.
install(TARGETS _sparring LIBRARY DESTINATION sparring COMPONENT python)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/assets/ DESTINATION sparring/assets COMPONENT python)

# The pytest suite, with the interpreter of the project's virtual environment
# (./dev.sh setup makes .venv with gymnasium, numpy and pytest).
# dev.sh, which installs both, builds with SPARRING_STRICT_TESTS: a missing virtual
# environment or EGL renderer is then an error, not tests silently skipped.
set(SPARRING_TEST_PYTHON "${PROJECT_SOURCE_DIR}/.venv/bin/python" CACHE FILEPATH "Python with gymnasium and pytest, for the Python tests")
option(SPARRING_STRICT_TESTS "Fail the configuration when the Python or offscreen-render tests cannot run" OFF)
if(SPARRING_TESTS AND SPARRING_STRICT_TESTS)
  if(NOT EXISTS "${SPARRING_TEST_PYTHON}")
    message(FATAL_ERROR "SPARRING_STRICT_TESTS: no ${SPARRING_TEST_PYTHON} for the Python tests (./dev.sh setup makes it)")
  endif()
  if(NOT TARGET _render)
    message(FATAL_ERROR "SPARRING_STRICT_TESTS: sparring._render cannot be built (needs the client and EGL: apt-get install libegl-dev libegl-mesa0)")
  endif()
endif()
if(SPARRING_TESTS AND EXISTS "${SPARRING_TEST_PYTHON}")
  set(SPARRING_EXPECT_RENDER 0)
  if(TARGET _render)
    set(SPARRING_EXPECT_RENDER 1)
  endif()
  add_test(NAME python_gymnasium_envs
           COMMAND ${SPARRING_TEST_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python_gymnasium_envs PROPERTIES TIMEOUT 600
    ENVIRONMENT "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};SPARRING_LAB=$<TARGET_FILE:sparring-lab>;SPARRING_TEST_DATA=${PROJECT_SOURCE_DIR}/tests/data;SPARRING_EXPECT_RENDER=${SPARRING_EXPECT_RENDER}")
elseif(SPARRING_TESTS)
  message(STATUS "sparring: Python tests skipped, no ${SPARRING_TEST_PYTHON} (./dev.sh setup makes it)")
endif()
