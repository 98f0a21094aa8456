# palpate_hardware_sim: the simulated devices (arm, depth camera, Hand-E model in process and
# behind a pseudo-terminal, tactile pads and their contact with a mesh, the rig that wires them).
# Linked by the app and the tests, never by a production library (docs/architecture.md
# "Simulation").
palpate_add_library(palpate_hardware_sim palpate::hardware_sim)
target_link_libraries(palpate_hardware_sim
  PUBLIC palpate::hardware
  PRIVATE OpenMP::OpenMP_CXX Threads::Threads)
# openpty() lives in libutil on glibc < 2.34 (Debian 12 has 2.36, where it is in libc; harmless).
target_link_libraries(palpate_hardware_sim PRIVATE util)
