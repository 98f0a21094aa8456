# palpate_study_sim: the "sim" trial backend (the method on the simulated robot of
# palpate_hardware_sim) and the "fake" one (synthetic data), registered by
# registerSimulationBackends(). Linked by the app and the tests (docs/architecture.md "Simulation").
palpate_add_library(palpate_study_sim palpate::study_sim)
# The fake backend hashes with palpate_study's private checksum helper (study/src/study_util.h).
target_include_directories(palpate_study_sim PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../src)
target_link_libraries(palpate_study_sim PUBLIC palpate::study palpate::hardware_sim)
