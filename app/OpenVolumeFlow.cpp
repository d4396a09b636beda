#include "OpenVolumeFlow.h"

#include "WidgetNames.h"

#include <QDialog>
#include <QDialogButtonBox>
#include <QFileInfo>
#include <QHeaderView>
#include <QLabel>
#include <QProgressDialog>
#include <QTimer>
#include <QTreeWidget>
#include <QVBoxLayout>

#include <climits>
#include <optional>

namespace fovea {
namespace {

// A library's reason, as one line that names what was opened.
QString plainMessage(const QString& path, const QString& reason) {
    const QString line = reason.simplified();
    const QString name = QFileInfo(path).fileName();
    if (line.contains(path) || (!name.isEmpty() && line.contains(name)))
        return line;
    return QStringLiteral("%1: %2").arg(path, line);
}

QString dimsText(Dims d) { return QStringLiteral("%1×%2×%3").arg(d.x).arg(d.y).arg(d.z); }

QString seriesName(const DicomSeries& s) {
    return s.description.empty() ? QString::fromStdString(s.uid) : QString::fromStdString(s.description);
}

enum SeriesColumn { UidColumn, ModalityColumn, DescriptionColumn, DimsColumn, FilesColumn, WarningsColumn };

QTreeWidgetItem* seriesItem(const DicomSeries& s, int index) {
    QStringList warnings;
    for (const std::string& w : s.warnings)
        warnings.append(QString::fromStdString(w));
    auto* item = new QTreeWidgetItem(QStringList{QString::fromStdString(s.uid), QString::fromStdString(s.modality),
                                                 QString::fromStdString(s.description), dimsText(s.geometry.dims),
                                                 QString::number(s.files.size()), warnings.join("; ")});
    item->setData(UidColumn, Qt::UserRole, index);
    item->setToolTip(WarningsColumn, warnings.join('\n'));
    return item;
}

} // namespace

// One open(): what the background work reads and writes. The worker writes
// the results; the GUI thread reads them only after the future finished.
struct OpenVolumeFlow::Job {
    QString path;
    QString seriesUid; // the series to load without asking, or empty
    std::atomic<bool> cancel{false};
    std::atomic<int64_t> slicesDone{0}, sliceCount{0};
    bool working = false; // GUI thread: a background part is running
    std::optional<DicomScan> scan;
    LoadedVolume volume;
    QString error;

