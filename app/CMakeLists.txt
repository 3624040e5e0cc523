# spherecal_app: CLI commands, the GLFW/ImGui window, the headless EGL renderer.
add_library(spherecal_app STATIC
  commands.cc
  output_set.cc
  report_command.cc
  egl_context.cc
  offscreen_window.cc
)
target_include_directories(spherecal_app PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(spherecal_app PUBLIC spherecal_views CLI11::CLI11 glfw PkgConfig::IMGUI
  OpenGL::OpenGL OpenGL::EGL Threads::Threads ${CMAKE_DL_LIBS})
vtk_module_autoinit(TARGETS spherecal_app MODULES ${VTK_LIBRARIES})

# core/result_read.cc belongs to spherecal_core (no VTK); it is added from here so that
# core/CMakeLists.txt, which others are editing, stays untouched. Move it there when merging.
target_sources(spherecal_core PRIVATE ${PROJECT_SOURCE_DIR}/core/result_read.cc)

# glew_shim.cc must be compiled into each executable that renders (see the file), and its
# glewInit must be in the executable's dynamic symbol table so that VTK's call binds to it.
# ld exports it anyway when libvtkRenderingOpenGL2 is on the link line; say so explicitly.
set(SPHERECAL_GLEW_SHIM_LINK_OPTIONS "LINKER:--export-dynamic-symbol=glewInit")
add_executable(spherecal main.cc glew_shim.cc)
target_link_libraries(spherecal PRIVATE spherecal_app)
target_link_options(spherecal PRIVATE ${SPHERECAL_GLEW_SHIM_LINK_OPTIONS})
vtk_module_autoinit(TARGETS spherecal MODULES ${VTK_LIBRARIES})

spherecal_test(spherecal_app_test
  SOURCES commands_test.cc offscreen_window_test.cc report_command_test.cc glew_shim.cc
  LIBS spherecal_app)
if(TARGET spherecal_app_test)
  target_link_options(spherecal_app_test PRIVATE ${SPHERECAL_GLEW_SHIM_LINK_OPTIONS})
  vtk_module_autoinit(TARGETS spherecal_app_test MODULES ${VTK_LIBRARIES})
endif()
