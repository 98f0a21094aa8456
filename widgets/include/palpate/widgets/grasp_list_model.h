#pragma once

#include <vector>

#include <QAbstractListModel>

#include "palpate/core/types.h"

namespace palpate::widgets {

// The truth for the grasps shown in a view and their pick state (docs/method.md: "a grasp-list model
// is the truth; a glyph layer draws it; picking edits the model"). Rows are the pool's order.
// Subject picks keep the order in which they were made; algorithm picks come from the selection
// and are set as a whole. The hovered row is view state, kept here so every view of the
// same model highlights the same glyph.
class GraspListModel : public QAbstractListModel {
  Q_OBJECT
 public:
  enum Role {
    kIdRole = Qt::UserRole + 1,  // int: Grasp::id
    kWidthRole,                  // double: opening width (m)
    kSubjectPickedRole,          // bool
    kAlgorithmPickedRole,        // bool
    kHoveredRole,                // bool
  };

  explicit GraspListModel(QObject* parent = nullptr);

  // Replaces the pool; clears every pick and the hover. Throws palpate::Error for duplicate ids
  // or a non-finite frame or width (naming the grasp).
  void setGrasps(std::vector<Grasp> grasps);
  const std::vector<Grasp>& grasps() const { return grasps_; }
  int rowOfId(int id) const;  // -1 when absent

  bool subjectPicked(int row) const;
  // Sets one row's subject pick state; returns false (and changes nothing) when it already had
  // that state. Throws palpate::Error for a row out of range.
  bool setSubjectPicked(int row, bool picked);
  const std::vector<int>& subjectPickRows() const { return subject_order_; }  // in pick order
  std::vector<int> subjectPickIds() const;
  void clearSubjectPicks();

  bool algorithmPicked(int row) const;
  // Marks the algorithm's set by grasp id; throws palpate::Error for an id not in the pool.
  void setAlgorithmPickIds(const std::vector<int>& ids);
  std::vector<int> algorithmPickIds() const;

  int hoveredRow() const { return hovered_; }
  void setHoveredRow(int row);  // -1 = none; out-of-range rows count as none

  // QAbstractListModel
  int rowCount(const QModelIndex& parent = {}) const override;
  QVariant data(const QModelIndex& index, int role = Qt::DisplayRole) const override;
  QHash<int, QByteArray> roleNames() const override;

 signals:
  void subjectPickChanged(int row, bool picked);
  void algorithmPicksChanged();
  void hoveredRowChanged(int row);
  void graspsReset();

 private:
  void checkRow(int row, const char* what) const;

  std::vector<Grasp> grasps_;
  std::vector<char> subject_, algorithm_;
  std::vector<int> subject_order_;
  int hovered_ = -1;
};

}  // namespace palpate::widgets
