#include "StudyBrowserDock.h"

#include "WidgetNames.h"

#include <QComboBox>
#include <QFileDialog>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QLineEdit>
#include <QPixmap>
#include <QPushButton>
#include <QRegularExpressionValidator>
#include <QTimer>
#include <QTreeWidget>
#include <QVBoxLayout>
#include <QtConcurrent/QtConcurrentRun>
#include <map>

namespace fovea {
namespace {

constexpr int SeriesUidRole = Qt::UserRole, FolderRole = Qt::UserRole + 1;
const QStringList Modalities{"", "CT", "MR", "PT", "NM", "US", "CR", "DX", "XA"};

// "Doe^Jane" as a person reads it.
QString personName(const QString& dicom) {
    QStringList parts = dicom.split('^');
    while (parts.size() > 2)
        parts.removeLast();
    return parts.size() == 2 && !parts[1].isEmpty() ? parts[1] + " " + parts[0] : parts.value(0);
}

QString dicomDate(const QString& yyyymmdd) {
    return yyyymmdd.size() == 8
               ? yyyymmdd.left(4) + "-" + yyyymmdd.mid(4, 2) + "-" + yyyymmdd.mid(6, 2)
               : yyyymmdd;
}

QLineEdit* dateEdit(QWidget* parent, const QString& name, const QString& placeholder) {
    auto* edit = named(new QLineEdit(parent), name);
    edit->setPlaceholderText(placeholder);
    edit->setValidator(new QRegularExpressionValidator(QRegularExpression("[0-9]{0,8}"), edit));
    edit->setMaximumWidth(90);
    return edit;
}

} // namespace

StudyBrowserDock::StudyBrowserDock(QWidget* parent, const QString& databaseFile)
    : QDockWidget(tr("Studies"), parent),
      m_databaseFile(databaseFile.isEmpty() ? StudyIndex::defaultDatabaseFile() : databaseFile),
      m_watcher(new QFutureWatcher<QString>(this)), m_progressTimer(new QTimer(this)) {
    named(this, "studyBrowser");
    buildUi();
    try {
        m_index = std::make_unique<StudyIndex>(m_databaseFile);
    } catch (const StudyIndexError& e) {
        m_status->setText(QString::fromUtf8(e.what()));
        m_addFolder->setEnabled(false);
        m_rescan->setEnabled(false);
    }
    connect(m_watcher, &QFutureWatcher<QString>::finished, this, [this] {
        m_progressTimer->stop();
        const QString error =
            m_watcher->future().resultCount() > 0 ? m_watcher->result() : QString();
        refresh();
        if (!error.isEmpty())
            m_status->setText(error);
        emit indexed();
    });
    m_progressTimer->setInterval(200);
    connect(m_progressTimer, &QTimer::timeout, this, &StudyBrowserDock::showProgress);
    refresh();
}

StudyBrowserDock::~StudyBrowserDock() {
    if (m_cancel)
        m_cancel->store(true);
    m_watcher->waitForFinished();
}

void StudyBrowserDock::buildUi() {
    auto* body = new QWidget(this);
    auto* layout = new QVBoxLayout(body);
    auto* search = new QHBoxLayout;
    m_search = named(new QLineEdit(body), "studySearchEdit");
    m_search->setPlaceholderText(tr("Patient name or ID (* ?)"));
    m_dateFrom = dateEdit(body, "studyDateFromEdit", tr("from YYYYMMDD"));
    m_dateTo = dateEdit(body, "studyDateToEdit", tr("to YYYYMMDD"));
    m_modality = named(new QComboBox(body), "studyModalityCombo");
    for (const QString& m : Modalities)
        m_modality->addItem(m.isEmpty() ? tr("Any") : m, m);
    search->addWidget(m_search, 1);
    search->addWidget(m_dateFrom);
    search->addWidget(m_dateTo);
    search->addWidget(m_modality);
    layout->addLayout(search);
    m_tree = named(new QTreeWidget(body), "studyTree");
    m_tree->setHeaderLabels(
        {tr("Patient / study / series"), tr("ID / modality"), tr("Date"), tr("Images")});
    m_tree->setIconSize(QSize(48, 48));
    m_tree->header()->setSectionResizeMode(0, QHeaderView::Stretch);
    layout->addWidget(m_tree, 1);
    auto* buttons = new QHBoxLayout;
    m_addFolder = named(new QPushButton(tr("Add Folder…"), body), "studyAddFolderButton");
    m_rescan = named(new QPushButton(tr("Re-scan"), body), "studyRescanButton");
    buttons->addWidget(m_addFolder);
    buttons->addWidget(m_rescan);
    buttons->addStretch(1);
    layout->addLayout(buttons);
    m_status = named(new QLabel(body), "studyStatusLabel");
    m_status->setWordWrap(true);
    layout->addWidget(m_status);
    setWidget(body);

    connect(m_addFolder, &QPushButton::clicked, this, [this] {
        const QString dir = QFileDialog::getExistingDirectory(this, tr("Add a Folder of Studies"));
        if (!dir.isEmpty())
            addFolder(dir);
    });
    connect(m_rescan, &QPushButton::clicked, this, &StudyBrowserDock::rescanAll);
    for (QLineEdit* edit : {m_search, m_dateFrom, m_dateTo})
        connect(edit, &QLineEdit::textChanged, this, &StudyBrowserDock::refresh);
    connect(m_modality, &QComboBox::currentIndexChanged, this, &StudyBrowserDock::refresh);
    connect(m_tree, &QTreeWidget::itemDoubleClicked, this, [this](QTreeWidgetItem* item) {
        const QString uid = item->data(0, SeriesUidRole).toString();
        if (!uid.isEmpty())
            emit openSeriesRequested(item->data(0, FolderRole).toString(), uid);
    });
}

void StudyBrowserDock::addFolder(const QString& folder) {
    if (!m_index)
        return;
    try {
        m_index->addFolder(folder);
    } catch (const StudyIndexError& e) {
        m_status->setText(QString::fromUtf8(e.what()));
        return;
    }
    startIndexing({folder});
}

void StudyBrowserDock::rescanAll() {
    if (m_index)
        startIndexing(m_index->folders());
}

// One re-scan at a time, on the pool, with a connection of its own.
void StudyBrowserDock::startIndexing(const QStringList& folders) {
    if (m_cancel)
        m_cancel->store(true);
    m_watcher->waitForFinished();
    m_cancel = std::make_shared<std::atomic<bool>>(false);
    m_done = std::make_shared<std::atomic<int>>(0);
    m_total = std::make_shared<std::atomic<int>>(0);
    m_status->setText(tr("Indexing…"));
    m_progressTimer->start();
    m_watcher->setFuture(QtConcurrent::run([file = m_databaseFile, folders, cancel = m_cancel,
                                            done = m_done, total = m_total]() -> QString {
        try {
            StudyIndex index(file);
            for (const QString& folder : folders) {
                index.rescan(
                    folder,
                    [&](int d, int t) {
                        done->store(d);
                        total->store(t);
                    },
                    cancel.get());
                if (cancel->load())
                    break;
            }
            return {};
        } catch (const std::exception& e) { // a failed scan is said in the dock, never a crash
            return QString::fromUtf8(e.what());
        }
    }));
}

void StudyBrowserDock::showProgress() {
    if (m_total && m_total->load() > 0)
        m_status->setText(tr("Indexing… %1 of %2 files").arg(m_done->load()).arg(m_total->load()));
}

QTreeWidgetItem* StudyBrowserDock::seriesItem(const IndexedSeries& s) {
    auto* item = new QTreeWidgetItem(
        {s.seriesDescription.isEmpty() ? tr("(no description)") : s.seriesDescription, s.modality,
         QString(), QString::number(s.images)});
    item->setData(0, SeriesUidRole, s.seriesUid);
    item->setData(0, FolderRole, s.folder);
    item->setToolTip(0, s.folder);
    QPixmap thumb;
    if (!s.thumbnail.isEmpty() && thumb.loadFromData(s.thumbnail, "PNG"))
        item->setIcon(0, QIcon(thumb));
    return item;
}

void StudyBrowserDock::refresh() {
    m_tree->clear();
    m_shown.clear();
    if (!m_index)
        return;
    const StudyFilter filter{m_search->text().trimmed(), m_dateFrom->text(), m_dateTo->text(),
                             m_modality->currentData().toString()};
    try {
        m_shown = m_index->series(filter);
    } catch (const StudyIndexError& e) {
        m_status->setText(QString::fromUtf8(e.what()));
        return;
    }
    std::map<QString, QTreeWidgetItem*> patients, studies;
    for (const IndexedSeries& s : m_shown) {
        const QString patientKey = s.patientId + '\n' + s.patientName;
        QTreeWidgetItem*& patient = patients[patientKey];
        if (!patient) {
            patient = new QTreeWidgetItem(m_tree, {personName(s.patientName), s.patientId,
                                                   dicomDate(s.patientBirthDate), QString()});
            patient->setExpanded(true);
        }
        QTreeWidgetItem*& study = studies[s.studyUid];
        if (!study) {
            study = new QTreeWidgetItem(
                patient, {s.studyDescription.isEmpty() ? tr("(study)") : s.studyDescription,
                          QString(), dicomDate(s.studyDate), QString()});
            study->setExpanded(true);
        }
        study->addChild(seriesItem(s));
    }
    m_status->setText(
        tr("%n patient(s), %1 series", nullptr, int(patients.size())).arg(m_shown.size()));
}

} // namespace fovea
