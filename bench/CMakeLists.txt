# Each bench/*.cpp is one benchmark program linked to the whole library.
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(src ${bench_sources})
  get_filename_component(name ${src} NAME_WE)
  add_executable(bench_${name} ${src})
  target_include_directories(bench_${name} PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(bench_${name} PRIVATE isoremesh fmt::fmt isoremesh_warnings)
  target_compile_definitions(bench_${name} PRIVATE ISOREMESH_SHARED_DIR="${ISOREMESH_SHARED_DIR}")
endforeach()

# The reference of bench/run.sh: CGAL's isotropic remeshing (bench/cgal/). Benchmark-only and optional:
# built only when CGAL is installed (scripts/install-bench-deps.sh), and only on request
# (`--target bench_cgal_remesh`), since the header-only CGAL takes a minute or two to compile.
find_package(CGAL QUIET)
if(CGAL_FOUND)
  add_executable(bench_cgal_remesh EXCLUDE_FROM_ALL ${CMAKE_CURRENT_SOURCE_DIR}/cgal/cgal_remesh.cpp)
  target_link_libraries(bench_cgal_remesh PRIVATE CGAL::CGAL)
endif()
