# Benchmarks (Google Benchmark). Not run by ctest; scripts/bench.sh runs them and prints the figures.
add_executable(bench_dem dem_benchmark.cc)
target_link_libraries(bench_dem PRIVATE rockcreep_dem benchmark::benchmark)
rockcreep_target_defaults(bench_dem)

# History-table analysis (creep rates, line fits).
add_executable(bench_analysis analysis_benchmark.cc)
target_link_libraries(bench_analysis PRIVATE rockcreep_analysis benchmark::benchmark)
rockcreep_target_defaults(bench_analysis)

# Reference vs fast PSC creep scheme, to failure, with the ratio of mechanical steps (plain program).
add_executable(bench_creep_schemes creep_schemes.cc)
target_link_libraries(bench_creep_schemes PRIVATE rockcreep_coupling rockcreep_dem)
rockcreep_target_defaults(bench_creep_schemes)

# rockcreep's side of scripts/bench_peers.sh (Yade and ESyS-Particle on the same bonded specimen): builds
# the case's specimen from an exported packing, writes it for the peers and times rockcreep on it.
add_executable(peers_rockcreep peers_rockcreep.cc)
target_link_libraries(peers_rockcreep PRIVATE rockcreep_coupling rockcreep_dem)
rockcreep_target_defaults(peers_rockcreep)

# FEM benchmarks live beside it when the FEM is built.
file(GLOB fem_benchmarks CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fem_*.cc)
if(ROCKCREEP_WITH_FEM AND fem_benchmarks)
  foreach(src ${fem_benchmarks})
    get_filename_component(name ${src} NAME_WE)
    add_executable(bench_${name} ${src})
    target_link_libraries(bench_${name} PRIVATE rockcreep_fem benchmark::benchmark)
    target_include_directories(bench_${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/fem)  # shared test materials
  endforeach()
endif()
