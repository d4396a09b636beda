// File → Export and its movies, File → Export Screenshot and the send to a
// PACS node: the workstation's side of DESIGN.md's "Export".
#include "Annotations.h"
#include "CpuSceneRenderer.h"
#include "ExportDialog.h"
#include "ExportFile.h"
#include "ExportRenderer.h"
#include "ImageFile.h"
#include "Keyframes.h"
#include "MainWindow.h"
#include "PacsClient.h"
#include "PacsSettings.h"
#include "ViewArea.h"
#include "VolumeView.h"
#include "WidgetNames.h"

#include <QDir>
#include <QEventLoop>
#include <QFileDialog>
#include <QFileInfo>
#include <QFutureWatcher>
#include <QMessageBox>
#include <QPainter>
#include <QProgressDialog>
#include <QStatusBar>
#include <QTimer>
#include <QtConcurrent/QtConcurrentRun>

namespace fovea {
namespace {

// Runs `work` on the pool behind a window-modal progress dialog named
// `name` whose Cancel sets the flag `work` polls; `work` reports per mille
// done. Waits in a local event loop, so the window keeps painting.
template <class T>
T withProgress(QWidget* parent, const QString& label, const char* name,
               std::function<T(std::atomic<int>& permille, const std::atomic<bool>& cancel)> work,
               std::atomic<bool>& cancel) {
    QProgressDialog progress(label, QObject::tr("Cancel"), 0, 1000, parent);
    named(&progress, name);
    progress.setWindowModality(Qt::WindowModal);
    progress.setMinimumDuration(0);
    progress.setValue(0);
    progress.show(); // at once: the cancel button is there before the first strip
    std::atomic<int> permille{0};
    QFutureWatcher<T> watcher;
    QEventLoop loop;
    QObject::connect(&watcher, &QFutureWatcher<T>::finished, &loop, &QEventLoop::quit);
    QObject::connect(&progress, &QProgressDialog::canceled, parent, [&cancel] { cancel = true; });
    QTimer tick;
    QObject::connect(&tick, &QTimer::timeout, parent, [&] {
        if (progress.wasCanceled()) // cancel() from automation sets it without the signal
            cancel = true;
        progress.setValue(permille.load());
    });
    tick.start(50);
    watcher.setFuture(
        QtConcurrent::run([&work, &permille, &cancel] { return work(permille, cancel); }));
    if (!watcher.isFinished())
        loop.exec();
    return watcher.result();
}

// The files a written export consists of: a movie's folder holds a series.
QStringList exportedFiles(const QString& path) {
    if (!QFileInfo(path).isDir())
        return {path};
    QStringList files;
    for (const QString& name : QDir(path).entryList({"*.dcm"}, QDir::Files, QDir::Name))
        files << QDir(path).filePath(name);
    return files;
}

} // namespace

void MainWindow::exportScreenshot() {
    const QString path = QFileDialog::getSaveFileName(this, tr("Export Screenshot"), "fovea.png",
                                                      tr("PNG images (*.png)"));
    if (path.isEmpty())
        return;
    if (const QString error =
            writeImageFile(m_view->lastFrame().convertToFormat(QImage::Format_RGB888), path);
        !error.isEmpty())
        QMessageBox::warning(this, tr("Export Screenshot"), error);
}

void MainWindow::exportDialog() {
    ExportDialog dialog(m_view->pixelSize(), m_area->sliceLayout(), int(m_movieKeyframes.size()),
                        this);
    if (dialog.exec() != QDialog::Accepted)
        return;
    const QString error = exportView(dialog.request());
    if (!error.isEmpty() && error != tr("the export was cancelled"))
        QMessageBox::warning(this, tr("Export"), error);
}

void MainWindow::addMovieKeyframe() {
    if (!m_controller->hasVolume()) {
        statusBar()->showMessage(tr("no keyframe: no volume is open"), 5000);
        return;
    }
    Scene key = m_scene;
    key.camera = sceneCamera(m_scene, *m_controller->volume());
    if (!m_movieKeyframes.empty() && !keyframeMismatch({m_movieKeyframes.front(), key}).isEmpty())
        m_movieKeyframes.clear(); // another volume or view size: a new movie
    m_movieKeyframes.push_back(std::move(key));
    statusBar()->showMessage(
        m_movieKeyframes.size() < 2
            ? tr("Keyframe 1 added: move the view and add the next")
            : tr("Keyframe %1 added: Export… makes the movie").arg(m_movieKeyframes.size()),
        10000);
}

std::vector<QImage> MainWindow::renderExportFrames(const ExportRequest& request) {
    std::vector<Scene> scenes;
    Scene now = m_scene;
    now.camera = sceneCamera(m_scene, *m_controller->volume());
    if (request.movie == MovieKind::Orbit)
        scenes = orbitScenes(now, request.frames);
    else if (request.movie == MovieKind::Keyframes)
        scenes = keyframeScenes(m_movieKeyframes, request.frames);
    else
        scenes = {now};
    if (scenes.empty())
        return {};
    const ExportRender how{request.scale, request.raysPerPixel};
    const QString label =
        request.movie == MovieKind::None
            ? tr("Rendering the export at full quality…")
            : tr("Rendering the movie's %1 frames at full quality…").arg(scenes.size());
    std::atomic<bool> cancel{false};
    std::vector<QImage> frames = withProgress<std::vector<QImage>>(
        this, label, "exportProgressDialog",
        [&scenes, volume = m_controller->volume(), how](std::atomic<int>& permille,
                                                        const std::atomic<bool>& stop) {
            return renderMovieFrames(
                scenes, volume, how, [&permille](int, double f) { permille = int(f * 1000); },
                &stop);
        },
        cancel);
    if (cancel)
        return {};
    if (request.burnedInAnnotation)
        for (QImage& image : frames) {
            QPainter painter(&image);
            QFont font = painter.font();
            font.setPointSizeF(font.pointSizeF() * request.scale);
            painter.setFont(font);
            drawCornerText(painter, QRectF(image.rect()), cornerText(true),
                           6.0 * request.scale); // asked for: shown
        }
    return frames;
}

QString MainWindow::exportView(const ExportRequest& request) {
    const auto finish = [this](const QString& error, const QString& path) {
        statusBar()->showMessage(error.isEmpty() ? tr("Exported %1").arg(path) : error, 15000);
        return error;
    };
    if (!m_controller->hasVolume())
        return finish(tr("nothing to export: no volume is open"), {});
    if (request.path.isEmpty())
        return finish(tr("the export needs a file name"), {});
    if (request.movie == MovieKind::Keyframes && m_movieKeyframes.size() < 2)
        return finish(tr("a keyframe movie needs two keyframes (File → Add Movie Keyframe)"), {});
    LoadedVolume source; // what a Secondary Capture joins
    source.slicePaths = m_slicePaths;
    source.study = m_study;
    std::vector<QImage> frames;
    if (request.slice)
        frames = {m_area->sliceView(*request.slice)->sliceImageAt(request.scale)};
    else
        frames = renderExportFrames(request);
    if (frames.empty() || frames.front().isNull())
        return finish(tr("the export was cancelled"), {});
    const QString error =
        request.movie == MovieKind::None
            ? writeExport(frames.front(), request.path, m_scene, source, request.burnedInAnnotation)
            : writeMovie(frames, request.fps, request.path, m_scene, source);
    if (!error.isEmpty())
        return finish(error, request.path);
    const bool dicom = isDicomPath(request.path) ||
                       (request.movie != MovieKind::None && QFileInfo(request.path).isDir());
    if (request.sendTo.isEmpty() || !dicom)
        return finish({}, request.path);
    if (const QString why = sendExport(exportedFiles(request.path), request.sendTo); !why.isEmpty())
        return finish(tr("exported %1, but %2").arg(request.path, why), request.path);
    statusBar()->showMessage(tr("Exported %1 and sent it to %2").arg(request.path, request.sendTo),
                             15000);
    return {};
}

QString MainWindow::sendExport(const QStringList& files, const QString& nodeName) {
    const PacsPreferences pacs = loadPacsPreferences();
    const auto node = std::find_if(pacs.nodes.begin(), pacs.nodes.end(),
                                   [&](const NamedPacsNode& n) { return n.name == nodeName; });
    if (node == pacs.nodes.end())
        return tr("there is no PACS node '%1' to send it to").arg(nodeName);
    std::vector<std::string> paths;
    for (const QString& f : files)
        paths.push_back(f.toStdString());
    std::atomic<bool> cancel{false};
    const QString why = withProgress<QString>(
        this, tr("Sending %n image(s) to %1…", "", int(files.size())).arg(nodeName),
        "exportSendProgressDialog",
        [target = node->node, settings = pacs.clientSettings(),
         &paths](std::atomic<int>& permille, const std::atomic<bool>& stop) -> QString {
            try {
                const StoreResult r =
                    storeFiles(target, settings, paths, [&](const StoreProgress& p) {
                        permille =
                            p.total > 0 ? int(1000 * int64_t(p.stored + p.failed) / p.total) : 0;
                        return !stop;
                    });
                if (r.stored == int(paths.size()))
                    return {};
                if (r.cancelled)
                    return QObject::tr("the send was cancelled after %1 of %2 image(s)")
                        .arg(r.stored)
                        .arg(paths.size());
                for (const StoreOutcome& f : r.files)
                    if (!f.stored)
                        return QString::fromStdString(f.message);
                return QObject::tr("%1 of %2 image(s) were stored").arg(r.stored).arg(paths.size());
            } catch (const PacsError& e) {
                return QString::fromUtf8(e.what());
            }
        },
        cancel);
    return why.isEmpty() ? QString() : tr("%1 did not store it: %2").arg(nodeName, why);
}

} // namespace fovea
