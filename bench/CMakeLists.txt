# Google Benchmark units: one file per hot unit. Never run as unit tests.
file(GLOB bench_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
foreach(src ${bench_srcs})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE tetrast::scene benchmark::benchmark tetrast_warnings tetrast_paths)
endforeach()
