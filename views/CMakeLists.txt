# spherecal_views: turns core results into VTK scenes and charts. No window code.
add_library(spherecal_views STATIC
  placeholder.cc
)
target_include_directories(spherecal_views PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(spherecal_views PUBLIC spherecal_core ${VTK_LIBRARIES})
vtk_module_autoinit(TARGETS spherecal_views MODULES ${VTK_LIBRARIES})
