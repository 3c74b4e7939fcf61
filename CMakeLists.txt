cmake_minimum_required(VERSION 3.25)
project(isoremesh VERSION 0.1.0 DESCRIPTION "Isotropic surface remeshing by direct resampling" LANGUAGES CXX)

option(ISOREMESH_BUILD_TESTS "Build the GoogleTest suite" ON)
option(ISOREMESH_BUILD_CLI "Build the isoremesh command-line tool" ON)
option(ISOREMESH_BUILD_BENCH "Build the benchmarks" ON)
option(ISOREMESH_WERROR "Treat warnings as errors" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

find_package(meshoptimizer REQUIRED)
find_package(fmt REQUIRED)
find_package(TBB REQUIRED)
find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)

add_library(isoremesh_warnings INTERFACE)
target_compile_options(isoremesh_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                       -Wno-sign-conversion -Wnon-virtual-dtor -Wold-style-cast -Wcast-align
                       -Woverloaded-virtual -Wnull-dereference -Wdouble-promotion -Wformat=2
                       $<$<BOOL:${ISOREMESH_WERROR}>:-Werror>)

# One static library per pipeline stage (src/<stage>/*.cpp). The dependency lines below are the
# architecture: a stage links only what lies below it, never a later stage.
function(isoremesh_stage name)
  cmake_parse_arguments(ARG "" "" "DEPS;PRIVATE_DEPS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/${name}/*.cpp)
  if(NOT sources)  # a stage still being written: keep the target so that the graph stays intact
    set(empty ${PROJECT_BINARY_DIR}/empty_${name}.cpp)
    file(WRITE ${empty} "// stage ${name} has no sources yet\n")
    set(sources ${empty})
  endif()
  add_library(isoremesh_${name} STATIC ${sources})
  add_library(isoremesh::${name} ALIAS isoremesh_${name})
  target_include_directories(isoremesh_${name}
    PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
    PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(isoremesh_${name} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS}
                        $<BUILD_INTERFACE:isoremesh_warnings>)
  set_target_properties(isoremesh_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME ${name})
  list(APPEND ISOREMESH_STAGES isoremesh_${name})
  set(ISOREMESH_STAGES ${ISOREMESH_STAGES} PARENT_SCOPE)
endfunction()

isoremesh_stage(mesh PRIVATE_DEPS fmt::fmt)
isoremesh_stage(shapes DEPS isoremesh_mesh PRIVATE_DEPS fmt::fmt)
isoremesh_stage(io DEPS isoremesh_mesh PRIVATE_DEPS fmt::fmt)
isoremesh_stage(metrics DEPS isoremesh_mesh PRIVATE_DEPS fmt::fmt TBB::tbb)
isoremesh_stage(preprocess DEPS isoremesh_mesh PRIVATE_DEPS isoremesh_metrics fmt::fmt meshoptimizer::meshoptimizer)
isoremesh_stage(resample DEPS isoremesh_mesh PRIVATE_DEPS fmt::fmt)
isoremesh_stage(relax DEPS isoremesh_mesh PRIVATE_DEPS isoremesh_metrics fmt::fmt TBB::tbb Eigen3::Eigen)

# The pipeline: src/remesh.cpp calls the stages in order.
add_library(isoremesh STATIC src/remesh.cpp)
add_library(isoremesh::isoremesh ALIAS isoremesh)
target_include_directories(isoremesh
  PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(isoremesh PUBLIC ${ISOREMESH_STAGES} PRIVATE fmt::fmt TBB::tbb
                      $<BUILD_INTERFACE:isoremesh_warnings>)
set_target_properties(isoremesh PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME isoremesh)

set(ISOREMESH_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH "Folder holding the shared test meshes (optional)")

if(ISOREMESH_BUILD_CLI)
  add_subdirectory(apps/isoremesh)
endif()
if(ISOREMESH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(ISOREMESH_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# Installation and the CMake package: find_package(isoremesh) gives isoremesh::isoremesh.
install(DIRECTORY include/isoremesh DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS isoremesh ${ISOREMESH_STAGES} isoremesh_warnings EXPORT isoremeshTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(EXPORT isoremeshTargets NAMESPACE isoremesh:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/isoremesh)
configure_package_config_file(cmake/isoremeshConfig.cmake.in ${PROJECT_BINARY_DIR}/isoremeshConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/isoremesh)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/isoremeshConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/isoremeshConfig.cmake ${PROJECT_BINARY_DIR}/isoremeshConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/isoremesh)
