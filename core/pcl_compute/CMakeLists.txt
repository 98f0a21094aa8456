# libpalpate_pcl_compute.so: PCL's supervoxels, LCCP and VFH, the only part of Palpate linked
# against PCL's segmentation and features libraries, which take longer to load than the rest of a
# headless command together. core loads it on first use (src/pcl_compute.cpp; docs/architecture.md
# "The two executables"). Built beside palpate in the build tree, installed in <libdir>/palpate.
add_library(palpate_pcl_compute SHARED pcl_compute_module.cpp)
target_include_directories(palpate_pcl_compute PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../src)
target_link_libraries(palpate_pcl_compute PRIVATE palpate_pcl Eigen3::Eigen)
set_target_properties(palpate_pcl_compute PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/app
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
palpate_target_defaults(palpate_pcl_compute)
install(TARGETS palpate_pcl_compute LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/palpate)
