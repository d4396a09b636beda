#pragma once

#include <QDockWidget>

class QLabel;
class QLineEdit;
class QTreeWidget;

namespace fovea {

// The DICOM tags of the file the axial slice came from (docs/DESIGN.md,
// "Annotations"): tag, name, VR and value, items indented under their
// sequences, filtered as one types (any column, any case).
class DicomTagsDock : public QDockWidget {
    Q_OBJECT
  public:
    explicit DicomTagsDock(QWidget* parent = nullptr);

    // The file to list (read now, on the calling thread: a header only);
    // empty: nothing, with `why` in the status line.
    void setFile(const QString& path, const QString& why = {});
    QString file() const { return m_path; }
    QTreeWidget* tree() const { return m_tree; }

  private:
    void filter();

    QString m_path;
    QLineEdit* m_search;
    QTreeWidget* m_tree;
    QLabel* m_status;
};

} // namespace fovea
