# Whole-program tests (the executable as a user runs it) and studies.
spherecal_test(spherecal_cli_test SOURCES cli_test.cc LIBS nlohmann_json::nlohmann_json)
if(TARGET spherecal_cli_test)
  target_compile_definitions(spherecal_cli_test PRIVATE SPHERECAL_EXE="$<TARGET_FILE:spherecal>")
  add_dependencies(spherecal_cli_test spherecal)
endif()

# The malformed-input corpus (tests/corpus/, made by scripts/make-corpus.py).
spherecal_test(spherecal_corpus_test SOURCES corpus_test.cc LIBS)
if(TARGET spherecal_corpus_test)
  target_compile_definitions(spherecal_corpus_test PRIVATE SPHERECAL_EXE="$<TARGET_FILE:spherecal>")
  add_dependencies(spherecal_corpus_test spherecal)
endif()

# The same corpus as user nobody when the tests run as root (root ignores permissions: the
# unreadable-input and read-only-folder cases only bind a user; issue 20). Skipped (77) when
# nobody cannot reach the build folder.
if(TARGET spherecal_corpus_test)
  add_test(NAME CorpusAsUser
    COMMAND ${PROJECT_SOURCE_DIR}/scripts/as-user.sh $<TARGET_FILE:spherecal_corpus_test>)
  set_tests_properties(CorpusAsUser PROPERTIES SKIP_RETURN_CODE 77 LABELS long)
endif()

# No NaN or Inf in any output of any test session; numerical faults are exit 3 (issue #7).
spherecal_test(spherecal_output_scan_test SOURCES output_scan_test.cc
  LIBS nlohmann_json::nlohmann_json)
if(TARGET spherecal_output_scan_test)
  target_compile_definitions(spherecal_output_scan_test PRIVATE
    SPHERECAL_EXE="$<TARGET_FILE:spherecal>")
  add_dependencies(spherecal_output_scan_test spherecal)
endif()

# Uncertainty coverage over many simulated sessions (METHOD and README: "coverage study").
spherecal_test(spherecal_coverage_test SOURCES coverage_test.cc LIBS spherecal_core LABELS long)

# The study behind the README's accuracy table: spherecal_accuracy_study [N] [methods...]
add_executable(spherecal_accuracy_study accuracy_study.cc)
target_link_libraries(spherecal_accuracy_study PRIVATE spherecal_core)

# The study behind the README's verdict table: spherecal_verdict_study [SEEDS] [v]
add_executable(spherecal_verdict_study verdict_study.cc)
target_link_libraries(spherecal_verdict_study PRIVATE spherecal_core)

# The study behind the README's verify table: spherecal_verify_study [SEEDS] [POSES] [v] [sphere-moved]
add_executable(spherecal_verify_study verify_study.cc)
target_link_libraries(spherecal_verify_study PRIVATE spherecal_core)

# The study behind the README's plan table: spherecal_plan_study [SEEDS] [SAMPLES] [FIRST_SEED] [v]
add_executable(spherecal_plan_study plan_study.cc)
target_link_libraries(spherecal_plan_study PRIVATE spherecal_core)
