#include "PacsNodesDialog.h"

#include "PacsClient.h"
#include "WidgetNames.h"

#include <QComboBox>
#include <QDialogButtonBox>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QSpinBox>
#include <QTableWidget>
#include <QVBoxLayout>
#include <QtConcurrent/QtConcurrentRun>

namespace fovea {

PacsNodesDialog::PacsNodesDialog(const PacsPreferences& p, QWidget* parent)
    : QDialog(parent), m_echoWatcher(new QFutureWatcher<QString>(this)) {
    named(this, "pacsNodesDialog");
    setWindowTitle(tr("PACS Nodes"));
    auto* layout = new QVBoxLayout(this);
    m_table = named(new QTableWidget(0, ColumnCount, this), "pacsNodeTable");
    m_table->setHorizontalHeaderLabels({tr("Name"), tr("Address"), tr("User"), tr("Password or token file"),
                                        tr("CA file")});
    m_table->setToolTip(tr("Address: AET@HOST:PORT (DIMSE), or dicomweb+http(s)://HOST:PORT/PATH (DICOMweb).\n"
                           "DICOMweb signs in with a user and the file holding the password, or without a user "
                           "with the file holding a bearer token; the CA file (PEM) is whom https trusts. "
                           "Only the files' names are kept in the settings, never the secrets."));
    m_table->horizontalHeader()->setStretchLastSection(true);
    m_table->setSelectionBehavior(QAbstractItemView::SelectRows);
    layout->addWidget(m_table);
    auto* rowButtons = new QHBoxLayout;
    auto* add = named(new QPushButton(tr("Add"), this), "pacsAddNodeButton");
    auto* remove = named(new QPushButton(tr("Remove"), this), "pacsRemoveNodeButton");
    auto* echoButton = named(new QPushButton(tr("Echo"), this), "pacsEchoButton");
    rowButtons->addWidget(add);
    rowButtons->addWidget(remove);
    rowButtons->addWidget(echoButton);
    rowButtons->addStretch(1);
    layout->addLayout(rowButtons);
    m_echo = named(new QLabel(this), "pacsEchoLabel");
    m_echo->setWordWrap(true);
    layout->addWidget(m_echo);
    auto* form = new QFormLayout;
    m_ownAe = named(new QLineEdit(p.ownAeTitle, this), "pacsOwnAeEdit");
    m_ownAe->setMaxLength(16);
    m_storagePort = named(new QSpinBox(this), "pacsStoragePortSpinBox");
    m_storagePort->setRange(1, 65535);
    m_storagePort->setValue(p.storagePort);
    m_retrieve = named(new QComboBox(this), "pacsRetrieveCombo");
    m_retrieve->addItems(
        {tr("C-GET (on the query's association)"), tr("C-MOVE (to Fovea's storage port)")});
    m_retrieve->setCurrentIndex(p.retrieveByMove ? 1 : 0);
    form->addRow(tr("Fovea's AE title"), m_ownAe);
    form->addRow(tr("Fovea's storage port"), m_storagePort);
    form->addRow(tr("Retrieve by"), m_retrieve);
    layout->addLayout(form);
    m_error = named(new QLabel(this), "pacsNodesErrorLabel");
    m_error->setStyleSheet("color: #c0392b");
    layout->addWidget(m_error);
    auto* box = named(new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel, this),
                      "pacsNodesButtons");
    layout->addWidget(box);
    for (const NamedPacsNode& n : p.nodes)
        addNode(n);

    connect(box, &QDialogButtonBox::accepted, this, &PacsNodesDialog::accept);
    connect(box, &QDialogButtonBox::rejected, this, &QDialog::reject);
    connect(add, &QPushButton::clicked, this, [this] {
        addNode({tr("PACS"), *parsePacsNode("ORTHANC@127.0.0.1:4242")});
    });
    connect(remove, &QPushButton::clicked, this, [this] {
        if (m_table->currentRow() >= 0)
            m_table->removeRow(m_table->currentRow());
    });
    connect(echoButton, &QPushButton::clicked, this,
            [this] { echoRow(std::max(m_table->currentRow(), 0)); });
    connect(m_echoWatcher, &QFutureWatcher<QString>::finished, this, [this] {
        const QString answer = m_echoWatcher->result();
        m_echo->setText(answer);
        emit echoFinished(answer);
    });
}

PacsNodesDialog::~PacsNodesDialog() {
    m_echoWatcher->waitForFinished();
}

void PacsNodesDialog::addNode(const NamedPacsNode& n) {
    const int row = m_table->rowCount();
    m_table->insertRow(row);
    const WebAccess& a = n.node.access;
    const QStringList cells{n.name, QString::fromStdString(nodeName(n.node)), QString::fromStdString(a.user),
                            QString::fromStdString(a.user.empty() ? a.tokenFile : a.passwordFile),
                            QString::fromStdString(a.caFile)};
    for (int c = 0; c < ColumnCount; ++c)
        m_table->setItem(row, c, new QTableWidgetItem(cells[c]));
}

std::optional<NamedPacsNode> PacsNodesDialog::nodeAt(int row) {
    auto cell = [this, row](int c) {
        return m_table->item(row, c) ? m_table->item(row, c)->text().trimmed() : QString();
    };
    std::string error;
    auto node = parsePacsNode(cell(AddressColumn).toStdString(), &error);
    if (node)
        node->access = webAccess(cell(UserColumn), cell(SecretColumn), cell(CaColumn));
    if (node && !node->web && !(node->access == WebAccess{}))
        error = "a user, a password or token file and a CA file are for a DICOMweb node";
    if (cell(0).isEmpty())
        error = "a node needs a name";
    if (!node || !error.empty()) {
        m_error->setText(tr("Row %1: %2").arg(row + 1).arg(QString::fromStdString(error)));
        return std::nullopt;
    }
    return NamedPacsNode{cell(0), *node};
}

std::optional<PacsPreferences> PacsNodesDialog::preferences() {
    PacsPreferences p;
    for (int row = 0; row < m_table->rowCount(); ++row) {
        const auto n = nodeAt(row);
        if (!n)
            return std::nullopt;
        p.nodes.append(*n);
    }
    if (!validAeTitle(m_ownAe->text().toStdString())) {
        m_error->setText(tr("'%1' is no AE title (1 to 16 printable characters, no backslash)")
                             .arg(m_ownAe->text()));
        return std::nullopt;
    }
    p.ownAeTitle = m_ownAe->text();
    p.storagePort = m_storagePort->value();
    p.retrieveByMove = m_retrieve->currentIndex() == 1;
    m_error->clear();
    return p;
}

void PacsNodesDialog::echoRow(int row) {
    const auto n = row < m_table->rowCount() ? nodeAt(row) : std::nullopt;
    const auto p = preferences();
    if (!n || !p)
        return;
    m_echo->setText(tr("Echoing %1…").arg(n->name));
    m_echoWatcher->setFuture(
        QtConcurrent::run([node = n->node, settings = p->clientSettings(), name = n->name] {
            try {
                echo(node, settings);
                return node.web ? tr("%1 answered a DICOMweb search (QIDO-RS).").arg(name)
                                : tr("%1 answered the C-ECHO.").arg(name);
            } catch (const PacsError& e) {
                return QString::fromUtf8(e.what());
            }
        }));
}

void PacsNodesDialog::accept() {
    if (const auto p = preferences()) {
        if (const QString error = savePacsPreferences(*p); !error.isEmpty()) {
            m_error->setText(error); // the dialog stays open: nothing the user typed is lost
            return;
        }
        QDialog::accept();
    }
}

} // namespace fovea
