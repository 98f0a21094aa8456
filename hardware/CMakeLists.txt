# palpate_hardware: device interfaces (arm, gripper, tactile pads, camera), the real drivers (the
# Hand-E over libmodbus, the file camera, the Kinova wrist camera over RTSP), Gen3 kinematics with its reachability map and prehensile probing. KDL, libmodbus
# and GStreamer are PRIVATE: no public header includes them. The simulated devices are in sim/
# (palpate_hardware_sim); docs/architecture.md "Libraries and layers" says what each may use.
palpate_add_library(palpate_hardware palpate::hardware)
target_link_libraries(palpate_hardware
  PUBLIC palpate::core
  PRIVATE palpate::kdl palpate::modbus palpate::gstreamer opencv_core opencv_imgproc PNG::PNG
          Threads::Threads
          OpenMP::OpenMP_CXX)
target_include_directories(palpate_hardware SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
palpate_precompile(palpate_hardware)

add_subdirectory(sim)
