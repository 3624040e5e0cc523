# Whole-program tests and studies.
add_executable(spherecal_accuracy_study accuracy_study.cc)
target_link_libraries(spherecal_accuracy_study PRIVATE spherecal_core)
