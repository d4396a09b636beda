#pragma once

#include "PacsSettings.h"

#include <QDialog>
#include <QFutureWatcher>
#include <optional>

class QComboBox;
class QLabel;
class QLineEdit;
class QSpinBox;
class QTableWidget;

namespace fovea {

// The PACS settings page (pacsNodesDialog): the nodes (name; address,
// AET@HOST:PORT or a DICOMweb URL; for DICOMweb the user, the password or
// token file and the CA file), each verified on demand (C-ECHO, or a
// QIDO-RS search), Fovea's own AE title
// and storage port, and C-GET or C-MOVE. OK keeps them only when every row
// is a valid node; the reason shows otherwise.
class PacsNodesDialog : public QDialog {
    Q_OBJECT
  public:
    explicit PacsNodesDialog(const PacsPreferences& preferences, QWidget* parent = nullptr);
    ~PacsNodesDialog() override;

    // The table as preferences, or none (and the reason shown) when a row is not valid.
    std::optional<PacsPreferences> preferences();
    void addNode(const NamedPacsNode& node);
    // C-ECHO to the node of `row`; the answer shows in pacsEchoLabel.
    void echoRow(int row);

  signals:
    void echoFinished(const QString& answer);

  public slots:
    void accept() override;

  private:
    enum Column { NameColumn, AddressColumn, UserColumn, SecretColumn, CaColumn, ColumnCount };
    std::optional<NamedPacsNode> nodeAt(int row);

    QTableWidget* m_table;
    QLineEdit* m_ownAe;
    QSpinBox* m_storagePort;
    QComboBox* m_retrieve;
    QLabel* m_echo;
    QLabel* m_error;
    QFutureWatcher<QString>* m_echoWatcher;
};

} // namespace fovea
