#pragma once

// The machine's memory budget for voxels (the setting memory/budgetMiB,
// MemoryBudget.h) as a row of the Rendering dock: a size, or what leaves a
// quarter of the RAM free. It takes effect at the next volume opened; a
// scene's memory_budget_mib wins over it.

#include <QWidget>

class QCheckBox;
class QDoubleSpinBox;

namespace fovea {

class MemoryBudgetRow : public QWidget {
    Q_OBJECT
  public:
    explicit MemoryBudgetRow(QWidget* parent = nullptr);

  private:
    void showSetting();
    void store();

    QDoubleSpinBox* m_budget;
    QCheckBox* m_automatic;
};

} // namespace fovea
