# ROS-free core library: maps, MDP, evaluation.
add_library(lifelong_nav_core
  src/core/topo_map.cpp
  src/core/mdp.cpp
  src/core/evaluation.cpp)
target_include_directories(lifelong_nav_core PUBLIC include ${EIGEN3_INCLUDE_DIRS})
target_link_libraries(lifelong_nav_core PUBLIC yaml-cpp)