    void release() {
        scan.reset();
        volume = {};
    }
};

OpenVolumeFlow::OpenVolumeFlow(QWidget* dialogParent)
    : QObject(dialogParent), m_dialogParent(dialogParent), m_progressTimer(new QTimer(this)) {
    m_progressTimer->setInterval(100);
    connect(m_progressTimer, &QTimer::timeout, this, &OpenVolumeFlow::pollProgress);
}

OpenVolumeFlow::~OpenVolumeFlow() {
    if (m_job) {
        m_job->cancel = true;
        m_pool.wait();
        m_job->release();
    }
    delete m_progressDialog.data();
    delete m_chooser.data();
}

QString OpenVolumeFlow::currentPath() const { return m_job ? m_job->path : QString(); }

// The job outlives its load (the worker holds it), so the loader may tell it
// the slices done from any thread; pollProgress shows them.
LoadProgress OpenVolumeFlow::progressOf(Job* job) {
    return [job](int64_t done, int64_t count) {
        job->slicesDone = done;
        job->sliceCount = count;
    };
}

void OpenVolumeFlow::open(const QString& path, const QString& seriesUid) {
    if (m_job) {
        m_job->cancel = true;
        closeDialogs();
        m_pool.wait();
        m_job->release();
        m_job.reset();
        emit cancelled();
    }
    m_job = std::make_shared<Job>();
    m_job->path = path;
    m_job->seriesUid = seriesUid.isEmpty() ? m_autoSeriesUid : seriesUid;
    const std::shared_ptr<Job> job = m_job;
    if (isPhantomOrVolumeFile(path) || !QFileInfo::exists(path)) {
        showProgress(tr("Loading %1…").arg(path));
        LoadOptions options;
        options.cancel = &job->cancel;
        options.progress = progressOf(job.get());
        run(job, [job, options] { job->volume = loadVolume(job->path, options); }, &OpenVolumeFlow::onLoaded);
        return;
    }
    showProgress(tr("Looking for image series in %1…").arg(path));
    run(job, [job] { job->scan = scanDicom(job->path.toStdString(), &job->cancel); }, &OpenVolumeFlow::onScanned);
}

void OpenVolumeFlow::cancel() {
    if (!m_job)
        return;
    m_job->cancel = true;
    closeDialogs();
    // With work running, cancelled() waits for it to stop (see run()).
    if (!m_job->working)
        finish([this] { emit cancelled(); });
}

// Runs `work` on the thread pool, then `done` on this thread, unless the job
// was cancelled or replaced meanwhile. Exceptions become the job's error.
void OpenVolumeFlow::run(const std::shared_ptr<Job>& job, std::function<void()> work,
                         void (OpenVolumeFlow::*done)(const std::shared_ptr<Job>&)) {
    job->working = true;
    m_pool.start(
        [job, task = std::move(work)] {
            try {
                task();
            } catch (const std::bad_alloc&) {
                job->error = tr("%1: not enough memory to load it").arg(job->path);
            } catch (const std::exception& e) {
                job->error = plainMessage(job->path, QString::fromUtf8(e.what()));
            } catch (...) { // nothing may escape a pool thread
                job->error = tr("%1: could not be loaded (an unknown error)").arg(job->path);
            }
        },
        [this, job, done] {
            job->working = false;
            if (job != m_job)
                return;
            if (job->cancel)
                finish([this] { emit cancelled(); });
            else
                (this->*done)(job);
        });
}

void OpenVolumeFlow::onScanned(const std::shared_ptr<Job>& job) {
    if (!job->error.isEmpty()) {
        finish([this, error = job->error] { emit failed(error); });
        return;
    }
    const DicomScan& scan = *job->scan;
    const std::string path = job->path.toStdString();
    const std::string uid = job->seriesUid.toStdString();
    if (!uid.empty() || scan.series.size() < 2) {
        const DicomSeries* chosen = fovea::chooseSeries(scan, uid);
        if (!chosen) {
            const QString message = QString::fromStdString(nothingLoadableMessage(path, scan, uid));
            finish([this, message] { emit failed(message); });
            return;
        }
        startLoad(job, int(chosen - scan.series.data()));
        return;
    }
    showSeriesChooser(job);
}

void OpenVolumeFlow::showSeriesChooser(const std::shared_ptr<Job>& job) {
    closeDialogs();
    const DicomScan& scan = *job->scan;
    auto* dialog = named(new QDialog(m_dialogParent), "seriesChooserDialog");
    dialog->setWindowTitle(tr("Choose a Series"));
    dialog->setWindowModality(Qt::WindowModal);
    auto* layout = new QVBoxLayout(dialog);
    layout->addWidget(new QLabel(
        tr("%1 holds %2 image series. Choose the one to open:").arg(job->path).arg(scan.series.size()), dialog));
    auto* list = named(new QTreeWidget(dialog), "seriesList");
    list->setHeaderLabels({tr("Series UID"), tr("Modality"), tr("Description"), tr("Size"), tr("Files"), tr("Warnings")});
    list->setRootIsDecorated(false);
    list->setSelectionMode(QAbstractItemView::SingleSelection);
    const DicomSeries* largest = fovea::chooseSeries(scan, {});
    for (size_t i = 0; i < scan.series.size(); ++i) {
        list->addTopLevelItem(seriesItem(scan.series[i], int(i)));
        if (&scan.series[i] == largest)
            list->setCurrentItem(list->topLevelItem(int(i)));
    }
    list->header()->setSectionResizeMode(QHeaderView::ResizeToContents);
    layout->addWidget(list);
    if (!scan.skipped.empty())
        layout->addWidget(new QLabel(tr("%n other file(s) are not image series.", nullptr, int(scan.skipped.size())), dialog));
    auto* buttons = named(new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel, dialog), "seriesChooserButtons");
    layout->addWidget(buttons);
    connect(buttons, &QDialogButtonBox::accepted, dialog, &QDialog::accept);
    connect(buttons, &QDialogButtonBox::rejected, dialog, &QDialog::reject);
    connect(list, &QTreeWidget::itemDoubleClicked, dialog, &QDialog::accept);
    connect(dialog, &QDialog::accepted, this, [this, job, list] {
        if (job == m_job && list->currentItem())
            startLoad(job, list->currentItem()->data(UidColumn, Qt::UserRole).toInt());
        else if (job == m_job)
            cancel();
    });
    connect(dialog, &QDialog::rejected, this, [this, job] {
        if (job == m_job)
            cancel();
    });
    dialog->resize(720, 300);
    m_chooser = dialog;
    dialog->open();
    emit seriesChooserShown();
}

