# clinker::mill: mill geometries, collision energy spectra, empirical mill relations.
add_library(clinker_mill spectrum.cc spectrum_peaks.cc spectrum_match.cc power_correlation.cc
  charge_shape.cc charge_shape_series.cc power_check.cc mill_config.cc mill_model.cc mill_run.cc mill_checkpoint.cc
  snapshots.cc stl.cc mesh_liner.cc liner_mesh.cc)
add_library(clinker::mill ALIAS clinker_mill)
target_include_directories(clinker_mill PUBLIC ${PROJECT_SOURCE_DIR}/lib)
target_link_libraries(clinker_mill PUBLIC clinker::core clinker::dem PRIVATE NLopt::nlopt OpenMP::OpenMP_CXX clinker_compile_options)

clinker_add_gtest(clinker_mill_test SOURCES spectrum_test.cc spectrum_peaks_test.cc spectrum_match_test.cc
  contact_validation_test.cc wall_core_test.cc charge_shape_test.cc LIBS clinker::mill LABELS unit)
target_compile_definitions(clinker_mill_test PRIVATE MILL_DATA_DIR="${PROJECT_SOURCE_DIR}/data/mills")

# `clinker mill`, linked into the CLI.
add_library(clinker_mill_cli mill_command.cc)
target_link_libraries(clinker_mill_cli PUBLIC clinker::mill CLI11::CLI11
  PRIVATE clinker_compile_options)
target_include_directories(clinker_mill_cli PUBLIC ${PROJECT_SOURCE_DIR}/lib)

clinker_add_gtest(clinker_mill_stl_test SOURCES stl_test.cc LIBS clinker::mill LABELS unit)

clinker_add_gtest(clinker_mill_run_test SOURCES mill_run_test.cc mill_restart_test.cc
  LIBS clinker::mill
  LABELS regression)
target_compile_definitions(clinker_mill_run_test PRIVATE
  CLINKER_TESTS_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")

# `clinker mill sweep` through the executable: 1 rank against 2 MPI ranks.
clinker_add_gtest(clinker_mill_sweep_test SOURCES mill_sweep_test.cc LIBS clinker::core
  LABELS regression)
target_compile_definitions(clinker_mill_sweep_test PRIVATE
  CLINKER_EXE="$<TARGET_FILE:clinker>" MILL_DATA_DIR="${PROJECT_SOURCE_DIR}/data/mills"
  CLINKER_TESTS_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
add_dependencies(clinker_mill_sweep_test clinker)
