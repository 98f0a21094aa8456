cmake_minimum_required(VERSION 3.25)
# C is enabled because Debian's VTK config references MPI::MPI_C (see docs/method.md).
project(palpate VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(PALPATE_BUILD_TESTS "Build the unit and integration tests" ON)
option(PALPATE_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(PALPATE_BUILD_GUI "Build the Qt/VTK desktop tool" ON)
option(PALPATE_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
# Fuzz build (tests/fuzz, scripts/fuzz): libFuzzer targets for the file and wire-format readers,
# with ASan + UBSan. Builds only those readers, nothing else; needs clang.
option(PALPATE_BUILD_FUZZ "Build only the libFuzzer targets in tests/fuzz (clang)" OFF)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  # The sloppiness ccache needs to cache files compiled with a precompiled header (ccache(1),
  # "Precompiled headers"; cmake/PalpateHelpers.cmake, palpate_precompile).
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CMAKE_COMMAND} -E env
                                  CCACHE_SLOPPINESS=pch_defines,time_macros ${CCACHE_PROGRAM})
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

if(PALPATE_SANITIZE)
  # Eigen turns its "malloc is already aligned" shortcut off under ASan; Debian's PCL was built
  # with it on, and the two allocators meeting in one std::vector is a bad free. glibc's and ASan's
  # malloc both return 16-byte-aligned memory on x86_64, so keep Eigen's shortcut on everywhere.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()
if(PALPATE_BUILD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "PALPATE_BUILD_FUZZ needs clang (libFuzzer), but the C++ compiler is "
                        "${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER}. Configure a separate "
                        "build folder with -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang, "
                        "or run scripts/fuzz, which does.")
  endif()
  # The same Eigen/PCL allocator rule as PALPATE_SANITIZE (see above).
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
  include(cmake/PalpateHelpers.cmake)
  add_subdirectory(tests/fuzz)  # finds only the dependencies of the readers it fuzzes
  return()
endif()

# Every executable records only the shared libraries it uses (a library listed for one command's
# sake costs every command its load time otherwise; docs/architecture.md "The two executables").
add_link_options(LINKER:--as-needed)
include(GNUInstallDirs)
include(cmake/PalpateHelpers.cmake)
include(cmake/PalpateDependencies.cmake)

add_subdirectory(core)
add_subdirectory(hardware)
add_subdirectory(study)
if(PALPATE_BUILD_GUI)
  add_subdirectory(widgets)
endif()
add_subdirectory(app)

# A .deb for the lab's robot PC: `cpack -G DEB` in the build folder. Its dependencies are what the
# installed files need at run time, not the build list of scripts/setup: the shared libraries
# the binary links, found by dpkg-shlibdeps (PCL, VTK, Qt, OpenCV, KDL, libmodbus, SQLiteCpp,
# yaml-cpp, GStreamer, ...), plus the GStreamer plugins KinovaCamera loads by name at run time,
# which no linker sees (hardware/src/kinova_camera.cpp: rtspsrc, rtph264depay and rtpgstdepay are
# in -good, avdec_h264 in -libav, videoconvert and appsink in -base).
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS
    "gstreamer1.0-plugins-base, gstreamer1.0-plugins-good, gstreamer1.0-libav")
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME palpate)
set(CPACK_PACKAGE_CONTACT "Palpate developers")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "Tactile saliency, tactile grasp poses and human-baseline studies on a Kinova Gen3")
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
include(CPack)

if(PALPATE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
