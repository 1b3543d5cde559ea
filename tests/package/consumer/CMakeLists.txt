# A project outside vibrobed that uses the installed library through find_package.
cmake_minimum_required(VERSION 3.25)
project(vibrobed_consumer LANGUAGES CXX)
find_package(vibrobed 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE vibrobed::vibrobed)
