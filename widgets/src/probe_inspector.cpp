#include "palpate/widgets/probe_inspector.h"

#include <cmath>

#include <QHeaderView>
#include <QSplitter>
#include <QTreeWidget>
#include <QVBoxLayout>

#include "palpate/core/error.h"
#include "palpate/widgets/pad_view.h"

namespace palpate::widgets {

namespace {

constexpr int kConditionRole = Qt::UserRole;
constexpr int kGraspRole = Qt::UserRole + 1;

QString qs(const std::string& s) { return QString::fromStdString(s); }

QString bits(double v) { return std::isfinite(v) ? QString::number(v, 'f', 2) : QString("–"); }
QString cosine(double v) { return std::isfinite(v) ? QString::number(v, 'f', 3) : QString("–"); }

// A set's name as the group headers call it (participant: the report's label).
QString setName(const std::string& condition, const study::TrialProbes& all) {
  for (const auto& g : all.groups) {
    if (g.condition == condition) return qs(g.label);
  }
  return qs(condition);
}

QString outcome(const study::TrialProbeRow& r) {
  if (r.probe.ok) return "ok";
  return "fault" + (r.probe.fault_step.empty() ? QString() : " (" + qs(r.probe.fault_step) + ")");
}

QString cosineColumn(const study::TrialProbeRow& r) {
  if (r.pairs.empty()) return "–";
  QStringList parts;
  for (const auto& p : r.pairs) parts << cosine(p.cosine_similarity);
  return parts.join(", ");
}

}  // namespace

ProbeInspector::ProbeInspector(QWidget* parent) : QWidget(parent) {
  setObjectName("probeInspector");
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(0, 0, 0, 0);
  // The list above the pads, the operator moves the divide.
  auto* split = new QSplitter(Qt::Vertical, this);
  split->setChildrenCollapsible(false);
  layout->addWidget(split);
  tree_ = new QTreeWidget(split);
  tree_->setObjectName("probeList");
  tree_->setColumnCount(4);
  tree_->setHeaderLabels({"Grasp", "Outcome", "Entropy (bits)", "Cosine"});
  tree_->setRootIsDecorated(true);
  tree_->setUniformRowHeights(true);
  tree_->setSelectionMode(QAbstractItemView::SingleSelection);
  tree_->header()->setStretchLastSection(true);
  tree_->setToolTip(
      "Executed grasps by the set that chose them; the entropy is eq. 5-6 (mean of the pads), the "
      "cosine that of the matched pair's VFH descriptors (eq. 4). Click one to see its pads.");
  tree_->setMinimumHeight(60);
  split->addWidget(tree_);
  pads_ = new PadView(split);
  split->addWidget(pads_);
  split->setStretchFactor(0, 1);
  split->setStretchFactor(1, 1);
  connect(tree_, &QTreeWidget::currentItemChanged, this, [this](QTreeWidgetItem* item) {
    if (rebuilding_ || !item || !item->data(0, kGraspRole).isValid()) return;
    showRow(item->data(0, kConditionRole).toString().toStdString(),
            item->data(0, kGraspRole).toInt());
  });
  clearTrial("No trial selected");
}

QString ProbeInspector::captionOf(const study::TrialProbeGroup& group,
                                  const study::TrialProbeRow& r, const study::TrialProbes& all) {
  QStringList sets;
  for (const auto& c : r.conditions) sets << setName(c, all);
  QString text = QString("Grasp %1 (%2)").arg(r.grasp_id).arg(sets.join(", "));
  if (!r.probe.ok) {
    text += QString(": fault at %1, %2").arg(qs(r.probe.fault_step), qs(r.probe.fault));
  }
  text += std::isfinite(r.entropy_bits)
              ? QString("; entropy %1 bits").arg(r.entropy_bits, 0, 'f', 3)
              : QString("; entropy missing: %1").arg(qs(r.entropy_missing_reason));
  text += QString("; contact taxels %1 + %2").arg(r.contact_taxels[0]).arg(r.contact_taxels[1]);
  if (r.pairs.empty()) {
    if (!r.pairing_note.empty()) text += "; no matched pair: " + qs(r.pairing_note);
  } else {
    QStringList pairs;
    for (const auto& p : r.pairs) {
      // A condition's probe is paired with a participant grasp; a participant's with the
      // condition grasps matched to it.
      const QString who = group.condition == study::kHumanSelection ? setName(p.condition, all)
                                                                    : QString("participant");
      pairs << (std::isfinite(p.cosine_similarity) ? QString("%1 grasp %2, cosine %3")
                                                         .arg(who)
                                                         .arg(p.grasp_id)
                                                         .arg(p.cosine_similarity, 0, 'f', 3)
                                                   : QString("%1 grasp %2, cosine missing: %3")
                                                         .arg(who)
                                                         .arg(p.grasp_id)
                                                         .arg(qs(p.missing_reason)));
    }
    text += "; paired with " + pairs.join("; ");
  }
  return text;
}

QTreeWidgetItem* ProbeInspector::itemOf(const std::string& condition, int grasp_id) const {
  for (int g = 0; g < tree_->topLevelItemCount(); ++g) {
    QTreeWidgetItem* group = tree_->topLevelItem(g);
    for (int i = 0; i < group->childCount(); ++i) {
      QTreeWidgetItem* item = group->child(i);
      if (item->data(0, kConditionRole).toString().toStdString() == condition &&
          item->data(0, kGraspRole).toInt() == grasp_id) {
        return item;
      }
    }
  }
  return nullptr;
}

void ProbeInspector::rebuild() {
  rebuilding_ = true;
  tree_->clear();
  for (const auto& g : probes_.groups) {
    auto* group = new QTreeWidgetItem(tree_);
    group->setText(0, QString("%1: %2 of %3 executed")
                          .arg(qs(g.label))
                          .arg(g.rows.size())
                          .arg(g.grasp_ids.size()));
    group->setFirstColumnSpanned(true);
    group->setFlags(Qt::ItemIsEnabled);
    for (const auto& r : g.rows) {
      auto* item = new QTreeWidgetItem(group);
      item->setText(0, QString::number(r.grasp_id));
      item->setText(1, outcome(r));
      item->setText(2, bits(r.entropy_bits));
      item->setText(3, cosineColumn(r));
      item->setData(0, kConditionRole, qs(g.condition));
      item->setData(0, kGraspRole, r.grasp_id);
      item->setToolTip(0, captionOf(g, r, probes_));
      for (int c = 1; c < 4; ++c) item->setToolTip(c, item->toolTip(0));
    }
    group->setExpanded(true);
  }
  if (probes_.empty()) {
    auto* none = new QTreeWidgetItem(tree_);
    none->setText(0, "No probes executed yet for this trial");
    none->setFirstColumnSpanned(true);
    none->setFlags(Qt::ItemIsEnabled);
  }
  if (probes_.oracle_probes > 0) {
    auto* oracle = new QTreeWidgetItem(tree_);
    oracle->setText(0, QString("The oracle's own probes of the whole pool: %1 (not a condition's; "
                               "the report's informativeness uses them)")
                           .arg(probes_.oracle_probes));
    oracle->setFirstColumnSpanned(true);
    oracle->setFlags(Qt::ItemIsEnabled);
  }
  // Outcome and entropy as wide as their header and values ("Entropy (bits)" was cut); the
  // grasp column keeps its width (the set names), the cosine stretches.
  for (int c = 1; c + 1 < tree_->columnCount(); ++c) tree_->resizeColumnToContents(c);
  rebuilding_ = false;
}

void ProbeInspector::showRow(const std::string& condition, int grasp_id, const QString& prefix) {
  for (const auto& g : probes_.groups) {
    if (g.condition != condition) continue;
    for (const auto& r : g.rows) {
      if (r.grasp_id != grasp_id) continue;
      try {
        pads_->setProbe(r.probe, prefix + captionOf(g, r, probes_));
      } catch (const Error& e) {
        pads_->clear(QString::fromUtf8(e.what()));
      }
      shown_condition_ = condition;
      shown_grasp_ = grasp_id;
      if (QTreeWidgetItem* item = itemOf(condition, grasp_id)) {
        if (tree_->currentItem() != item) {
          rebuilding_ = true;
          tree_->setCurrentItem(item);
          rebuilding_ = false;
        }
      }
      emit probeShown(grasp_id);
      return;
    }
  }
}

bool ProbeInspector::chooseProbe(const std::string& condition, int grasp_id) {
  QTreeWidgetItem* item = itemOf(condition, grasp_id);
  if (!item) return false;
  tree_->setCurrentItem(item);  // currentItemChanged shows it
  if (shown_grasp_ != grasp_id || shown_condition_ != condition) showRow(condition, grasp_id);
  return true;
}

void ProbeInspector::setTrialProbes(const study::TrialProbes& probes) {
  const bool same_trial = probes.trial_id == probes_.trial_id;
  probes_ = probes;
  rebuild();
  if (same_trial && shown_grasp_ >= 0 && probes_.find(shown_condition_, shown_grasp_)) {
    showRow(shown_condition_, shown_grasp_);
    return;
  }
  shown_condition_.clear();
  shown_grasp_ = -1;
  if (probes_.empty()) {
    pads_->clear("No probes executed yet for this trial");
    return;
  }
  // The first executed grasp of the first set that has one.
  for (const auto& g : probes_.groups) {
    if (!g.rows.empty()) {
      showRow(g.condition, g.rows.front().grasp_id);
      return;
    }
  }
}

void ProbeInspector::clearTrial(const QString& message) {
  probes_ = study::TrialProbes{};
  shown_condition_.clear();
  shown_grasp_ = -1;
  rebuild();
  tree_->clear();
  pads_->clear(message);
}

void ProbeInspector::addLiveProbe(const study::ProbeResult& probe, int done, int total) {
  if (study::addExecutedProbe(probes_, probe) == 0) {
    // Not in the sets this view knows (e.g. the list was not loaded): the images alone.
    try {
      pads_->setProbe(probe,
                      QString("Grasp %1 (%2 of %3)").arg(probe.grasp_id).arg(done).arg(total));
    } catch (const Error& e) {
      pads_->clear(QString::fromUtf8(e.what()));
    }
    shown_grasp_ = -1;
    return;
  }
  rebuild();
  for (const auto& g : probes_.groups) {
    if (probes_.find(g.condition, probe.grasp_id)) {
      showRow(g.condition, probe.grasp_id, QString("Probed %1 of %2: ").arg(done).arg(total));
      return;
    }
  }
}

}  // namespace palpate::widgets
