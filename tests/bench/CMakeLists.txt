find_package(benchmark REQUIRED)
file(GLOB _benches CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
if(NOT PALPATE_BUILD_GUI)
  list(FILTER _benches EXCLUDE REGEX "/bench_(picking|annotation_brush)\\.cpp$")  # widgets
endif()
foreach(_src ${_benches})
  get_filename_component(_name ${_src} NAME_WE)
  add_executable(${_name} ${_src})
  target_link_libraries(${_name} PRIVATE palpate::core palpate::hardware palpate::study
                        palpate::hardware_sim palpate::study_sim
                        benchmark::benchmark)
  target_compile_definitions(${_name} PRIVATE
    PALPATE_TEST_DATA="${PALPATE_TEST_DATA}" PALPATE_SAMPLES="${PALPATE_SAMPLES}")
  palpate_target_defaults(${_name})
  palpate_link_pcl_compute(${_name})
  if(_name MATCHES "^bench_(picking|annotation_brush)$")
    target_link_libraries(${_name} PRIVATE palpate::widgets Qt5::Test)
  endif()
  if(_name STREQUAL "bench_picking")
    # It drives the live widget's render window (frame timing) through VTK itself; core no longer
    # passes VTK's include paths along (docs/architecture.md "The two executables").
    find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore RenderingCore)
    target_link_libraries(${_name} PRIVATE VTK::CommonCore VTK::RenderingCore)
  endif()
endforeach()

# Not a benchmark: image measures of the subject view's screenshots (docs/subject_view.md).
if(PALPATE_BUILD_GUI)
  add_executable(view_metrics ${CMAKE_CURRENT_SOURCE_DIR}/view_metrics.cpp)
  target_link_libraries(view_metrics PRIVATE palpate::widgets)
  palpate_target_defaults(view_metrics)
  palpate_link_pcl_compute(view_metrics)
endif()