void OpenVolumeFlow::startLoad(const std::shared_ptr<Job>& job, int seriesIndex) {
    closeDialogs();
    const DicomSeries series = job->scan->series[size_t(seriesIndex)];
    showProgress(tr("Loading %1 from %2…").arg(seriesName(series), job->path));
    const LoadProgress progress = progressOf(job.get());
    run(job, [job, series, progress] { job->volume = loadScannedSeries(series, progress, &job->cancel); },
        &OpenVolumeFlow::onLoaded);
}

void OpenVolumeFlow::onLoaded(const std::shared_ptr<Job>& job) {
    if (!job->error.isEmpty()) {
        finish([this, error = job->error] { emit failed(error); });
        return;
    }
    pollProgress(); // the last count, however fast the load was
    finish([this, volume = job->volume, path = job->path] { emit loaded(volume, path); });
}

// Idle before the outcome is told, so that its receiver may open() again.
void OpenVolumeFlow::finish(const std::function<void()>& emitOutcome) {
    closeDialogs();
    if (m_job)
        m_job->release();
    m_job.reset();
    emitOutcome();
}

void OpenVolumeFlow::showProgress(const QString& text) {
    if (!m_progressDialog) {
        auto* dialog = named(new QProgressDialog(m_dialogParent), "loadProgressDialog");
        dialog->setWindowTitle(tr("Open Volume"));
        dialog->setWindowModality(Qt::WindowModal);
        dialog->setAutoReset(false); // DICOM may decode in two passes
        dialog->setAutoClose(false);
        dialog->setMinimumDuration(300);
        connect(dialog, &QProgressDialog::canceled, this, &OpenVolumeFlow::cancel);
        m_progressDialog = dialog;
    }
    m_progressDialog->setLabelText(text);
    m_progressDialog->setRange(0, 0); // busy until a slice count is known
    m_progressDialog->setValue(0);
    m_progressTimer->start();
}

// Progress comes from the decoding threads as two atomics; reading them on a
// timer keeps those threads from flooding the event queue.
void OpenVolumeFlow::pollProgress() {
    if (!m_job)
        return;
    const qint64 done = m_job->slicesDone, count = m_job->sliceCount;
    emit progressChanged(done, count);
    if (m_progressDialog && count > 0) {
        const int maximum = int(std::min<qint64>(count, INT_MAX));
        if (m_progressDialog->maximum() != maximum)
            m_progressDialog->setRange(0, maximum);
        m_progressDialog->setValue(int(std::min<qint64>(done, maximum))); // may process events: keep it last
    }
}

// The dialogs may be emitting the signal that led here: they go later.
void OpenVolumeFlow::closeDialogs() {
    m_progressTimer->stop();
    for (QDialog* dialog : {static_cast<QDialog*>(m_progressDialog.data()), m_chooser.data()}) {
        if (!dialog)
            continue;
        disconnect(dialog, nullptr, this, nullptr);
        dialog->hide();
        dialog->deleteLater();
    }
    m_progressDialog = nullptr;
    m_chooser = nullptr;
}

} // namespace fovea
