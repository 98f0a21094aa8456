# palpate_study_external: the "external" trial backend (everything but moving the arm; a runner of
# the lab's executes plan.json and returns probe files, docs/external_runner.md), registered by
# registerExternalBackend(). A production backend: it links no simulator (its perception backend is
# looked up in the registry by name).
palpate_add_library(palpate_study_external palpate::study_external)
target_link_libraries(palpate_study_external PUBLIC palpate::study palpate::hardware)
