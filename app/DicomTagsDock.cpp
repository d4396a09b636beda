#include "DicomTagsDock.h"

#include "DicomTags.h"
#include "WidgetNames.h"

#include <QFileInfo>
#include <QHeaderView>
#include <QLabel>
#include <QLineEdit>
#include <QTreeWidget>
#include <QVBoxLayout>

namespace fovea {

DicomTagsDock::DicomTagsDock(QWidget* parent) : QDockWidget(tr("DICOM Tags"), parent) {
    named(this, "dicomTagsDock");
    auto* body = new QWidget(this);
    auto* layout = new QVBoxLayout(body);
    m_search = named(new QLineEdit(body), "dicomTagSearchEdit");
    m_search->setPlaceholderText(tr("Search tags, names and values"));
    m_search->setClearButtonEnabled(true);
    m_tree = named(new QTreeWidget(body), "dicomTagTree");
    m_tree->setHeaderLabels({tr("Tag"), tr("Name"), tr("VR"), tr("Value")});
    m_tree->setRootIsDecorated(false);
    m_tree->setUniformRowHeights(true);
    m_tree->header()->setSectionResizeMode(QHeaderView::ResizeToContents);
    m_status = named(new QLabel(body), "dicomTagStatusLabel");
    m_status->setWordWrap(true);
    layout->addWidget(m_search);
    layout->addWidget(m_tree, 1);
    layout->addWidget(m_status);
    setWidget(body);
    connect(m_search, &QLineEdit::textChanged, this, &DicomTagsDock::filter);
    setFile({}, tr("No DICOM file: the volume is not a DICOM series"));
}

void DicomTagsDock::setFile(const QString& path, const QString& why) {
    if (path == m_path && !path.isEmpty())
        return;
    m_path = path;
    m_tree->clear();
    if (path.isEmpty()) {
        m_status->setText(why);
        return;
    }
    const DicomTagList tags = readDicomTags(path.toStdString());
    if (!tags.error.empty()) {
        m_status->setText(
            tr("%1: %2").arg(QFileInfo(path).fileName(), QString::fromStdString(tags.error)));
        return;
    }
    for (const DicomTagRow& row : tags.rows) {
        const QString indent(2 * row.depth, QChar(' '));
        m_tree->addTopLevelItem(new QTreeWidgetItem(
            {indent + QString::fromStdString(row.tag), QString::fromStdString(row.name),
             QString::fromStdString(row.vr), QString::fromStdString(row.value)}));
    }
    m_status->setText(tags.truncated
                          ? tr("%1: the first %2 elements").arg(path).arg(tags.rows.size())
                          : tr("%1: %2 elements").arg(path).arg(tags.rows.size()));
    m_status->setToolTip(path);
    filter();
}

void DicomTagsDock::filter() {
    const QString text = m_search->text().trimmed();
    for (int i = 0; i < m_tree->topLevelItemCount(); ++i) {
        QTreeWidgetItem* item = m_tree->topLevelItem(i);
        bool match = text.isEmpty();
        for (int c = 0; c < item->columnCount() && !match; ++c)
            match = item->text(c).contains(text, Qt::CaseInsensitive);
        item->setHidden(!match);
    }
}

} // namespace fovea
