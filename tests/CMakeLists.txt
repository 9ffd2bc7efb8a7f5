# Tests that span modules: the `clinker` command as a user runs it.
set(CLINKER_EXE $<TARGET_FILE:clinker>)

# clinker_cli_test(name EXIT status [MATCH regex] ARGS ...): runs `clinker ARGS` and checks the
# exit status and (optionally) that the combined output matches `regex`.
function(clinker_cli_test name)
  cmake_parse_arguments(ARG "" "EXIT;MATCH" "ARGS;FILES;FILE_MATCH" ${ARGN})
  add_test(NAME cli.${name}
    COMMAND ${CMAKE_COMMAND} -DEXE=${CLINKER_EXE} "-DARGS=${ARG_ARGS}" -DEXIT=${ARG_EXIT}
            "-DMATCH=${ARG_MATCH}" "-DFILES=${ARG_FILES}" "-DFILE_MATCH=${ARG_FILE_MATCH}"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/run_cli.cmake)
  set_tests_properties(cli.${name} PROPERTIES LABELS regression)
endfunction()

clinker_cli_test(help EXIT 0 MATCH "info.*md.*calibrate.*fragment.*kernels.*mill.*predict.*scale.*run.*bench"
  ARGS --help)
clinker_cli_test(no_subcommand EXIT 2 MATCH "subcommand" ARGS)
clinker_cli_test(unknown_subcommand EXIT 2 ARGS frobnicate)
clinker_cli_test(version EXIT 0 MATCH "clinker [0-9]+\\.[0-9]+\\.[0-9]+" ARGS --version)
clinker_cli_test(info EXIT 0
  MATCH "Table A1.*105 ± 5 GPa.*Table A2.*296 GPa.*2.4 GPa.*MDIPA.*95.80"
  ARGS info)
clinker_cli_test(info_libraries EXIT 0 MATCH "Ceres +2\\..*LAMMPS +20[0-9]+" ARGS info --libraries)
clinker_cli_test(info_print_config EXIT 0 MATCH "beam_length = '5 um'" ARGS info --print-config)
clinker_cli_test(info_bad_override EXIT 1
  MATCH "--set: phases.C3S.dem.beam_length = \"-5 um\": must be > 0"
  ARGS info --set "phases.C3S.dem.beam_length=\"-5 um\"")
clinker_cli_test(info_missing_materials EXIT 1 MATCH "/nonexistent.toml: no such config file"
  ARGS info --materials /nonexistent.toml)
clinker_cli_test(kernels_missing_config EXIT 1 MATCH "no such config file"
  ARGS kernels build /nonexistent.toml -o x.h5)
# clinker md (issue #10): a real LAMMPS run from the shipped CaO demo, the workflows not built,
# and a bad config.
clinker_cli_test(md_relax EXIT 0 MATCH "relaxed: a = 4.808[45]"
  ARGS md relax ${CLINKER_DATA_DIR}/md/cao.toml -o ${CMAKE_CURRENT_BINARY_DIR}/md_relax.h5)
