configure_file(${CMAKE_CURRENT_SOURCE_DIR}/version.h.in
               ${CMAKE_CURRENT_BINARY_DIR}/include/palpate/core/version.h @ONLY)
palpate_add_library(palpate_core palpate::core)
target_include_directories(palpate_core PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/include)
target_link_libraries(palpate_core
  PUBLIC palpate_pcl Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE OpenMP::OpenMP_CXX)
# The convex hull's qhull, which pcl::ConvexHull instantiated in scene.cpp calls (PCL_NO_PRECOMPILE).
find_library(PALPATE_QHULL_LIBRARY NAMES qhull_r REQUIRED)
target_link_libraries(palpate_core PRIVATE ${PALPATE_QHULL_LIBRARY})
# The loader of the PCL module (src/pcl_compute.cpp) looks in the installed library folder.
target_compile_definitions(palpate_core PRIVATE PALPATE_INSTALL_LIBDIR="${CMAKE_INSTALL_LIBDIR}")
target_link_libraries(palpate_core PRIVATE ${CMAKE_DL_LIBS})
add_subdirectory(pcl_compute)
palpate_precompile(palpate_core <nlohmann/json.hpp>)
# The files that instantiate PCL's templates themselves define PCL_NO_PRECOMPILE before PCL's
# headers, which the precompiled header would have included without it.
set_source_files_properties(
  src/scene.cpp src/convexity_segmentation.cpp src/grasp_candidates.cpp src/normals.cpp
  src/selection.cpp src/supervoxels.cpp src/scene_filters.cpp
  PROPERTIES SKIP_PRECOMPILE_HEADERS ON)
