# Benchmarks: Google Benchmark executables that print their figures.
add_executable(population_bench population_bench.cc)
target_link_libraries(population_bench PRIVATE clinker::population benchmark::benchmark
                                               clinker_compile_options)

# clinker::fracture: sample builder and static stiffness.
add_executable(bench_fracture fracture_bench.cc)
target_link_libraries(bench_fracture PRIVATE clinker::fracture benchmark::benchmark fmt::fmt
                                             clinker_compile_options)

# Bonded impact step (beams + contacts) at 260 um: `bench_impact [diameter_um] [steps] [threads]`.
add_executable(bench_impact impact_bench.cc)
target_link_libraries(bench_impact PRIVATE clinker::fracture fmt::fmt clinker_compile_options)

# Impact scans with damage diagnostics: `impact_scan key=value ...` (docs/fracture.md).
add_executable(impact_scan impact_scan.cc)
target_link_libraries(impact_scan PRIVATE clinker::fracture fmt::fmt clinker_compile_options)

# Cost of the collision ledger, side by side (docs/dem-benchmarks.md):
# `dem_ledger_bench [particles] [steps] [repeats]`.
add_executable(dem_ledger_bench dem_ledger_bench.cc)
target_link_libraries(dem_ledger_bench PRIVATE clinker::dem fmt::fmt clinker_compile_options)

# Mill DEM (issue 7): `bench_mill config.toml [--settle S] [--window S] [--threads N] [--set k=v]`,
# projects 20 drum revolutions / 0.5 s of planetary mill time from a timed window (docs/mill.md).
add_executable(bench_mill mill_bench.cc)
target_link_libraries(bench_mill PRIVATE clinker::mill fmt::fmt spdlog::spdlog
                                         clinker_compile_options)

# Cost of the per-pair contact-law switch against the single-law kernel, side by side
# (docs/dem.md, "Contact laws"): `dem_law_bench [particles] [steps] [repeats] [law]`.
add_executable(dem_law_bench dem_law_bench.cc)
target_link_libraries(dem_law_bench PRIVATE clinker::dem fmt::fmt clinker_compile_options)
