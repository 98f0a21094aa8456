# palpate_widgets: the Qt/VTK views and panels (docs/architecture.md "How code is shaped", Qt/VTK).
# Nothing below this folder includes a Qt or VTK header.

# Imported targets are made global so that app/ and tests/ (sibling folders) can link them.
set(CMAKE_FIND_PACKAGE_TARGETS_GLOBAL ON)
find_package(Qt5 5.15 REQUIRED COMPONENTS Core Gui Widgets OpenGL Svg PrintSupport Test)
find_package(VTK 9.1 REQUIRED COMPONENTS
  CommonCore CommonColor CommonDataModel CommonTransforms FiltersCore FiltersSources
  RenderingCore RenderingOpenGL2 RenderingFreeType RenderingAnnotation InteractionStyle
  GUISupportQt IOImage)
find_package(X11 REQUIRED)  # the offscreen renderer checks that a display answers before VTK does
find_library(QCUSTOMPLOT_LIBRARY NAMES QCustomPlot REQUIRED)  # libqcustomplot-dev (Qt5 build)
find_path(QCUSTOMPLOT_INCLUDE_DIR qcustomplot.h REQUIRED)
add_library(palpate_qcustomplot INTERFACE)
target_include_directories(palpate_qcustomplot SYSTEM INTERFACE ${QCUSTOMPLOT_INCLUDE_DIR})
target_link_libraries(palpate_qcustomplot INTERFACE ${QCUSTOMPLOT_LIBRARY} Qt5::PrintSupport)
# QCustomPlot's header uses Qt's shared-library import macros.
target_compile_definitions(palpate_qcustomplot INTERFACE QCUSTOMPLOT_USE_LIBRARY)

palpate_add_library(palpate_widgets palpate::widgets)
# AUTOMOC only sees headers that are sources of the target.
file(GLOB _widget_headers CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/include/palpate/widgets/*.h ${CMAKE_CURRENT_SOURCE_DIR}/src/*.h)
target_sources(palpate_widgets PRIVATE ${_widget_headers})
set_target_properties(palpate_widgets PROPERTIES AUTOMOC ON)
target_link_libraries(palpate_widgets
  PUBLIC palpate::study Qt5::Widgets palpate_qcustomplot
  PRIVATE Qt5::OpenGL Qt5::Svg ${VTK_LIBRARIES} X11::X11)
# VTK headers are third-party: keep their warnings out of ours.
get_target_property(_vtk_inc VTK::CommonCore INTERFACE_INCLUDE_DIRECTORIES)
target_include_directories(palpate_widgets SYSTEM PRIVATE ${_vtk_inc})
# The headers nearly every file here parses (Qt's widgets, VTK's data and rendering basics,
# QCustomPlot's one large header), once per target (cmake/PalpateHelpers.cmake).
palpate_precompile(palpate_widgets ${PALPATE_PCH_QT} ${PALPATE_PCH_VTK})
# Registers VTK's object-factory overrides (OpenGL2 render window, FreeType text, ...).
vtk_module_autoinit(TARGETS palpate_widgets MODULES ${VTK_LIBRARIES})
