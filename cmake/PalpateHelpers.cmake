# Warnings and sanitizers for our own targets only (third-party headers are SYSTEM includes).
function(palpate_target_defaults target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wno-unknown-pragmas)
  if(PALPATE_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer)
    target_link_options(${target} PUBLIC -fsanitize=address,undefined)
  endif()
endfunction()

# Code that only drives the libraries (the command line's glue in app/, the tests' own code) is
# compiled at -O1 in an optimized build: it spends its time parsing options and calling the
# libraries, which keep the build type's -O3, and CLI11's and GoogleTest's inline code is
# generated again in every file (docs/architecture.md "Build time"). Other build types keep theirs.
function(palpate_glue_optimization target)
  target_compile_options(${target} PRIVATE $<$<CONFIG:Release>:-O1>)
endfunction()

# A library per folder: sources from <folder>/src, public headers in <folder>/include.
function(palpate_add_library name alias)
  file(GLOB_RECURSE _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
  if(NOT _srcs)
    # A folder whose issue has not landed yet: headers only.
    add_library(${name} INTERFACE)
    add_library(${alias} ALIAS ${name})
    target_include_directories(${name} INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
    return()
  endif()
  add_library(${name} STATIC ${_srcs})
  add_library(${alias} ALIAS ${name})
  target_include_directories(${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                     PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  palpate_target_defaults(${name})
endfunction()

# The PCL module (core/pcl_compute, docs/architecture.md "The two executables") linked into a
# program that does not sit beside it (the tests and benchmarks): recorded as needed although core
# refers to it only weakly, so core finds it in the process instead of on disk.
set(CMAKE_LINK_LIBRARY_USING_palpate_no_as_needed
    "LINKER:--push-state,--no-as-needed" "<LINK_ITEM>" "LINKER:--pop-state")
set(CMAKE_LINK_LIBRARY_USING_palpate_no_as_needed_SUPPORTED TRUE)
function(palpate_link_pcl_compute target)
  target_link_libraries(${target} PRIVATE "$<LINK_LIBRARY:palpate_no_as_needed,palpate_pcl_compute>")
endfunction()

# Precompiled headers (docs/architecture.md "Build time"): PCL's point types alone are about a sixth of
# a test file's compile time, and nearly every file of core, hardware, study and the tests
# includes them through palpate/core/types.h. Each target parses the headers it is given once.
# The fuzz build (clang, its own targets) uses none.
set(PALPATE_PCH_HEADERS <pcl/point_types.h> <pcl/point_cloud.h> <Eigen/Geometry>)
# What the command line (app/) and the drawing part (widgets/ with VTK and QCustomPlot, and
# palpate-gui) add to it.
set(PALPATE_PCH_CLI <CLI/CLI.hpp> <nlohmann/json.hpp>)
set(PALPATE_PCH_QT <nlohmann/json.hpp> <QWidget> <QVBoxLayout> <QLabel> <QPushButton> <QTimer>)
set(PALPATE_PCH_VTK <vtkNew.h> <vtkSmartPointer.h> <vtkRenderer.h> <vtkPolyData.h> <vtkActor.h>
    <qcustomplot.h>)
function(palpate_precompile target)
  target_precompile_headers(${target} PRIVATE ${PALPATE_PCH_HEADERS} ${ARGN})
endfunction()
