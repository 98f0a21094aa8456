# palpate_hardware: device interfaces (arm, gripper, tactile pads, camera), the real drivers (the
# Hand-E over libmodbus, the file camera, the Kinova wrist camera over RTSP), Gen3 kinematics with its reachability map and prehensile probing. KDL, libmodbus
# and GStreamer are PRIVATE: no public header includes them. The simulated devices are in sim/
# (palpate_hardware_sim); docs/architecture.md "Libraries and layers" says what each may use.
palpate_add_library(palpate_hardware palpate::hardware)
target_link_libraries(palpate_hardware
  PUBLIC palpate::core
  PRIVATE palpate::kdl palpate::modbus palpate::gstreamer PNG::PNG
          Threads::Threads
          OpenMP::OpenMP_CXX)
# The pads' colour map: OpenCV's inferno as a table generated at build time (tools/), so that
# palpate loads no OpenCV at run time.
add_executable(palpate_inferno_table tools/inferno_table.cpp)
target_link_libraries(palpate_inferno_table PRIVATE opencv_core opencv_imgproc)
target_include_directories(palpate_inferno_table SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
set(_inferno ${CMAKE_CURRENT_BINARY_DIR}/generated/inferno_table.h)
add_custom_command(OUTPUT ${_inferno}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/generated
  COMMAND palpate_inferno_table ${_inferno}
  DEPENDS palpate_inferno_table VERBATIM)
target_sources(palpate_hardware PRIVATE ${_inferno})
target_include_directories(palpate_hardware PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
palpate_precompile(palpate_hardware)

add_subdirectory(sim)
