find_package(GTest REQUIRED)
include(GoogleTest)

# Every tests/<stage>/*_test.cpp becomes one executable linked to that stage only (plus the
# procedural shapes, and the earlier stages a test uses to make its input), so each stage is built
# and tested on its own. tests/e2e links the pipeline.
set(test_inputs_resample isoremesh_preprocess)
set(test_inputs_relax isoremesh_preprocess isoremesh_resample)
file(GLOB stage_dirs LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${stage_dirs})
  if(NOT IS_DIRECTORY ${dir} OR ${dir} MATCHES "/(support|package)$")
    continue()
  endif()
  get_filename_component(stage ${dir} NAME)
  if(stage STREQUAL "e2e")
    set(lib isoremesh)
  else()
    set(lib isoremesh_${stage} ${test_inputs_${stage}})
  endif()
  file(GLOB tests CONFIGURE_DEPENDS ${dir}/*_test.cpp)
  foreach(src ${tests})
    get_filename_component(name ${src} NAME_WE)
    set(target ${stage}_${name})
    add_executable(${target} ${src})
    target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
    target_link_libraries(${target} PRIVATE ${lib} isoremesh_shapes GTest::gtest_main fmt::fmt TBB::tbb isoremesh_warnings)
    target_compile_definitions(${target} PRIVATE ISOREMESH_SHARED_DIR="${ISOREMESH_SHARED_DIR}"
                               ISOREMESH_BINARY_DIR="${PROJECT_BINARY_DIR}")
    gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${stage})
  endforeach()
endforeach()

# The installed CMake package works downstream: install into a scratch prefix, then build and run
# tests/package against it with the same compiler and flags (so sanitizer builds link).
add_test(NAME package_consumer
         COMMAND ${CMAKE_COMMAND} -DBINARY_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/package
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/package_consumer -DGENERATOR=${CMAKE_GENERATOR}
                 -DCXX_COMPILER=${CMAKE_CXX_COMPILER} -DBUILD_TYPE=${CMAKE_BUILD_TYPE}
                 "-DCXX_FLAGS=${CMAKE_CXX_FLAGS}" "-DEXE_LINKER_FLAGS=${CMAKE_EXE_LINKER_FLAGS}"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/package/run_consumer.cmake)
set_tests_properties(package_consumer PROPERTIES LABELS package TIMEOUT 300)
