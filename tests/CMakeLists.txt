find_package(GTest REQUIRED)
include(GoogleTest)

# Tests read their fixtures from the repository only.
set(PALPATE_TEST_DATA ${CMAKE_SOURCE_DIR}/tests/data)
set(PALPATE_SAMPLES ${CMAKE_SOURCE_DIR}/resources/samples)

# One test executable per library folder: tests/<lib>/test_*.cpp, labelled <lib>, linked with the
# libraries given. SLOW <regex> marks the test cases whose full names match as long: they run the
# palpate binary for minutes (kill-and-resume drills, the paper study's soak). They get the label
# "slow" as well, their own TIMEOUT (PALPATE_SLOW_TEST_TIMEOUT s) and one RESOURCE_LOCK (never two
# at once; each runs one process at a time, so the other tests run beside it: none of them
# depends on timing). `ctest -LE slow` leaves them out; scripts/test runs everything.
set(PALPATE_SLOW_TEST_TIMEOUT 3600 CACHE STRING "Timeout of each slow test (s)")
# `scripts/test` builds this: every suite and what the suites run (palpate, palpate-gui, the PCL
# module), not the benchmarks (CI builds those after the tests, .ci/run).
add_custom_target(palpate_tests)
function(palpate_add_test_suite lib)
  cmake_parse_arguments(A "" "SLOW" "" ${ARGN})
  file(GLOB _tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${lib}/test_*.cpp
                                     ${CMAKE_CURRENT_SOURCE_DIR}/${lib}/*_util.cpp)
  if(NOT _tests)
    return()
  endif()
  set(_target palpate_${lib}_tests)
  add_executable(${_target} ${_tests})
  target_link_libraries(${_target} PRIVATE ${A_UNPARSED_ARGUMENTS} GTest::gtest GTest::gtest_main
                                           GTest::gmock)
  target_include_directories(${_target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/${lib}
                                                ${CMAKE_CURRENT_SOURCE_DIR}/common)
  target_compile_definitions(${_target} PRIVATE
    PALPATE_TEST_DATA="${PALPATE_TEST_DATA}" PALPATE_SAMPLES="${PALPATE_SAMPLES}"
    PALPATE_BINARY="$<TARGET_FILE:palpate>")
  palpate_target_defaults(${_target})
  palpate_glue_optimization(${_target})
  palpate_link_pcl_compute(${_target})
  palpate_precompile(${_target} <gtest/gtest.h>)
  add_dependencies(palpate_tests ${_target})
  add_dependencies(${_target} palpate)  # CLI tests run the executable
  gtest_discover_tests(${_target} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${lib})
  if(A_SLOW)
    # gtest_discover_tests flattens list-valued PROPERTIES, so the two labels are set by a script
    # that CTest reads after the discovered tests (which it lists in ${_target}_TESTS).
    set(_script ${CMAKE_CURRENT_BINARY_DIR}/${_target}_slow.cmake)
    file(WRITE ${_script}
      "foreach(_t IN LISTS ${_target}_TESTS)\n"
      "  if(_t MATCHES \"${A_SLOW}\")\n"
      "    set_tests_properties(\${_t} PROPERTIES LABELS \"${lib};slow\"\n"
      "      TIMEOUT ${PALPATE_SLOW_TEST_TIMEOUT} RESOURCE_LOCK palpate_slow)\n"
      "  endif()\n"
      "endforeach()\n")
    set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${_script})
  endif()
endfunction()

palpate_add_test_suite(core palpate::core)
palpate_add_test_suite(hardware palpate::hardware palpate::hardware_sim)
# The camera tests serve the Kinova vision module's streams with an RTSP server of their own.
pkg_check_modules(GST_RTSP_SERVER REQUIRED IMPORTED_TARGET gstreamer-rtsp-server-1.0)
target_link_libraries(palpate_hardware_tests PRIVATE PkgConfig::GST_RTSP_SERVER palpate::gstreamer)
palpate_add_test_suite(study palpate::study palpate::study_sim palpate::study_external
                       SLOW "^(CrashSafety|Soak|ReferenceRunner)[.]")
# The study tests read stores in SQL through the library's private StoreSql (study/src).
target_include_directories(palpate_study_tests PRIVATE ${CMAKE_SOURCE_DIR}/study/src)
# A study captures from the wrist camera served by the hardware tests' RTSP server.
target_sources(palpate_study_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/hardware/rtsp_server_util.cpp)
target_include_directories(palpate_study_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/hardware)
target_link_libraries(palpate_study_tests PRIVATE PkgConfig::GST_RTSP_SERVER palpate::gstreamer)
palpate_add_test_suite(app palpate::core nlohmann_json::nlohmann_json)
# The install test installs this build into a temporary prefix.
target_compile_definitions(palpate_app_tests PRIVATE PALPATE_CMAKE="${CMAKE_COMMAND}"
                           PALPATE_BUILD_DIR="${CMAKE_BINARY_DIR}")
if(PALPATE_BUILD_GUI)  # the drawing commands' part (docs/architecture.md "The two executables")
  target_compile_definitions(palpate_app_tests PRIVATE
                             PALPATE_GUI_BINARY="$<TARGET_FILE:palpate-gui>")
endif()
if(PALPATE_BUILD_GUI)
  palpate_add_test_suite(widgets palpate::widgets palpate::study_sim Qt5::Test)
  target_precompile_headers(palpate_widgets_tests PRIVATE ${PALPATE_PCH_QT} <QTest>)
  # The main window's tests (test_main_window.cpp) build the desktop tool's window itself; its
  # resource paths come from tests/widgets/gui_resources_util.cpp (the source tree's resources/).
  target_sources(palpate_widgets_tests PRIVATE
    ${CMAKE_SOURCE_DIR}/app/src/gui_main_window.cpp ${CMAKE_SOURCE_DIR}/app/src/gui_study.cpp
    ${CMAKE_SOURCE_DIR}/app/src/gui_subject_mode.cpp ${CMAKE_SOURCE_DIR}/app/src/gui_inputs.cpp
    ${CMAKE_SOURCE_DIR}/app/src/gui_annotate.cpp ${CMAKE_SOURCE_DIR}/app/src/gui_annotate_study.cpp)
  # ... and capture_viewpoint.h, internal to the widgets library, is tested directly.
  target_include_directories(palpate_widgets_tests PRIVATE ${CMAKE_SOURCE_DIR}/app/src
                                                           ${CMAKE_SOURCE_DIR}/widgets/src)
  target_compile_definitions(palpate_widgets_tests PRIVATE
    PALPATE_RESOURCES="${CMAKE_SOURCE_DIR}/resources")
  set_target_properties(palpate_widgets_tests PROPERTIES AUTOMOC ON)
endif()

if(PALPATE_BUILD_BENCH)
  add_subdirectory(bench)
endif()
