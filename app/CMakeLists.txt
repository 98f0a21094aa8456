# Two executables (docs/architecture.md "The two executables"): `palpate`, headless, and
# `palpate-gui`, the commands that draw (Qt, VTK), which `palpate gui|render|figures` and
# `palpate` alone run with the same arguments. A source's file name says which part it is in:
# gui_*.cpp, cmd_render.cpp and cmd_figures.cpp are palpate-gui's (their commands are listed in
# gui_commands.h), command_line.cpp and the helpers below are both's, every other cmd_*.cpp is
# palpate's.
include(GNUInstallDirs)
file(GLOB _app_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
set(_gui_regex "/(gui_[^/]*|cmd_render|cmd_figures)\\.cpp$")
set(_common_regex "/(command_line|cli_common|method_flags|resources)\\.cpp$")
set(_gui_srcs ${_app_srcs})
list(FILTER _gui_srcs INCLUDE REGEX "${_gui_regex}")
set(_common_srcs ${_app_srcs})
list(FILTER _common_srcs INCLUDE REGEX "${_common_regex}")
set(_headless_srcs ${_app_srcs})
list(FILTER _headless_srcs EXCLUDE REGEX "${_gui_regex}|${_common_regex}")

# What both executables share: the command line, its flags, the resources' location (and
# `palpate paths`, which resources.cpp registers).
add_library(palpate_app_common OBJECT ${_common_srcs})
target_include_directories(palpate_app_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(palpate_app_common PUBLIC palpate::core CLI11::CLI11
                                                nlohmann_json::nlohmann_json)
# Resources are found at run time (resources.h): <prefix>/share/palpate beside an installed
# executable, the source tree's resources/ for the build tree.
target_compile_definitions(palpate_app_common PUBLIC
  PALPATE_INSTALL_DATADIR="${CMAKE_INSTALL_DATADIR}"
  PALPATE_INSTALL_LIBEXECDIR="${CMAKE_INSTALL_LIBEXECDIR}"
  PALPATE_SOURCE_RESOURCES="${CMAKE_SOURCE_DIR}/resources")
palpate_target_defaults(palpate_app_common)
palpate_glue_optimization(palpate_app_common)
palpate_precompile(palpate_app_common ${PALPATE_PCH_CLI})

add_executable(palpate ${_headless_srcs})
target_link_libraries(palpate PRIVATE palpate_app_common palpate::core palpate::hardware
                      palpate::study palpate::study_external palpate::hardware_sim
                      palpate::study_sim)
palpate_target_defaults(palpate)
palpate_glue_optimization(palpate)
palpate_precompile(palpate ${PALPATE_PCH_CLI})
add_dependencies(palpate palpate_pcl_compute)  # loaded from beside it on first use
install(TARGETS palpate RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

if(PALPATE_BUILD_GUI)
  add_executable(palpate-gui ${_gui_srcs})
  target_link_libraries(palpate-gui PRIVATE palpate_app_common palpate::widgets
                        palpate::study_external palpate::hardware_sim palpate::study_sim)
  set_target_properties(palpate-gui PROPERTIES AUTOMOC ON)
  palpate_target_defaults(palpate-gui)
  palpate_glue_optimization(palpate-gui)
  palpate_precompile(palpate-gui ${PALPATE_PCH_CLI} ${PALPATE_PCH_QT} <QMainWindow> <QDockWidget>)
  # palpate knows the drawing commands and runs palpate-gui for them; building the user's
  # `palpate` builds both.
  target_compile_definitions(palpate PRIVATE PALPATE_WITH_GUI=1)
  add_dependencies(palpate palpate-gui)
  install(TARGETS palpate-gui RUNTIME DESTINATION ${CMAKE_INSTALL_LIBEXECDIR})
endif()

install(DIRECTORY ${CMAKE_SOURCE_DIR}/resources/ DESTINATION ${CMAKE_INSTALL_DATADIR}/palpate)
install(FILES ${CMAKE_CURRENT_SOURCE_DIR}/palpate.desktop
        DESTINATION ${CMAKE_INSTALL_DATADIR}/applications)
