# clinker::core: units, configs, HDF5 files, CSV, materials, logging, progress, errors.
add_library(clinker_core
  config.cc csv.cc gnuplot.cc h5.cc h5_digest.cc log.cc materials.cc mpi_session.cc output_path.cc
  progress.cc
  sha256.cc units.cc
  ${CLINKER_VERSION_CC})
add_dependencies(clinker_core clinker_version_file)
add_library(clinker::core ALIAS clinker_core)
target_include_directories(clinker_core PUBLIC ${PROJECT_SOURCE_DIR}/lib)
target_compile_definitions(clinker_core PRIVATE
  CLINKER_DEFAULT_DATA_DIR="${CLINKER_DATA_DIR}")
target_link_libraries(clinker_core
  PUBLIC fmt::fmt spdlog::spdlog
  PRIVATE tomlplusplus::tomlplusplus HDF5::HDF5 MPI::MPI_CXX clinker_compile_options)

clinker_add_gtest(clinker_core_test
  SOURCES units_test.cc config_test.cc h5_test.cc h5_digest_test.cc csv_test.cc progress_test.cc materials_test.cc sha256_test.cc
  LIBS clinker::core HDF5::HDF5
  LABELS unit)
target_compile_definitions(clinker_core_test PRIVATE
  CLINKER_TEST_DATA_DIR="${CLINKER_DATA_DIR}")
