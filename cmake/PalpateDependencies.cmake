# Every dependency is a Debian 12 package; scripts/setup installs them.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
# The PCL components the libraries use (docs/architecture.md "The two executables").
set(PALPATE_PCL_COMPONENTS common io search kdtree octree features filters segmentation
    sample_consensus surface)
find_package(PCL 1.13 REQUIRED COMPONENTS ${PALPATE_PCL_COMPONENTS})
# OpenCV's core and imgproc only, at build time (the pads' colour map, hardware/tools/); not
# imgcodecs, which loads GDAL and over a
# hundred libraries more. The pressure images are written with libpng (libpng-dev).
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc)
find_package(PNG REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(OpenMP REQUIRED)
find_package(Threads REQUIRED)

# PCL exports its include dirs as a variable; wrap them in one interface target marked SYSTEM so
# that warnings in PCL/Boost headers do not drown ours. It links the components' own shared
# libraries, not ${PCL_LIBRARIES} nor PCL's imported pcl_<component> targets: those add every VTK
# module PCL was built with (rendering, GUISupportQt and so Qt), which the headless palpate must not
# load, and their include and Qt flags to every file that includes a PCL header. What the
# component libraries themselves need (pcl_io: VTK's IO and common modules) they load by their own
# DT_NEEDED entries.
add_library(palpate_pcl INTERFACE)
target_include_directories(palpate_pcl SYSTEM INTERFACE ${PCL_INCLUDE_DIRS})
foreach(_component IN LISTS PALPATE_PCL_COMPONENTS)
  string(TOUPPER ${_component} _upper)
  target_link_libraries(palpate_pcl INTERFACE ${PCL_${_upper}_LIBRARY})
endforeach()
target_link_libraries(palpate_pcl INTERFACE Boost::headers)
if(TARGET FLANN::FLANN)
  target_link_libraries(palpate_pcl INTERFACE FLANN::FLANN)
endif()
target_compile_definitions(palpate_pcl INTERFACE ${PCL_DEFINITIONS})

# Orocos KDL (liborocos-kdl-dev): its config only sets variables; wrap them in a target.
find_package(orocos_kdl REQUIRED)
find_library(PALPATE_KDL_LIBRARY NAMES ${orocos_kdl_LIBRARIES} orocos-kdl REQUIRED)
add_library(palpate_kdl INTERFACE)
add_library(palpate::kdl ALIAS palpate_kdl)
target_include_directories(palpate_kdl SYSTEM INTERFACE ${orocos_kdl_INCLUDE_DIRS})
target_link_libraries(palpate_kdl INTERFACE ${PALPATE_KDL_LIBRARY})

# libmodbus (libmodbus-dev) through pkg-config.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBMODBUS REQUIRED IMPORTED_TARGET libmodbus>=3.1)
add_library(palpate_modbus INTERFACE)
add_library(palpate::modbus ALIAS palpate_modbus)
target_link_libraries(palpate_modbus INTERFACE PkgConfig::LIBMODBUS)

# GStreamer (libgstreamer1.0-dev, libgstreamer-plugins-base1.0-dev): the Kinova wrist camera's
# RTSP streams. The plugins it loads at run time are listed in scripts/setup.
pkg_check_modules(GSTREAMER REQUIRED IMPORTED_TARGET
                  gstreamer-1.0>=1.20 gstreamer-app-1.0 gstreamer-video-1.0)
add_library(palpate_gstreamer INTERFACE)
add_library(palpate::gstreamer ALIAS palpate_gstreamer)
target_link_libraries(palpate_gstreamer INTERFACE PkgConfig::GSTREAMER)
