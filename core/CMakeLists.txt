configure_file(${CMAKE_CURRENT_SOURCE_DIR}/version.h.in
               ${CMAKE_CURRENT_BINARY_DIR}/include/palpate/core/version.h @ONLY)
palpate_add_library(palpate_core palpate::core)
target_include_directories(palpate_core PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/include)
target_link_libraries(palpate_core
  PUBLIC palpate_pcl Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE ${OpenCV_LIBS} OpenMP::OpenMP_CXX)
target_include_directories(palpate_core SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
