# libFuzzer targets (PALPATE_BUILD_FUZZ, clang only; scripts/fuzz configures, builds and runs them).
#
# To keep the fuzz build lean (CI: 2 cores), the targets do not link the whole palpate_core /
# palpate_hardware / palpate_study libraries: each reader is compiled from its own sources into a
# small instrumented static library, with only the dependencies those sources use. A link error
# here means a reader grew a new dependency: add its source file to the list below.

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(PCL 1.13 REQUIRED COMPONENTS common io kdtree)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(yaml-cpp REQUIRED)

set(_src ${CMAKE_SOURCE_DIR})
# Instrumentation for our code: coverage feedback for libFuzzer, and ASan + UBSan with every UBSan
# report fatal, so that undefined behaviour counts as a crash.
set(PALPATE_FUZZ_FLAGS -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
                       -fno-omit-frame-pointer -g)

add_library(palpate_fuzz_pcl INTERFACE)
target_include_directories(palpate_fuzz_pcl SYSTEM INTERFACE ${PCL_INCLUDE_DIRS})
target_link_libraries(palpate_fuzz_pcl INTERFACE ${PCL_LIBRARIES})
target_compile_definitions(palpate_fuzz_pcl INTERFACE ${PCL_DEFINITIONS})

configure_file(${_src}/core/version.h.in
               ${CMAKE_CURRENT_BINARY_DIR}/include/palpate/core/version.h @ONLY)

function(palpate_fuzz_library name)
  cmake_parse_arguments(A "" "" "SOURCES;INCLUDES;LINK" ${ARGN})
  add_library(${name} STATIC ${A_SOURCES})
  target_include_directories(${name} PUBLIC ${A_INCLUDES})
  target_link_libraries(${name} PUBLIC ${A_LINK})
  target_compile_options(${name} PRIVATE ${PALPATE_FUZZ_FLAGS})
  palpate_target_defaults(${name})
endfunction()

# Cloud and grasp-pool readers (palpate_core subset).
palpate_fuzz_library(palpate_fuzz_core
  SOURCES ${_src}/core/src/error.cpp ${_src}/core/src/types.cpp ${_src}/core/src/cloud_io.cpp
          ${_src}/core/src/cloud_file_check.cpp ${_src}/core/src/grasp_pool_io.cpp
          ${_src}/core/src/system_limits.cpp ${_src}/core/src/json_files.cpp
          ${_src}/core/src/safe_files.cpp ${_src}/core/src/cloud_grid.cpp
  INCLUDES ${_src}/core/include ${_src}/core/src ${CMAKE_CURRENT_BINARY_DIR}/include
  LINK palpate_fuzz_pcl Eigen3::Eigen nlohmann_json::nlohmann_json)
# The external runner's files: plan.json and probe files (palpate_core subset).
palpate_fuzz_library(palpate_fuzz_files
  SOURCES ${_src}/core/src/execution_files.cpp
  INCLUDES ${_src}/core/include
  LINK palpate_fuzz_core)
# Modbus RTU framing and the Hand-E register map (palpate_hardware subset; no libmodbus).
palpate_fuzz_library(palpate_fuzz_hardware
  SOURCES ${_src}/hardware/src/modbus_rtu.cpp ${_src}/hardware/src/hande_registers.cpp
  INCLUDES ${_src}/hardware/include)
# Study definition reader (palpate_study subset); it validates the method's parameters, whose
# selection ranking names live in core's selection.cpp, and the camera section (the camera file
# reader, pose files and the Kinova camera's parameters, without its GStreamer driver).
palpate_fuzz_library(palpate_fuzz_study
  SOURCES ${_src}/study/src/study_definition.cpp ${_src}/study/src/study_schedule.cpp ${_src}/study/src/study_util.cpp
          ${_src}/study/src/analysis_settings.cpp ${_src}/core/src/annotation_rule_names.cpp
          ${_src}/study/src/camera_settings.cpp
          ${_src}/core/src/method_params.cpp ${_src}/core/src/selection.cpp
          ${_src}/core/src/rotation_metrics.cpp ${_src}/core/src/camera_file.cpp
          ${_src}/core/src/pose_file.cpp
          ${_src}/hardware/src/kinova_camera_params.cpp
  INCLUDES ${_src}/study/include ${_src}/study/src ${_src}/hardware/include
  LINK palpate_fuzz_core yaml-cpp)

function(palpate_add_fuzzer name lib)
  add_executable(${name} ${CMAKE_CURRENT_SOURCE_DIR}/${name}.cpp)
  target_link_libraries(${name} PRIVATE ${lib})
  target_compile_options(${name} PRIVATE ${PALPATE_FUZZ_FLAGS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  palpate_target_defaults(${name})
endfunction()

palpate_add_fuzzer(fuzz_cloud_io palpate_fuzz_core)
palpate_add_fuzzer(fuzz_grasp_pool_io palpate_fuzz_core)
palpate_add_fuzzer(fuzz_study_definition palpate_fuzz_study)
palpate_add_fuzzer(fuzz_study_aliases palpate_fuzz_study)
palpate_add_fuzzer(fuzz_modbus_rtu palpate_fuzz_hardware)
palpate_add_fuzzer(fuzz_execution_files palpate_fuzz_files)
