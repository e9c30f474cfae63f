# The Python binding of the ROS-free core: lifelong_nav._core (src/bindings/core_module.cpp, pybind11 from Debian's
# pybind11-dev). The Python modules in src/lifelong_nav load maps and worlds, match states, compute the transfer
# metrics and run rollouts through it instead of keeping copies of those rules (docs/layout.md).
#
# LN_PYTHON_MODULE_DIR is the one place the module is written to: the package's folder in catkin's devel python
# space, beside the generated msg/srv modules, so that `import lifelong_nav._core` works after sourcing
# devel/setup.bash and from the pytest suite (src/lifelong_nav/__init__.py extends the package path to it).
ln_area(transfer)
ln_area(sim)
set(LN_BINDING_NEEDS lifelong_nav_core lifelong_nav_dqn lifelong_nav_transfer lifelong_nav_sim)
set(LN_BINDING_MISSING "")
foreach(target ${LN_BINDING_NEEDS})
  if(NOT TARGET ${target})
    list(APPEND LN_BINDING_MISSING ${target})
  endif()
endforeach()
if(LN_BINDING_MISSING)
  message(STATUS "lifelong_nav: Python binding not built, it needs ${LN_BINDING_MISSING} (LN_AREAS core;dqn;transfer;sim)")
  return()
endif()

# catkin has already found the interpreter (PYTHON_EXECUTABLE, PYTHON_VERSION); pybind11 builds for that one.
set(PYBIND11_PYTHON_VERSION ${PYTHON_VERSION})
find_package(pybind11 CONFIG REQUIRED)
set(LN_PYTHON_MODULE_DIR ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_PYTHON_DESTINATION})

pybind11_add_module(lifelong_nav_python_core MODULE NO_EXTRAS src/bindings/core_module.cpp)
target_link_libraries(lifelong_nav_python_core PRIVATE lifelong_nav_transfer lifelong_nav_sim)
set_target_properties(lifelong_nav_python_core PROPERTIES OUTPUT_NAME _core LIBRARY_OUTPUT_DIRECTORY ${LN_PYTHON_MODULE_DIR})

# The verdict-parity test (test/python/test_entry_points.py) also reads every world fixture with the simulator's own
# loader. tb3_sim_node needs a ROS master to start, so this ROS-free check calls sim::loadWorldFile exactly as the
# node's init does and prints the verdict.
add_executable(lifelong_nav_world_file_check test/world_file_check.cpp)
set_target_properties(lifelong_nav_world_file_check PROPERTIES OUTPUT_NAME world_file_check
                      RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/test_bin)
target_link_libraries(lifelong_nav_world_file_check lifelong_nav_sim)

install(TARGETS lifelong_nav_python_core LIBRARY DESTINATION ${CATKIN_PACKAGE_PYTHON_DESTINATION})

# The Python tests (test/python, pytest) as a catkin test: catkin_make run_tests runs them with the tools of this
# build (LN_BUILD_DIR, LN_DEVEL_DIR; test/python/conftest.py).
if(CATKIN_ENABLE_TESTING)
  catkin_run_tests_target(pytest python pytest.xml
    COMMAND "env LN_BUILD_DIR=${PROJECT_BINARY_DIR} LN_DEVEL_DIR=${CATKIN_DEVEL_PREFIX} ${PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider --junitxml=${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/pytest.xml ${PROJECT_SOURCE_DIR}/test/python"
    DEPENDENCIES lifelong_nav_python_core lifelong_nav_world_file_check)
endif()
