# A downstream project: finds the installed isoremesh package and links isoremesh::isoremesh.
# Built by run_consumer.cmake (the package_consumer test) against a scratch install prefix.
cmake_minimum_required(VERSION 3.25)
project(isoremesh_consumer LANGUAGES CXX)

find_package(isoremesh 0.1 REQUIRED)

add_executable(consumer main.cpp)
target_compile_features(consumer PRIVATE cxx_std_20)
target_link_libraries(consumer PRIVATE isoremesh::isoremesh)
