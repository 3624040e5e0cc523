# spherecal_views: turns core results into VTK scenes and charts. No window code.
add_library(spherecal_views STATIC
  charts.cc
  cloud_scene.cc
  off_scale_labels.cc
  report_page.cc
  page_parts.cc
  verify_page.cc
  scene.cc
  style.cc
)
target_include_directories(spherecal_views PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(spherecal_views PUBLIC spherecal_core ${VTK_LIBRARIES})
vtk_module_autoinit(TARGETS spherecal_views MODULES ${VTK_LIBRARIES})

spherecal_test(spherecal_views_test
  SOURCES charts_test.cc cloud_scene_test.cc off_scale_labels_test.cc report_page_test.cc scene_test.cc
  style_test.cc
  LIBS spherecal_views)
if(TARGET spherecal_views_test)
  vtk_module_autoinit(TARGETS spherecal_views_test MODULES ${VTK_LIBRARIES})
endif()
