# spherecal_core: data model, I/O, geometry, fitting, solvers, evaluation, simulator.
# Links Eigen, Ceres, OpenCV and nlohmann-json only; never VTK, GLFW or ImGui.
add_library(spherecal_core STATIC
  arc_fit.cc
  base_cloud.cc
  calibration.cc
  diagnosis.cc
  methods.cc
  review_io.cc
  signs.cc
  evaluation.cc
  file_output.cc
  hand_eye.cc
  refine.cc
  import_pairing.cc
  import_poses.cc
  import_poses_csv.cc
  import_poses_fanuc.cc
  import_poses_kuka.cc
  import_poses_rapid.cc
  import_poses_ur.cc
  import_profiles.cc
  filestorage_guards.cc
  import_text.cc
  pose.cc
  program_writer.cc
  result_io.cc
  result_read.cc
  session.cc
  session_io.cc
  simulator.cc
  verdict.cc
  verify.cc
  plan.cc
)
target_include_directories(spherecal_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(spherecal_core PUBLIC Eigen3::Eigen Ceres::ceres opencv_core
  nlohmann_json::nlohmann_json)

spherecal_test(spherecal_core_test
  SOURCES arc_fit_test.cc base_cloud_test.cc calibration_test.cc diagnosis_test.cc evaluation_test.cc file_output_test.cc
    pose_test.cc session_io_test.cc
    cost_functions_test.cc hand_eye_test.cc methods_test.cc refine_test.cc review_io_test.cc signs_test.cc verdict_test.cc
    simulator_test.cc import_test.cc
    verify_test.cc plan_test.cc
    program_writer_test.cc
  LIBS spherecal_core)

if(SPHERECAL_BUILD_BENCHMARKS)
  add_executable(spherecal_core_benchmark core_benchmark.cc calibration_benchmark.cc)
  target_link_libraries(spherecal_core_benchmark PRIVATE spherecal_core benchmark::benchmark)
endif()
