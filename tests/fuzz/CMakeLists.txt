# libFuzzer targets (SPHERECAL_FUZZ, the fuzz preset; scripts/fuzz.sh builds and runs them).
# One executable per parser; README.md says what each input means and where the seeds come from.
# ctest replays each target's regression inputs (regressions/NAME/) and its raw seed files once.

set(SPHERECAL_FUZZ_TARGETS "")

# spherecal_fuzz_target(NAME SOURCE [DEFINITIONS ...]): executable NAME_fuzz.
function(spherecal_fuzz_target name source)
  add_executable(${name}_fuzz ${source})
  target_link_libraries(${name}_fuzz PRIVATE spherecal_core)
  target_compile_definitions(${name}_fuzz PRIVATE ${ARGN})
  target_link_options(${name}_fuzz PRIVATE -fsanitize=fuzzer)
  set(SPHERECAL_FUZZ_TARGETS ${SPHERECAL_FUZZ_TARGETS} ${name} PARENT_SCOPE)
endfunction()

spherecal_fuzz_target(session session_fuzz.cc)
spherecal_fuzz_target(profile_csv profile_csv_fuzz.cc)
spherecal_fuzz_target(profile_filestorage profile_file_fuzz.cc SPHERECAL_FUZZ_PROFILE_CSV=0)
spherecal_fuzz_target(profile_import_csv profile_file_fuzz.cc SPHERECAL_FUZZ_PROFILE_CSV=1)
spherecal_fuzz_target(pose_fanuc pose_fuzz.cc SPHERECAL_FUZZ_POSE_NAME="prog.ls")
spherecal_fuzz_target(pose_kuka pose_fuzz.cc SPHERECAL_FUZZ_POSE_NAME="prog.dat")
spherecal_fuzz_target(pose_abb pose_fuzz.cc SPHERECAL_FUZZ_POSE_NAME="prog.mod")
spherecal_fuzz_target(pose_ur pose_fuzz.cc SPHERECAL_FUZZ_POSE_NAME="prog.script")
spherecal_fuzz_target(pose_csv pose_fuzz.cc SPHERECAL_FUZZ_POSE_NAME="poses.csv")

# Raw seed files (used as they are; scripts/fuzz.sh also builds the session target's combined
# seeds): tests/corpus/ (scripts/make-corpus.py: CASE/session/ for the session reader,
# CASE/input/ for the importer), tests/fixtures/import/, resources/sample-session/. Globs are
# evaluated at configure time (scripts/fuzz.sh configures on every run); links are left out
# (the corpus has broken and looping ones on purpose).
set(src ${PROJECT_SOURCE_DIR})
set(corpus ${src}/tests/corpus)
set(fixtures ${src}/tests/fixtures/import)
macro(spherecal_fuzz_seeds var)
  file(GLOB ${var} ${ARGN})
  foreach(f ${${var}})
    if(IS_SYMLINK ${f} OR IS_DIRECTORY ${f})
      list(REMOVE_ITEM ${var} ${f})
    endif()
  endforeach()
endmacro()
spherecal_fuzz_seeds(seeds_session ${corpus}/*/session/session.json
  ${src}/resources/sample-session/session.json)
spherecal_fuzz_seeds(seeds_profile_csv ${corpus}/*/session/profiles/*.csv ${fixtures}/profile*.csv)
spherecal_fuzz_seeds(seeds_profile_filestorage ${fixtures}/profile*.yaml ${fixtures}/profile*.yml
  ${fixtures}/profile*.xml ${corpus}/*/input/profiles/*.yaml ${corpus}/*/input/profiles/*.yml
  ${corpus}/*/input/profiles/*.xml ${corpus}/*/input/profiles/*.json
  ${corpus}/_valid/*/input/profiles/*.yaml ${corpus}/_valid/*/input/profiles/*.xml)
spherecal_fuzz_seeds(seeds_profile_import_csv ${fixtures}/profile*.csv
  ${corpus}/*/input/profiles/*.csv ${corpus}/_valid/*/input/profiles/*.csv)
spherecal_fuzz_seeds(seeds_pose_fanuc ${fixtures}/*.ls ${corpus}/*/input/*.ls
  ${corpus}/_valid/*/input/*.ls)
spherecal_fuzz_seeds(seeds_pose_kuka ${fixtures}/*.dat ${corpus}/*/input/*.dat
  ${corpus}/_valid/*/input/*.dat)
spherecal_fuzz_seeds(seeds_pose_abb ${fixtures}/*.mod ${corpus}/*/input/*.mod
  ${corpus}/_valid/*/input/*.mod)
spherecal_fuzz_seeds(seeds_pose_ur ${fixtures}/*.script ${fixtures}/ur_* ${corpus}/*/input/*.script
  ${corpus}/_valid/*/input/*.script)
spherecal_fuzz_seeds(seeds_pose_csv ${fixtures}/*.csv ${fixtures}/*.txt ${corpus}/*/input/*.csv
  ${corpus}/_valid/*/input/*.csv)

foreach(name ${SPHERECAL_FUZZ_TARGETS})
  spherecal_fuzz_seeds(regressions ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name}/*)
  spherecal_fuzz_seeds(extra_seeds ${CMAKE_CURRENT_SOURCE_DIR}/seeds/${name}/*)
  set(inputs ${regressions} ${seeds_${name}} ${extra_seeds})
  list(REMOVE_DUPLICATES inputs)
  if(inputs)
    # Files (not folders) as arguments: libFuzzer runs each once and writes nothing.
    add_test(NAME fuzz_${name}_replay COMMAND ${name}_fuzz -rss_limit_mb=2048 ${inputs})
    set_tests_properties(fuzz_${name}_replay PROPERTIES TIMEOUT 300)
  endif()
endforeach()