clinker_cli_test(md_agglomerate_hydroxylated_needs_step EXIT 1
  MATCH "surface = \"hydroxylated\": the cleaved faces end in .*give \\[agglomerate.hydroxylation\\]"
  ARGS md agglomerate ${CLINKER_DATA_DIR}/md/cao.toml -o ${CMAKE_CURRENT_BINARY_DIR}/x.h5
       --set agglomerate.surface=\"hydroxylated\")
clinker_cli_test(md_agglomerate_grinding_aid_needs_lj_mineral EXIT 1
  MATCH "molecules can be combined only with a Lennard-Jones mineral force field"
  ARGS md agglomerate ${CLINKER_DATA_DIR}/md/cao.toml -o ${CMAKE_CURRENT_BINARY_DIR}/x.h5
       --set agglomerate.surface=\"grinding_aid\" --set agglomerate.molecule=\"TEA\"
       --set agglomerate.dosage=\"0.2mg/m^2\")
clinker_cli_test(md_adsorb_print_config EXIT 0 MATCH "molecule = .TEA."
  ARGS md adsorb ${CLINKER_DATA_DIR}/md/portlandite_grinding_aid.toml --print-config)
clinker_cli_test(md_adsorb_unknown_molecule EXIT 1 MATCH "molecule \"XYZ\": no file"
  ARGS md adsorb ${CLINKER_DATA_DIR}/md/portlandite_grinding_aid.toml
       -o ${CMAKE_CURRENT_BINARY_DIR}/x.h5 --set adsorb.molecule=\"XYZ\")
clinker_cli_test(md_adsorb_negative_temperature EXIT 1 MATCH "adsorb.*temperature"
  ARGS md adsorb ${CLINKER_DATA_DIR}/md/portlandite_grinding_aid.toml
       -o ${CMAKE_CURRENT_BINARY_DIR}/x.h5 --set adsorb.temperature=\"-5K\")
# Counts and Miller indices are whole numbers: a fraction is refused, not cut to an int.
clinker_cli_test(md_cleave_fractional_lateral EXIT 1
  MATCH "cleave.lateral = \\[ 2.5, 1 \\]: must be whole numbers: two repeats \\[na, nb\\]"
  ARGS md cleave ${CLINKER_DATA_DIR}/md/cao.toml -o ${CMAKE_CURRENT_BINARY_DIR}/x.h5
       --set cleave.lateral=[2.5,1])
clinker_cli_test(md_cleave_fractional_miller_index EXIT 1
  MATCH "cleave.hkl = \\[ 0.5, 0, 1 \\]: must be whole numbers: three Miller indices"
  ARGS md cleave ${CLINKER_DATA_DIR}/md/cao.toml -o ${CMAKE_CURRENT_BINARY_DIR}/x.h5
       --set cleave.hkl=[0.5,0,1])
clinker_cli_test(md_bad_forcefield EXIT 1 MATCH "force field \"nope\": no file"
  ARGS md relax ${CLINKER_DATA_DIR}/md/cao.toml -o ${CMAKE_CURRENT_BINARY_DIR}/x.h5
       --set forcefield.name=\"nope\")
clinker_cli_test(md_lammps_input_error EXIT 1
  MATCH "LAMMPS stopped: ERROR.*input .*relax.in"
  ARGS md relax ${CMAKE_CURRENT_SOURCE_DIR}/md/broken_data.toml
       -o ${CMAKE_CURRENT_BINARY_DIR}/md_broken.h5)
clinker_cli_test(md_relax_cif EXIT 0 MATCH "relaxed: a = 4.808[45]"
  ARGS md relax ${CMAKE_CURRENT_SOURCE_DIR}/md/cao_cif.toml
       -o ${CMAKE_CURRENT_BINARY_DIR}/md_relax_cif.h5)
# A user-supplied force-field file (the path for INTERFACE C3S/C3A parameters): the portlandite
# subset of ClayFF as a user file gives the shipped ClayFF lattice (a = 3.5664 A).
clinker_cli_test(md_user_forcefield EXIT 0 MATCH "relaxed: a = 3.566[3-5]"
  ARGS md relax ${CMAKE_CURRENT_SOURCE_DIR}/md/portlandite_user_ff.toml
       -o ${CMAKE_CURRENT_BINARY_DIR}/md_user_ff.h5)
clinker_cli_test(md_liquid_print_config EXIT 0 MATCH "molecules = 48"
  ARGS md liquid ${CLINKER_DATA_DIR}/md/liquid_glycerine.toml --print-config)
clinker_cli_test(md_liquid_anneal_below_temperature EXIT 1
  MATCH "anneal_temperature.*above \\[liquid\\] temperature"
  ARGS md liquid ${CLINKER_DATA_DIR}/md/liquid_glycerine.toml
       --set "liquid.anneal_temperature=\"200 K\"" -o ${CMAKE_CURRENT_BINARY_DIR}/md_liquid_bad.h5)
clinker_cli_test(md_liquid_anneal_runs EXIT 0 MATCH "MEG liquid at 298.15 K: density"
  ARGS md liquid ${CMAKE_CURRENT_SOURCE_DIR}/md/liquid_anneal_smoke.toml
       -o ${CMAKE_CURRENT_BINARY_DIR}/md_liquid_anneal.h5
  FILES ${CMAKE_CURRENT_BINARY_DIR}/md_liquid_anneal.lammps/liquid.in
  FILE_MATCH "npt temp 400 400 .* run 100 unfix md fix md all npt temp 400 298.15 .* run 100 unfix md fix md all npt temp 298.15 298.15 .* run 200 ")

# clinker fragment (issue #4): build works on the shipped configs; impact checks its input
# (the impact itself is tested in lib/fracture/bonded_test.cc).
set(FRACTURE_CONFIGS ${PROJECT_SOURCE_DIR}/data/fracture)
clinker_cli_test(fragment_build_print_config EXIT 0
  MATCH "off_lattice_gap_tolerance = '2 um'.*microstructure = 'polycrystal_amorphous'"
  ARGS fragment build ${FRACTURE_CONFIGS}/polycrystal_amorphous.toml --print-config)
clinker_cli_test(fragment_build_small EXIT 0
  MATCH "elements +[0-9]+.*beams +[0-9]+.*C3A 2[12]\\.[0-9]+ %"
  ARGS fragment build ${FRACTURE_CONFIGS}/polycrystal_amorphous.toml --set sample.diameter=60um
       --set grains.mean_diameter=20um -o ${CMAKE_CURRENT_BINARY_DIR}/fragment_small.h5)
clinker_cli_test(fragment_build_bad_value EXIT 1
  MATCH "sample.microstructure = \"glass\""
  ARGS fragment build ${FRACTURE_CONFIGS}/monocrystal.toml --set sample.microstructure=glass -o x.h5)
clinker_cli_test(fragment_impact_bad_energy EXIT 1
  MATCH "--energy = \"1.2 m\""
  ARGS fragment impact sample.h5 --energy "1.2 m" -o impact.h5)
clinker_cli_test(fragment_impact_missing_sample EXIT 1
  MATCH "nosuch_sample.h5"
  ARGS fragment impact nosuch_sample.h5 --energy 1.2mJ -o impact.h5)
clinker_cli_test(fragment_show_missing_impact EXIT 1
  MATCH "nosuch_impact.h5"
  ARGS fragment show nosuch_impact.h5)
# A figure into a directory that does not exist stops with the reason (it was a gnuplot warning
# and exit 0, no figure).
clinker_cli_test(mill_show_figure_in_missing_directory EXIT 1
  MATCH "/nonexistent/spectra.svg: cannot write the figure: /nonexistent is not a directory"
  ARGS mill show ${PROJECT_SOURCE_DIR}/data/spectra/p6_400rpm.h5 -o /nonexistent/spectra.svg)
# A run's outputs are checked before it runs (a chamber takes hours; until the twenty-first
# session the spectrum's directory was found missing after the run): the spectrum, the
# checkpoint and the snapshots' directory. The small drum runs 5 s, then fails otherwise.
clinker_cli_test(mill_run_output_in_missing_directory EXIT 1
  MATCH "/nonexistent/x.h5: the directory /nonexistent does not exist"
  ARGS mill run ${CMAKE_CURRENT_SOURCE_DIR}/data/small_lifter_drum.toml -o /nonexistent/x.h5)
clinker_cli_test(mill_run_snapshots_in_missing_directory EXIT 1
  MATCH "/nonexistent/snaps: the directory /nonexistent does not exist"
  ARGS mill run ${CMAKE_CURRENT_SOURCE_DIR}/data/small_lifter_drum.toml
       -o ${CMAKE_CURRENT_BINARY_DIR}/x.h5 --snapshots /nonexistent/snaps)

# clinker predict (issue #8): the shipped examples run and report; bad input fails clearly.
clinker_cli_test(predict_p6_batch EXIT 0
  MATCH "batch.*t = 60 min.*parametric Austin rates.*wrote .*p6_batch.h5"
  ARGS predict ${PROJECT_SOURCE_DIR}/data/examples/p6_batch_austin.toml
       -o ${CMAKE_CURRENT_BINARY_DIR}/p6_batch.h5)
clinker_cli_test(predict_cement_circuit_austin EXIT 0
  MATCH "closed_circuit.*product.*circulating load.*mass balance error"
  ARGS predict ${PROJECT_SOURCE_DIR}/data/examples/cement_closed_circuit_austin.toml
       -o ${CMAKE_CURRENT_BINARY_DIR}/cement_closed_circuit_austin.h5)
# The DEM circuit (chamber spectra + shipped kernel) converges and reports its energy budget.
clinker_cli_test(predict_cement_circuit EXIT 0
  MATCH "closed_circuit.*product.*circulating load.*rates from spectrum.*energy budget"
  ARGS predict ${PROJECT_SOURCE_DIR}/data/examples/cement_closed_circuit.toml
       --set prediction.uncertainty_samples=0
       -o ${CMAKE_CURRENT_BINARY_DIR}/cement_closed_circuit.h5)
clinker_cli_test(predict_print_config EXIT 0 MATCH "mode = 'batch'"
  ARGS predict ${PROJECT_SOURCE_DIR}/data/examples/p6_batch.toml --print-config)
clinker_cli_test(predict_bad_override EXIT 1
  MATCH "breakage.a = \"-1 1/min\": must be > 0"
  ARGS predict ${PROJECT_SOURCE_DIR}/data/examples/p6_batch_austin.toml --set "breakage.a=\"-1 1/min\""
       -o ${CMAKE_CURRENT_BINARY_DIR}/never.h5)
clinker_cli_test(predict_additive_without_energy EXIT 1 MATCH "TEA.*no agglomeration energy"
  ARGS predict ${PROJECT_SOURCE_DIR}/data/examples/p6_batch.toml
       --set "grinding_aid.additive=\"TEA\"" --set "grinding_aid.dosage=\"200 g/t\""
       --set "grinding_aid.reference_loading=\"0.2 mg/m^2\"" -o ${CMAKE_CURRENT_BINARY_DIR}/never.h5)
# clinker calibrate material (issue #6): a real one-phase fit on a small box, and bad configs.
set(CALIB ${PROJECT_SOURCE_DIR}/data/calibration/paper_table_a2.toml)
clinker_cli_test(calibrate_material_print_config EXIT 0 MATCH "preset = .paper_table_a2."
  ARGS calibrate material ${CALIB} --print-config)
clinker_cli_test(calibrate_material_c3s EXIT 0
  MATCH "C3S +poisson_ratio +0.100 +0.020 +0.10[0-9] ± [0-9.]+ +-?[0-9.]+% +yes.*NOT calibrated: ultimate strength"
  ARGS calibrate material ${CALIB} --set "calibration.phases=\"C3S\"" --set calibration.replicas=1
       --set "sample.box=[\"30 um\", \"30 um\", \"60 um\"]" --set targets.ultimate_strength.use=false
       -o ${CMAKE_CURRENT_BINARY_DIR}/calibrated_c3s.toml
  FILES ${CMAKE_CURRENT_BINARY_DIR}/calibrated_c3s.toml
  FILE_MATCH "beam_diameter = '[0-9.]+ um'.*beam_poisson_ratio = '0.28'")
# nu^b free with D^b held: nu^b acts through the beams' torsion only, so nu = 0.1 is out of
# reach (status 3), the conditioning says why, and the file records the nu^b it ended at.
clinker_cli_test(calibrate_material_free_beam_poisson_ratio EXIT 3
  MATCH "nu\\^b = 0.28 .start.*D\\^b = 3 um .fixed. +nu\\^b = 0.[0-9]+ .free.*C3S +poisson_ratio .* NO .*warning: beam_poisson_ratio barely moves any target.*singular values"
  ARGS calibrate material ${CALIB} --set "calibration.phases=\"C3S\"" --set calibration.replicas=1
       --set "sample.box=[\"30 um\", \"30 um\", \"60 um\"]" --set targets.ultimate_strength.use=false
       --set parameters.beam_diameter.free=false --set parameters.beam_poisson_ratio.free=true
       -o ${CMAKE_CURRENT_BINARY_DIR}/calibrated_free_nu.toml)
# nu = 0.1 needs D^b above 3.5 um: D^b stops on its bound, E is still met, nu fails: status 3.
clinker_cli_test(calibrate_material_unreachable_nu EXIT 3
  MATCH "C3S +youngs_modulus .* yes .*C3S +poisson_ratio .* NO .*did not reach every tolerance"
  ARGS calibrate material ${CALIB} --set "calibration.phases=\"C3S\"" --set calibration.replicas=1
       --set "sample.box=[\"30 um\", \"30 um\", \"60 um\"]"
       --set "parameters.beam_diameter.upper=\"3.5 um\"" --set targets.ultimate_strength.use=false
       -o ${CMAKE_CURRENT_BINARY_DIR}/calibrated_unreachable.toml)
clinker_cli_test(calibrate_material_bounds_crossed EXIT 1
  MATCH "parameters.beam_diameter.upper.*bounds crossed"
  ARGS calibrate material ${CALIB} --set "parameters.beam_diameter.upper=\"0.5 um\""
       -o ${CMAKE_CURRENT_BINARY_DIR}/never.toml)
clinker_cli_test(calibrate_material_unknown_parameter EXIT 1 MATCH "parameters.weibull_k"
  ARGS calibrate material ${CALIB} --set parameters.weibull_k.lower=1
       -o ${CMAKE_CURRENT_BINARY_DIR}/never.toml)
clinker_cli_test(calibrate_material_tolerance_unit EXIT 1 MATCH "targets.youngs_modulus.tolerance"
  ARGS calibrate material ${CALIB} --set "targets.youngs_modulus.tolerance=\"10 m\""
       -o ${CMAKE_CURRENT_BINARY_DIR}/never.toml)
# Strength: theta_th of C3S fitted to Table A2's 2.4 GPa with compression tests of a
# 20 x 20 x 40 um box (1 s each), and the thresholds in the calibrated file.
clinker_cli_test(calibrate_material_strength_c3s EXIT 0
  MATCH "note: targets.fracture_energy_ratio is off in this run: it needs two phases. parameters.strain_threshold is held.*C3S +eps_th = 0.025 +theta_th = [0-9.]+ deg[*].*C3S +ultimate_strength +2.400 GPa +0.120 GPa +[0-9.]+ GPa ± [0-9.]+ +-?[0-4][.][0-9]+% +yes.*work of fracture"
  ARGS calibrate material ${CALIB} --set "calibration.phases=\"C3S\"" --set calibration.replicas=1
       --set "sample.box=[\"30 um\", \"30 um\", \"60 um\"]"
       --set "strength_test.box=[\"20 um\", \"20 um\", \"40 um\"]" --set strength_test.strain_rate=8e4
       --set strength_test.tension_strain_rate=8e4 --set strength_test.max_evaluations=10
       -o ${CMAKE_CURRENT_BINARY_DIR}/calibrated_strength.toml)
# The fracture-energy ratio: C3A's eps_th and theta_th fitted to its sigma_max and to C3S's
# work of fracture over the cleavage-energy ratio 1340/1260 (20 um boxes, 1 replica).
clinker_cli_test(calibrate_material_fracture_energy_ratio EXIT 0
  MATCH "C3A +work_of_fracture +[0-9.]+ J/m\\^2 .* yes +C3S W_f / 1.0635.*singular values.*work-of-fracture ratio 1.0[3-9]"
  ARGS calibrate material ${CALIB} --set calibration.replicas=1 --set calibration.multiphase_check=false
       --set "sample.box=[\"20 um\", \"20 um\", \"40 um\"]"
       --set "strength_test.box=[\"20 um\", \"20 um\", \"40 um\"]" --set strength_test.strain_rate=8e4
       --set strength_test.tension_strain_rate=8e4 --set strength_test.max_evaluations=30
       -o ${CMAKE_CURRENT_BINARY_DIR}/calibrated_ratio.toml)
# About 30 s of CPU (2.5 min under load): slow.
set_tests_properties(cli.calibrate_material_fracture_energy_ratio PROPERTIES LABELS "regression;slow")
clinker_cli_test(calibrate_material_ratio_needs_free_strain EXIT 1
  MATCH "fracture_energy_ratio needs parameters.strain_threshold.free = true"
  ARGS calibrate material ${CALIB} --set parameters.strain_threshold.free=false
       -o ${CMAKE_CURRENT_BINARY_DIR}/never.toml)
clinker_cli_test(calibrate_material_scatter_needs_value EXIT 1 MATCH "targets.strength_scatter.value.*must be given"
  ARGS calibrate material ${CALIB} --set targets.strength_scatter.weight=1
       -o ${CMAKE_CURRENT_BINARY_DIR}/never.toml)
clinker_cli_test(calibrate_material_two_free_thresholds EXIT 1
  MATCH "phase C3S: 2 free strength parameters .strain_threshold, bending_threshold. but 1 strength target"
  ARGS calibrate material ${CALIB} --set targets.fracture_energy_ratio.use=false
       -o ${CMAKE_CURRENT_BINARY_DIR}/never.toml)
clinker_cli_test(calibrate_material_free_weibull_needs_scatter EXIT 1
  MATCH "2 free strength parameters .bending_threshold, weibull_shape. but 1 strength target"
  ARGS calibrate material ${CALIB} --set parameters.weibull_shape.free=true
       -o ${CMAKE_CURRENT_BINARY_DIR}/never.toml)
clinker_cli_test(calibrate_material_too_many_parameters EXIT 1 MATCH "2 free parameters but 1 targets"
  ARGS calibrate material ${CALIB} --set targets.poisson_ratio.use=false
       -o ${CMAKE_CURRENT_BINARY_DIR}/never.toml)
# clinker calibrate pbm (issue #8): recovers a = 2 1/min from synthetic batch PSDs; on the paper's
# Table 1 it names the agglomeration energy that is missing.
clinker_cli_test(calibrate_pbm_batch EXIT 0 MATCH "a +(2|1\\.99999[0-9]*|2\\.00000[0-9]*) ± .*1/min"
  ARGS calibrate pbm ${CMAKE_CURRENT_SOURCE_DIR}/data/pbm_fit_batch.toml
       -o ${CMAKE_CURRENT_BINARY_DIR}/pbm_fit.h5)
# A closed circuit's product PSD (synthetic, made at cut 22 um, sharpness 2.5, bypass 0.15):
# the separator's parameters recovered from another start (within 1e-3: the CSV's digits).
clinker_cli_test(calibrate_pbm_circuit EXIT 0
  MATCH "cut_size +22\\.0[0-9]* ± .*sharpness +2\\.500?[0-9]* ± .*bypass +0\\.1(50|49[89])[0-9]* ± .*fitted circuit: circulating load"
  ARGS calibrate pbm ${CMAKE_CURRENT_SOURCE_DIR}/data/pbm_fit_circuit.toml
       -o ${CMAKE_CURRENT_BINARY_DIR}/pbm_fit_circuit.h5)
clinker_cli_test(calibrate_pbm_circuit_needs_circuit EXIT 1
  MATCH "mode = .batch.: fit.kind = .circuit_psd. needs a prediction with mode = .closed_circuit."
  ARGS calibrate pbm ${CMAKE_CURRENT_SOURCE_DIR}/data/pbm_fit_circuit.toml
       --set "fit.prediction=\"../../data/examples/p6_batch_austin.toml\""
       -o ${CMAKE_CURRENT_BINARY_DIR}/never.h5)
clinker_cli_test(calibrate_pbm_table1_needs_energies EXIT 1
  MATCH "fit.energies.MDIPA: is missing.*not in the paper's text"
  ARGS calibrate pbm ${CMAKE_CURRENT_SOURCE_DIR}/data/pbm_fit_table1.toml
       -o ${CMAKE_CURRENT_BINARY_DIR}/never.h5)

# clinker bench (issue #3).
clinker_cli_test(bench_granular EXIT 0 MATCH "particle_steps_per_s=[0-9.e+]+ *$"
  ARGS bench granular --particles 500 --steps 20 --threads 2)
clinker_cli_test(bench_chute EXIT 0 MATCH "list_builds=[1-9].*particle_steps_per_s=[0-9.e+]+ *$"
  ARGS bench chute --particles 500 --steps 120 --threads 2)
clinker_cli_test(bench_bonded EXIT 0 MATCH "beam_updates_per_s=[0-9.e+]+ *$"
  ARGS bench bonded --diameter 30um --steps 20 --threads 2)
clinker_cli_test(bench_granular_bad_particles EXIT 1 MATCH "--particles 0: must be >= 1"
  ARGS bench granular --particles 0 --steps 10)

# clinker scale (issue #9): the report holds every section and its figures inline.
set(SCALE_OUT ${CMAKE_CURRENT_BINARY_DIR}/scale_report)
clinker_cli_test(scale_report EXIT 0 MATCH "lab speed [0-9.]+ rpm.*wrote .*report.html"
  ARGS scale ${PROJECT_SOURCE_DIR}/data/scaling/p6_sweep_check.toml -o ${SCALE_OUT}
  FILES ${SCALE_OUT}/report.md ${SCALE_OUT}/report.html ${SCALE_OUT}/spectra.svg
  FILE_MATCH "## Speed match.*interpolated.*## Predictions.*Industrial.*## Equivalents.*## Assumptions.*do not depend on the mill speed.*## Provenance.*SHA-256.*[0-9a-f][0-9a-f][0-9a-f][0-9a-f][0-9a-f][0-9a-f][0-9a-f][0-9a-f]"
             "<svg.*lab 220 rpm.*lab at [0-9]+ rpm.*<svg"
             "<svg.*<path")
# The demo report: lab predictions at each chamber's matched speed, from interpolated lab spectra.
set(SCALE_DEM ${CMAKE_CURRENT_BINARY_DIR}/scale_dem_lab)
clinker_cli_test(scale_dem_lab EXIT 0 MATCH "wrote .*report.html"
  ARGS scale ${PROJECT_SOURCE_DIR}/data/scaling/demo.toml -o ${SCALE_DEM}
  FILES ${SCALE_DEM}/report.md ${SCALE_DEM}/lab_prediction_p6_400rpm.h5
  FILE_MATCH "speed matched to ..p6_400rpm.*interpolated bin by bin.*## Equivalents.*at p6_400rpm's speed . ..[0-9]+[.][0-9].. . [0-9]+[.][0-9]+ ."
             "HDF")
clinker_cli_test(scale_bad_sweep EXIT 1 MATCH "lab.spectra.*two speeds or more"
  ARGS scale ${PROJECT_SOURCE_DIR}/data/scaling/p6_sweep_check.toml
       --set "lab.spectra=[\"../spectra/p6_400rpm.h5\"]" -o ${CMAKE_CURRENT_BINARY_DIR}/never)

# The shipped spectrum and kernel make a prediction out of the box, and it says what it
# extrapolated.
clinker_cli_test(predict_dem_example EXIT 0
  MATCH "t = 60 min.*kernel sizes 30 um to 80 um: [0-9]+ classes below and [0-9]+ above were extrapolated"
  ARGS predict ${PROJECT_SOURCE_DIR}/data/examples/p6_batch.toml
       -o ${CMAKE_CURRENT_BINARY_DIR}/p6_dem.h5)

# Beyond the kernel's trusted sizes e50 follows breakage.size_extrapolation (docs/kernels.md):
# the note names the rule; "refuse" stops at set-up with the key, the file and the range.
# (No ';' in a MATCH: the argument parser splits it there and the rest is never checked.)
clinker_cli_test(predict_size_extrapolation_note EXIT 0
  MATCH "size law trusted [0-9.]+ um to [0-9.]+ um .simulated sizes 30 um to 80 um.. breakage.size_extrapolation = .vogel_peukert.: beyond it e50 ~ 1/d from its value at the nearest trusted edge"
  ARGS predict ${PROJECT_SOURCE_DIR}/data/examples/p6_batch.toml --set prediction.plots=false
       -o ${CMAKE_CURRENT_BINARY_DIR}/p6_dem_vp.h5)
clinker_cli_test(predict_size_extrapolation_refuse EXIT 1
  MATCH "breakage.size_extrapolation = .refuse.: kernel .*clinker_[a-z]+[.]h5 is trusted from [0-9.]+ to [0-9.]+ um"
  ARGS predict ${PROJECT_SOURCE_DIR}/data/examples/p6_batch.toml
       --set "breakage.size_extrapolation=\"refuse\"" -o ${CMAKE_CURRENT_BINARY_DIR}/never.h5)

# Lab spectra run on demand: runs at the initial speeds, then at the matched speed.
set(SCALE_OD ${CMAKE_CURRENT_BINARY_DIR}/scale_on_demand)
clinker_cli_test(scale_on_demand EXIT 0 MATCH "lab speed (3[6-9][0-9]|4[0-3][0-9])\\.[0-9] rpm"
  ARGS scale ${PROJECT_SOURCE_DIR}/data/scaling/p6_on_demand_check.toml -o ${SCALE_OD}
  FILES ${SCALE_OD}/report.md ${SCALE_OD}/lab_runs/lab_300.0rpm.h5
  FILE_MATCH "run on demand.*\\| 300.0 \\| initial sweep.*refine P6 at 400 rpm" "HDF")
clinker_cli_test(scale_on_demand_bad_speed EXIT 1
  MATCH "lab.initial_speeds.*700 rpm is outside the machine's range"
  ARGS scale ${PROJECT_SOURCE_DIR}/data/scaling/p6_on_demand_check.toml
       --set "lab.initial_speeds=[\"300 rpm\", \"700 rpm\"]" -o ${CMAKE_CURRENT_BINARY_DIR}/never)

# clinker run (issue #9): up-to-date checks, downstream re-runs, resuming a killed run.
add_test(NAME cli.shipped_spectra
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/shipped_spectra_test.sh ${CLINKER_EXE} ${PROJECT_SOURCE_DIR}/data)
set_tests_properties(cli.shipped_spectra PROPERTIES LABELS regression)
add_test(NAME cli.pipeline_stages
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/pipeline_test.sh ${CLINKER_EXE} ${PROJECT_SOURCE_DIR}/data)
set_tests_properties(cli.pipeline_stages PROPERTIES LABELS regression)

# Checkpoints and --restart through the executable (issues #3, #4): SIGKILL after a checkpoint,
# then a restart gives the same output file as an uninterrupted run.
clinker_add_gtest(clinker_restart_cli_test
  SOURCES restart_cli_test.cc
  LIBS clinker::core
  LABELS regression)
target_compile_definitions(clinker_restart_cli_test PRIVATE
  CLINKER_EXE="$<TARGET_FILE:clinker>"
  FRACTURE_CONFIG="${PROJECT_SOURCE_DIR}/data/fracture/polycrystal_amorphous.toml"
  CLINKER_TESTS_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
add_dependencies(clinker_restart_cli_test clinker)
