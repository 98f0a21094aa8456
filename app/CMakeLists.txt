file(GLOB _app_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
if(NOT PALPATE_BUILD_GUI)
  # The desktop tool and the screenshot command need palpate_widgets (Qt, VTK).
  list(FILTER _app_srcs EXCLUDE REGEX "/(gui_[^/]*|cmd_render|cmd_figures)\\.cpp$")
endif()
add_executable(palpate ${_app_srcs})
target_include_directories(palpate PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(palpate PRIVATE palpate::core palpate::hardware palpate::study
                      palpate::study_external palpate::hardware_sim palpate::study_sim
                      CLI11::CLI11 nlohmann_json::nlohmann_json)
if(PALPATE_BUILD_GUI)
  target_link_libraries(palpate PRIVATE palpate::widgets)
  target_compile_definitions(palpate PRIVATE PALPATE_WITH_GUI=1)
  set_target_properties(palpate PROPERTIES AUTOMOC ON)
endif()
palpate_target_defaults(palpate)

# Resources are found at run time (resources.h): <prefix>/share/palpate beside an installed
# executable, the source tree's resources/ for the build tree.
include(GNUInstallDirs)
target_compile_definitions(palpate PRIVATE
  PALPATE_INSTALL_DATADIR="${CMAKE_INSTALL_DATADIR}"
  PALPATE_SOURCE_RESOURCES="${CMAKE_SOURCE_DIR}/resources")
install(TARGETS palpate RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${CMAKE_SOURCE_DIR}/resources/ DESTINATION ${CMAKE_INSTALL_DATADIR}/palpate)
install(FILES ${CMAKE_CURRENT_SOURCE_DIR}/palpate.desktop
        DESTINATION ${CMAKE_INSTALL_DATADIR}/applications)
