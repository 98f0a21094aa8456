#pragma once

// The annotation task's tables of the session store (private to palpate_study; annotation_task.h
// says what they hold).

#include <cstdint>
#include <string>

#include "palpate/study/annotation_task.h"

namespace SQLite {
class Database;
}

namespace palpate::study::detail {

struct AnnotationSql {
  static SQLite::Database& db(const SessionStore& store);
};

// Creates the tables and every participant's annotation trials (pending), inside the creation
// transaction of SessionStore::create.
void createAnnotationTrials(SQLite::Database& db, const StudyDefinition& def);

AnnotationTrialRow annotationTrial(const SessionStore& store, std::int64_t trial_id);
// The scene's row with its capture (written durably first, checksummed) and maps.
// The capture with its depth grid (saveCloud), so the subject's view draws the surface.
void insertAnnotationScene(SessionStore& store, const AnnotationScene& scene, const Cloud& cloud,
                           const CloudGrid& grid);
void markAnnotationStarted(SessionStore& store, std::int64_t trial_id, const std::string& kind,
                           const std::string& source);
void insertAnnotationStroke(SessionStore& store, std::int64_t trial_id,
                            const AnnotationStroke& stroke);
void insertAnnotationLabels(SessionStore& store, std::int64_t trial_id, const PointLabels& labels);

}  // namespace palpate::study::detail
