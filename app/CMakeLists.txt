# spherecal_cli: the commands that do not render (check, simulate, calibrate, import) and what
# every command line shares. It links core and CLI11 only, so `spherecal` starts without VTK,
# OpenGL, GLFW or ImGui (checked below).
add_library(spherecal_cli STATIC
  commands.cc
  calibrate_command.cc
  calibration_flags.cc
  check_command.cc
  cli_common.cc
  import_command.cc
  simulate_command.cc
  verify_command.cc
  plan_command.cc
)
target_include_directories(spherecal_cli PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(spherecal_cli PUBLIC spherecal_core CLI11::CLI11)

# spherecal_app: the commands that render (report, gui), the GLFW/ImGui window, the headless
# EGL renderer; run by the spherecal-render executable that spherecal starts for them.
add_library(spherecal_app STATIC
  render_cli.cc
  report_command.cc
  egl_context.cc
  offscreen_window.cc
)
target_include_directories(spherecal_app PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(spherecal_app PUBLIC spherecal_cli spherecal_views glfw PkgConfig::IMGUI
  OpenGL::OpenGL OpenGL::EGL Threads::Threads ${CMAKE_DL_LIBS})
vtk_module_autoinit(TARGETS spherecal_app MODULES ${VTK_LIBRARIES})

# The operator's window (`spherecal gui`): app/gui/, one file per panel.
target_sources(spherecal_app PRIVATE
  gui_command.cc window_present.cc
  gui/app_state.cc gui/chart_view.cc gui/cloud_panel.cc gui/cloud_view.cc gui/compositor.cc gui/export.cc gui/export_panel.cc
  gui/frame_path.cc gui/gui_frame.cc gui/gui_views.cc gui/gui_views_camera.cc gui/imgui_draw.cc gui/layout.cc
  gui/overlay_layout.cc gui/panels.cc gui/pixel_rect.cc gui/progressive_view.cc gui/view_scheduler.cc
  gui/recent.cc gui/result_change.cc gui/review_panel.cc gui/samples_panel.cc gui/session_panel.cc gui/solve_panel.cc
  gui/solver.cc gui/window_panel.cc)
# The A/B comparison of two solves (the Solve panel's section, its numbers).
target_sources(spherecal_app PRIVATE gui/ab_compare.cc gui/compare_panel.cc)
# The background solver thread alone: it depends only on core (the tsan preset builds this test
# by itself, from the top-level CMakeLists.txt, and runs it under ThreadSanitizer).
spherecal_test(spherecal_solver_test SOURCES gui/solver_test.cc gui/solver.cc
  LIBS spherecal_core Threads::Threads)
spherecal_test(spherecal_gui_test
  SOURCES gui/app_state_test.cc gui/gui_app_test.cc gui/gui_views_test.cc gui/imgui_draw_test.cc gui/screenshot_test.cc
    gui/gui_clip_test.cc gui/overlay_layout_test.cc gui/gui_diagnosis_test.cc
    gui/compositor_test.cc gui/progressive_view_test.cc gui/view_scheduler_test.cc glew_shim.cc
  LIBS spherecal_app)
if(TARGET spherecal_gui_test)
  target_sources(spherecal_gui_test PRIVATE gui/gui_compare_test.cc)  # A/B comparison.
  target_link_options(spherecal_gui_test PRIVATE ${SPHERECAL_GLEW_SHIM_LINK_OPTIONS})
  # gui_clip_test.cc sees every text ImGui draws: ImDrawList::AddText (both overloads) and
  # ImGui::RenderTextEllipsis, called across libimgui.a's objects, go through its probes.
  target_link_options(spherecal_gui_test PRIVATE
    "LINKER:--wrap=_ZN10ImDrawList7AddTextEPK6ImFontfRK6ImVec2jPKcS7_fPK6ImVec4"
    "LINKER:--wrap=_ZN10ImDrawList7AddTextERK6ImVec2jPKcS4_"
    "LINKER:--wrap=_ZN5ImGui18RenderTextEllipsisEP10ImDrawListRK6ImVec2S4_ffPKcS6_PS3_")
  vtk_module_autoinit(TARGETS spherecal_gui_test MODULES ${VTK_LIBRARIES})
endif()
# spherecal itself loads no rendering library (VTK, GLFW, EGL, OpenGL, ImGui): the commands that
# do not render start in milliseconds; report and gui run in spherecal-render.
if(SPHERECAL_BUILD_TESTS)
  add_test(NAME spherecal_loads_no_rendering_library
    COMMAND sh -c "ldd \"$1\" > /dev/null && ! ldd \"$1\" | grep -E 'libvtk|libglfw|libEGL|libOpenGL|imgui'"
      sh $<TARGET_FILE:spherecal>)
endif()
# The window under Xvfb with real input events (xdotool); skipped (77) without them.
if(SPHERECAL_BUILD_TESTS)
  add_test(NAME spherecal_gui_xvfb
    COMMAND ${PROJECT_SOURCE_DIR}/tests/gui_xvfb_test.sh $<TARGET_FILE:spherecal>)
  set_tests_properties(spherecal_gui_xvfb PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300 LABELS xvfb
    RESOURCE_LOCK xvfb_display_99)
endif()

# glew_shim.cc must be compiled into each executable that renders (see the file), and its
# glewInit must be in the executable's dynamic symbol table so that VTK's call binds to it.
# ld exports it anyway when libvtkRenderingOpenGL2 is on the link line; say so explicitly.
set(SPHERECAL_GLEW_SHIM_LINK_OPTIONS "LINKER:--export-dynamic-symbol=glewInit")
add_executable(spherecal-render render_main.cc glew_shim.cc)
target_link_libraries(spherecal-render PRIVATE spherecal_app)
target_link_options(spherecal-render PRIVATE ${SPHERECAL_GLEW_SHIM_LINK_OPTIONS})
vtk_module_autoinit(TARGETS spherecal-render MODULES ${VTK_LIBRARIES})
add_executable(spherecal main.cc)
target_link_libraries(spherecal PRIVATE spherecal_cli)
add_dependencies(spherecal spherecal-render)  # It starts it for report and gui.

spherecal_test(spherecal_app_test
  SOURCES calibration_flags_test.cc offscreen_window_test.cc report_command_test.cc glew_shim.cc
    import_command_test.cc
  LIBS spherecal_app)
if(TARGET spherecal_app_test)
  target_link_options(spherecal_app_test PRIVATE ${SPHERECAL_GLEW_SHIM_LINK_OPTIONS})
  vtk_module_autoinit(TARGETS spherecal_app_test MODULES ${VTK_LIBRARIES})
endif()

# The window's VTK step (render after a camera move or a new selection, cached frame).
if(SPHERECAL_BUILD_BENCHMARKS)
  add_executable(spherecal_gui_benchmark gui/gui_benchmark.cc glew_shim.cc)
  target_link_libraries(spherecal_gui_benchmark PRIVATE spherecal_app benchmark::benchmark)
  target_compile_definitions(spherecal_gui_benchmark PRIVATE
    SPHERECAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_options(spherecal_gui_benchmark PRIVATE ${SPHERECAL_GLEW_SHIM_LINK_OPTIONS})
  vtk_module_autoinit(TARGETS spherecal_gui_benchmark MODULES ${VTK_LIBRARIES})
endif()
