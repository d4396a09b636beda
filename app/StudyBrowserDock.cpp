#include "StudyBrowserDock.h"

#include "Annotations.h"
#include "AtomicFile.h"
#include "PacsNodesDialog.h"
#include "WidgetNames.h"

#include <QComboBox>
#include <QDir>
#include <QFile>
#include <QFileDialog>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QLineEdit>
#include <QPixmap>
#include <QPushButton>
#include <QRegularExpressionValidator>
#include <QStandardPaths>
#include <QTimer>
#include <QTreeWidget>
#include <QVBoxLayout>
#include <QtConcurrent/QtConcurrentRun>
#include <map>

namespace fovea {
namespace {

constexpr int SeriesUidRole = Qt::UserRole, FolderRole = Qt::UserRole + 1;
const QStringList Modalities{"", "CT", "MR", "PT", "NM", "US", "CR", "DX", "XA"};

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
      m_watcher(new QFutureWatcher<QString>(this)), m_progressTimer(new QTimer(this)),
      m_searchWatcher(new QFutureWatcher<RemoteSearch>(this)),
      m_retrieveWatcher(new QFutureWatcher<Retrieved>(this)) {
    named(this, "studyBrowser");
    buildUi();
    reloadPacsNodes();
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
    connect(m_searchWatcher, &QFutureWatcher<RemoteSearch>::finished, this, [this] {
        const RemoteSearch found = m_searchWatcher->result();
        m_remote = found.series;
        populate(m_remote);
        m_searchPacs->setEnabled(source() > 0);
        m_status->setText(found.error.isEmpty() ? tr("%1 series on the PACS").arg(m_remote.size())
                                                : found.error);
        emit pacsSearched();
    });
    connect(m_retrieveWatcher, &QFutureWatcher<Retrieved>::finished, this, [this] {
        m_progressTimer->stop();
        m_cancelRetrieve->setEnabled(false);
        const Retrieved r = m_retrieveWatcher->result();
        const bool complete = r.error.isEmpty() && !r.result.cancelled && r.result.received > 0 &&
                              r.result.failed == 0;
        if (complete)
            m_status->setText(tr("Retrieved %1 images").arg(r.result.received));
        else
            m_status->setText(
                (r.error.isEmpty()
                     ? (r.result.cancelled ? tr("Retrieve cancelled") : tr("Retrieve incomplete"))
                     : r.error) +
                tr(" — %1 whole images kept, the series marked incomplete").arg(r.result.received));
        if (complete)
            emit openSeriesRequested(r.folder, r.seriesUid);
        emit retrieveFinished(complete);
    });
    m_progressTimer->setInterval(200);
    connect(m_progressTimer, &QTimer::timeout, this, &StudyBrowserDock::showProgress);
    refresh();
}

StudyBrowserDock::~StudyBrowserDock() {
    if (m_cancel)
        m_cancel->store(true);
    if (m_retrieveCancel)
        m_retrieveCancel->store(true);
    m_watcher->waitForFinished();
    m_searchWatcher->waitForFinished();
    m_retrieveWatcher->waitForFinished();
}

void StudyBrowserDock::buildUi() {
    auto* body = new QWidget(this);
    auto* layout = new QVBoxLayout(body);
    auto* sourceRow = new QHBoxLayout;
    m_source = named(new QComboBox(body), "studySourceCombo");
    auto* nodes = named(new QPushButton(tr("PACS Nodes…"), body), "pacsNodesButton");
    m_searchPacs = named(new QPushButton(tr("Search PACS"), body), "studySearchButton");
    sourceRow->addWidget(m_source, 1);
    sourceRow->addWidget(nodes);
    sourceRow->addWidget(m_searchPacs);
    layout->addLayout(sourceRow);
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
    m_cancelRetrieve = named(new QPushButton(tr("Cancel Retrieve"), body), "studyCancelButton");
    m_cancelRetrieve->setEnabled(false);
    buttons->addWidget(m_cancelRetrieve);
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
    connect(nodes, &QPushButton::clicked, this, &StudyBrowserDock::showPacsNodesDialog);
    connect(m_searchPacs, &QPushButton::clicked, this, &StudyBrowserDock::searchPacs);
    connect(m_cancelRetrieve, &QPushButton::clicked, this, &StudyBrowserDock::cancelRetrieve);
    connect(m_source, &QComboBox::currentIndexChanged, this, [this](int index) {
        m_addFolder->setEnabled(index == 0 && m_index);
        m_rescan->setEnabled(index == 0 && m_index);
        m_searchPacs->setEnabled(index > 0);
        m_remote.clear();
        refresh();
    });
    for (QLineEdit* edit : {m_search, m_dateFrom, m_dateTo})
        connect(edit, &QLineEdit::textChanged, this, &StudyBrowserDock::refresh);
    connect(m_modality, &QComboBox::currentIndexChanged, this, &StudyBrowserDock::refresh);
    connect(m_tree, &QTreeWidget::itemDoubleClicked, this, [this](QTreeWidgetItem* item) {
        const QString uid = item->data(0, SeriesUidRole).toString();
        if (uid.isEmpty())
            return;
        if (source() > 0)
            retrieveSeries(uid);
        else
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
    if (m_retrieveWatcher->isRunning() && m_received)
        m_status->setText(tr("Retrieving… %1 images received, %2 to go")
                              .arg(m_received->load())
                              .arg(m_remaining->load()));
    else if (m_total && m_total->load() > 0)
        m_status->setText(tr("Indexing… %1 of %2 files").arg(m_done->load()).arg(m_total->load()));
}

QTreeWidgetItem* StudyBrowserDock::seriesItem(const IndexedSeries& s) {
    const QString description =
        s.seriesDescription.isEmpty() ? tr("(no description)") : s.seriesDescription;
    auto* item =
        new QTreeWidgetItem({s.complete ? description : tr("%1 (incomplete)").arg(description),
                             s.modality, QString(), QString::number(s.images)});
    item->setData(0, SeriesUidRole, s.seriesUid);
    item->setData(0, FolderRole, s.folder);
    item->setToolTip(0, tr("%1\n%2 images in %3").arg(description).arg(s.images).arg(s.folder));
    QPixmap thumb;
    if (!s.thumbnail.isEmpty() && thumb.loadFromData(s.thumbnail, "PNG"))
        item->setIcon(0, QIcon(thumb));
    return item;
}

StudyFilter StudyBrowserDock::currentFilter() const {
    return {searchPattern(m_search->text()), m_dateFrom->text(), m_dateTo->text(),
            m_modality->currentData().toString()};
}

void StudyBrowserDock::refresh() {
    if (source() > 0) {
        populate(m_remote);
        return;
    }
    if (!m_index) {
        populate({});
        return;
    }
    try {
        populate(m_index->series(currentFilter()));
    } catch (const StudyIndexError& e) {
        m_status->setText(QString::fromUtf8(e.what()));
    }
}

void StudyBrowserDock::populate(const std::vector<IndexedSeries>& series) {
    m_tree->clear();
    std::map<QString, QTreeWidgetItem*> patients, studies;
    for (const IndexedSeries& s : series) {
        const QString patientKey = s.patientId + '\n' + s.patientName;
        QTreeWidgetItem*& patient = patients[patientKey];
        if (!patient) {
            patient = new QTreeWidgetItem(m_tree, {personName(s.patientName), s.patientId,
                                                   dicomDate(s.patientBirthDate), QString()});
            patient->setToolTip(0, tr("%1 (ID %2)").arg(personName(s.patientName), s.patientId));
            patient->setExpanded(true);
        }
        QTreeWidgetItem*& study = studies[s.studyUid];
        if (!study) {
            study = new QTreeWidgetItem(
                patient, {s.studyDescription.isEmpty() ? tr("(study)") : s.studyDescription,
                          QString(), dicomDate(s.studyDate), QString()});
            study->setToolTip(0, study->text(0)); // the whole name where the column cuts it
            study->setExpanded(true);
        }
        study->addChild(seriesItem(s));
    }
    m_status->setText(
        tr("%n patient(s), %1 series", nullptr, int(patients.size())).arg(series.size()));
}

int StudyBrowserDock::source() const {
    return std::max(m_source->currentIndex(), 0);
}

void StudyBrowserDock::setSource(int index) {
    m_source->setCurrentIndex(index);
}

void StudyBrowserDock::reloadPacsNodes() {
    m_pacs = loadPacsPreferences();
    const int before = source();
    const QSignalBlocker block(m_source);
    m_source->clear();
    m_source->addItem(tr("Local folders"));
    for (const NamedPacsNode& n : m_pacs.nodes)
        m_source->addItem(tr("PACS: %1").arg(n.name));
    m_source->setCurrentIndex(before < m_source->count() ? before : 0);
    m_searchPacs->setEnabled(source() > 0);
}

void StudyBrowserDock::showPacsNodesDialog() {
    auto* dialog = new PacsNodesDialog(m_pacs, this);
    dialog->setAttribute(Qt::WA_DeleteOnClose);
    connect(dialog, &QDialog::accepted, this, &StudyBrowserDock::reloadPacsNodes);
    dialog->open();
}

QString StudyBrowserDock::retrievedFolder() {
    return QDir(QStandardPaths::writableLocation(QStandardPaths::AppDataLocation))
        .filePath("retrieved");
}

// Study level with the search fields, then the series of each study found.
void StudyBrowserDock::searchPacs() {
    if (source() == 0 || source() > m_pacs.nodes.size() || m_searchWatcher->isRunning())
        return;
    const PacsNode node = m_pacs.nodes[source() - 1].node;
    const StudyFilter f = currentFilter();
    QueryFilter query;
    query.patientName = f.patient.toStdString();
    query.modality = f.modality.toStdString();
    if (!f.dateFrom.isEmpty() || !f.dateTo.isEmpty())
        query.studyDate = (f.dateFrom + "-" + f.dateTo).toStdString();
    m_searchPacs->setEnabled(false);
    m_status->setText(tr("Searching %1…").arg(m_pacs.nodes[source() - 1].name));
    m_searchWatcher->setFuture(QtConcurrent::run([node, query, settings = m_pacs.clientSettings()] {
        RemoteSearch out;
        try {
            std::vector<DicomRecord> studies =
                fovea::find(node, settings, QueryLevel::Study, query);
            if (studies.empty() && !query.patientName.empty()) { // the field is a name or an ID
                QueryFilter byId = query;
                byId.patientId = std::exchange(byId.patientName, {});
                studies = fovea::find(node, settings, QueryLevel::Study, byId);
            }
            for (const DicomRecord& study : studies) {
                QueryFilter series;
                series.studyUid = study.at("StudyInstanceUID");
                series.modality = query.modality;
                for (const DicomRecord& r :
                     fovea::find(node, settings, QueryLevel::Series, series)) {
                    IndexedSeries s;
                    auto q = [](const DicomRecord& rec, const char* key) {
                        const auto it = rec.find(key);
                        return it == rec.end() ? QString() : QString::fromStdString(it->second);
                    };
                    s.seriesUid = q(r, "SeriesInstanceUID");
                    s.studyUid = q(study, "StudyInstanceUID");
                    s.patientName = q(study, "PatientName");
                    s.patientId = q(study, "PatientID");
                    s.patientBirthDate = q(study, "PatientBirthDate");
                    s.studyDate = q(study, "StudyDate");
                    s.studyDescription = q(study, "StudyDescription");
                    s.modality = q(r, "Modality");
                    s.seriesDescription = q(r, "SeriesDescription");
                    s.images = q(r, "NumberOfSeriesRelatedInstances").toInt();
                    out.series.push_back(s);
                }
            }
        } catch (const PacsError& e) {
            out.error = QString::fromUtf8(e.what());
        }
        return out;
    }));
}

void StudyBrowserDock::retrieveSeries(const QString& seriesUid) {
    if (source() == 0 || source() > m_pacs.nodes.size() || m_retrieveWatcher->isRunning())
        return;
    const auto it = std::find_if(m_remote.begin(), m_remote.end(),
                                 [&](const IndexedSeries& s) { return s.seriesUid == seriesUid; });
    if (it == m_remote.end())
        return;
    const QString folder = QDir(retrievedFolder()).filePath(it->studyUid + "/" + it->seriesUid);
    if (!QDir().mkpath(folder)) {
        m_status->setText(tr("Cannot create %1").arg(folder));
        return;
    }
    QFile marker(QDir(folder).filePath(IncompleteMarker));
    marker.open(QIODevice::WriteOnly); // stays until the series is whole, even across a crash
    marker.close();
    m_received = std::make_shared<std::atomic<int>>(0);
    m_remaining = std::make_shared<std::atomic<int>>(it->images);
    m_retrieveCancel = std::make_shared<std::atomic<bool>>(false);
    m_cancelRetrieve->setEnabled(true);
    m_status->setText(tr("Retrieving %1…").arg(it->seriesDescription));
    m_progressTimer->start();
    const RetrieveRequest request{it->studyUid.toStdString(), it->seriesUid.toStdString(),
                                  folder.toStdString()};
    m_retrieveWatcher->setFuture(
        QtConcurrent::run([request, folder, seriesUid, node = m_pacs.nodes[source() - 1].node,
                           prefs = m_pacs, database = m_databaseFile, received = m_received,
                           remaining = m_remaining, cancel = m_retrieveCancel] {
            Retrieved out{{}, folder, seriesUid, {}};
            const RetrieveMonitor monitor = [&](const RetrieveProgress& p) {
                received->store(p.received);
                if (p.remaining >= 0)
                    remaining->store(p.remaining);
                return !cancel->load();
            };
            removeStalePartFilesIn(folder); // a retrieve killed before: its unfinished images
            try {
                out.result = prefs.retrieveByMove
                                 ? moveImages(node, prefs.clientSettings(), request,
                                              uint16_t(prefs.storagePort), monitor)
                                 : getImages(node, prefs.clientSettings(), request, monitor);
                if (!out.result.cancelled && out.result.received > 0 && out.result.failed == 0)
                    QFile::remove(QDir(folder).filePath(IncompleteMarker));
            } catch (const PacsError& e) {
                out.error = QString::fromUtf8(e.what());
                out.result.received = received->load();
            }
            try { // whatever arrived is indexed, complete or not
                StudyIndex index(database);
                index.addFolder(retrievedFolder());
                index.rescan(retrievedFolder());
            } catch (const StudyIndexError& e) {
                out.error = QString::fromUtf8(e.what());
            }
            return out;
        }));
}

void StudyBrowserDock::cancelRetrieve() {
    if (m_retrieveCancel)
        m_retrieveCancel->store(true);
}

} // namespace fovea
