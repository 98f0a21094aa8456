# palpate_study: study definition (YAML), protocol engine, SQLite session store, analysis, exports,
# the trial-backend interface and registry. The simulated and fake backends are in sim/
# (palpate_study_sim); docs/architecture.md "Libraries and layers" says what each may use.
find_package(yaml-cpp REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(SQLiteCpp REQUIRED)

# Provenance: the git revision is taken when CMake configures (re-run cmake to refresh it); a
# tree with uncommitted changes is marked "-dirty". "unknown" outside a git checkout.
find_package(Git QUIET)
set(PALPATE_GIT_REVISION "unknown")
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --short=12 HEAD
                  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} OUTPUT_VARIABLE _rev
                  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE _rc)
  if(_rc EQUAL 0 AND _rev)
    execute_process(COMMAND ${GIT_EXECUTABLE} status --porcelain --untracked-files=no
                    WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} OUTPUT_VARIABLE _dirty
                    OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
    set(PALPATE_GIT_REVISION "${_rev}")
    if(_dirty)
      set(PALPATE_GIT_REVISION "${_rev}-dirty")
    endif()
  endif()
endif()
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/src/build_info.h.in
               ${CMAKE_CURRENT_BINARY_DIR}/generated/build_info.h @ONLY)

palpate_add_library(palpate_study palpate::study)
target_include_directories(palpate_study PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(palpate_study
  PUBLIC palpate::core palpate::hardware nlohmann_json::nlohmann_json
  PRIVATE yaml-cpp SQLiteCpp SQLite::SQLite3 Threads::Threads)
palpate_precompile(palpate_study <nlohmann/json.hpp>)

add_subdirectory(sim)
add_subdirectory(external)
