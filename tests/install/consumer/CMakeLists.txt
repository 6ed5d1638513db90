# A program outside the Apiary tree that plans a scenario with the installed core
# (tests/install/install_test.sh; docs/library.md shows it).
cmake_minimum_required(VERSION 3.22)
project(apiary_consumer CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(Apiary 0.1 REQUIRED)
add_executable(plan_v5 plan_v5.cpp)
target_link_libraries(plan_v5 PRIVATE Apiary::core Apiary::yaml)
