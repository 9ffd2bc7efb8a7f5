# clinker::dem: the DEM engine (particles, neighbour lists, contact laws, walls, integrator,
# collision ledger, checkpoints) and `clinker bench granular`.
add_library(clinker_dem
  contact_laws.cc neighbor_list.cc pair_search_wide.cc particles.cc simulation.cc walls.cc
  checkpoint.cc
  batch_kernel.cc batch_linear.cc granular_bench.cc bench_command.cc)
add_library(clinker::dem ALIAS clinker_dem)
target_include_directories(clinker_dem PUBLIC ${PROJECT_SOURCE_DIR}/lib)
target_link_libraries(clinker_dem
  PUBLIC clinker::core OpenMP::OpenMP_CXX CLI11::CLI11
  PRIVATE clinker_compile_options)
# sqrt without errno lets the compiler inline it and drop unused energy terms in the pair loop;
# without trapping math it may evaluate both arms of a select, which lets it vectorise the
# batched contact law (batch_kernel.h). Neither option changes a result (no reassociation, no
# contraction, IEEE rounding kept). -ffp-contract=off: GCC's default for C++ is to fuse a * b + c
# where the target has FMA (the batched law's AVX-512 clone: avx512f implies fma), which would
# round differently from the scalar law; off, every clone rounds as the generic loop does.
target_compile_options(clinker_dem PRIVATE -fno-math-errno -fno-trapping-math -ffp-contract=off)

clinker_add_gtest(clinker_dem_test
  SOURCES contact_test.cc physics_test.cc threads_test.cc memory_test.cc checkpoint_test.cc
    pair_law_test.cc batch_kernel_test.cc adhesion_test.cc
  LIBS clinker::dem
  LABELS unit)

# The Hertz-Mindlin law's friction energy (contact_laws.h, tangential_step_dissipation).
clinker_add_gtest(clinker_dem_friction_test
  SOURCES friction_energy_test.cc
  LIBS clinker::dem
  LABELS unit)

clinker_add_gtest(clinker_dem_lammps_test
  SOURCES lammps_agreement_test.cc
  LIBS clinker::dem
  LABELS regression)
target_compile_definitions(clinker_dem_lammps_test PRIVATE
  CLINKER_LMP="${CLINKER_LMP_EXECUTABLE}"
  CLINKER_GRANBED_INPUT="${PROJECT_SOURCE_DIR}/bench/lammps/in.granbed"
  CLINKER_CHUTE_INPUT="${PROJECT_SOURCE_DIR}/bench/lammps/in.chute")
