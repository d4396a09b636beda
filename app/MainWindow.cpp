#include "MainWindow.h"

#include "RenderController.h"
#include "VolumeView.h"
#include "WindowLevelDock.h"

#include <QAction>
#include <QCloseEvent>
#include <QFileDialog>
#include <QLabel>
#include <QMenuBar>
#include <QMessageBox>
#include <QSettings>
#include <QStatusBar>
#include <QtConcurrent/QtConcurrentRun>

namespace fovea {

MainWindow::MainWindow(QWidget* parent) : QMainWindow(parent) {
    setObjectName("mainWindow");
    setAccessibleName("mainWindow");
    setWindowTitle("Fovea");
    m_view = new VolumeView(this);
    setCentralWidget(m_view);
    m_windowLevel = new WindowLevelDock(this);
    addDockWidget(Qt::RightDockWidgetArea, m_windowLevel);
    m_controller = new RenderController(this);

    m_volumeLabel = new QLabel(this);
    m_volumeLabel->setObjectName("volumeStatusLabel");
    m_frameLabel = new QLabel(this);
    m_frameLabel->setObjectName("frameStatusLabel");
    statusBar()->addWidget(m_volumeLabel, 1);
    statusBar()->addPermanentWidget(m_frameLabel);
    buildMenus();

    connect(m_windowLevel, &WindowLevelDock::windowChanged, this, [this](WindowLevel w) {
        updateScene([w](Scene& s) { s.tf = TransferFunction::fromWindowLevel(w); });
    });
    connect(m_view, &VolumeView::rotateRequested, this, [this](double az, double el) {
        updateScene([az, el](Scene& s) {
            if (!s.camera)
                return;
            azimuth(*s.camera, az);
            elevation(*s.camera, el);
            orthogonalizeViewUp(*s.camera);
        });
    });
    connect(m_view, &VolumeView::zoomRequested, this, [this](double factor) {
        updateScene([factor](Scene& s) {
            if (s.camera)
                dolly(*s.camera, factor);
        });
    });
    connect(m_view, &VolumeView::resetCameraRequested, this, [this] {
        updateScene([this](Scene& s) {
            if (m_controller->hasVolume())
                s.camera = m_controller->defaultCamera(s);
        });
    });
    connect(m_view, &VolumeView::pixelSizeChanged, this, [this](QSize size) {
        updateScene([size](Scene& s) {
            s.viewportWidth = size.width();
            s.viewportHeight = size.height();
        });
    });
    connect(m_view, &VolumeView::frameShown, this, &MainWindow::frameShown);
    connect(m_controller, &RenderController::frameReady, this, &MainWindow::onFrameReady);
    connect(&m_loader, &QFutureWatcher<LoadResult>::finished, this, &MainWindow::onVolumeLoaded);

    QSettings settings;
    restoreGeometry(settings.value("mainWindow/geometry").toByteArray());
    restoreState(settings.value("mainWindow/state").toByteArray());
}

MainWindow::~MainWindow() { m_loader.waitForFinished(); }

void MainWindow::buildMenus() {
    QMenu* file = menuBar()->addMenu(tr("&File"));
    file->setObjectName("fileMenu");
    QAction* open = file->addAction(tr("&Open Volume…"), this, &MainWindow::openFileDialog);
    open->setObjectName("openAction");
    open->setShortcut(QKeySequence::Open);
    QAction* openFolder = file->addAction(tr("Open DICOM &Folder…"), this, [this] {
        const QString dir = QFileDialog::getExistingDirectory(this, tr("Open DICOM Folder"));
        if (!dir.isEmpty())
            openVolume(dir);
    });
    openFolder->setObjectName("openFolderAction");
    QAction* shot = file->addAction(tr("&Export Screenshot…"), this, &MainWindow::exportScreenshot);
    shot->setObjectName("exportScreenshotAction");
    file->addSeparator();
    QAction* quit = file->addAction(tr("&Quit"), this, &QWidget::close);
    quit->setObjectName("quitAction");
    quit->setShortcut(QKeySequence::Quit);
    QMenu* view = menuBar()->addMenu(tr("&View"));
    view->setObjectName("viewMenu");
    view->addAction(m_windowLevel->toggleViewAction());
}

void MainWindow::openVolume(const QString& spec) {
    m_loader.waitForFinished();
    m_volumeLabel->setText(tr("Loading %1…").arg(spec));
    m_view->setMessage(tr("Loading %1…").arg(spec));
    m_scene.volume = spec;
    m_loader.setFuture(QtConcurrent::run([spec]() {
        LoadResult r;
        try {
            r.loaded = loadVolume(spec);
        } catch (const InputError& e) {
            r.error = QString::fromUtf8(e.what());
        } catch (const std::bad_alloc&) {
            r.error = QStringLiteral("%1: not enough memory to load it").arg(spec);
        }
        return r;
    }));
}

void MainWindow::onVolumeLoaded() {
    const LoadResult r = m_loader.result();
    if (!r.error.isEmpty()) {
        m_volumeLabel->setText(tr("Could not open %1").arg(m_scene.volume));
        m_view->setMessage(r.error);
        emit loadFailed(r.error);
        return;
    }
    m_controller->setVolume(r.loaded.volume);
    const Dims d = r.loaded.volume->dims();
    const Vec3 s = r.loaded.volume->spacing;
    m_volumeLabel->setText(tr("%1 — %2×%3×%4 voxels, %5×%6×%7 mm")
                               .arg(m_scene.volume)
                               .arg(d.x).arg(d.y).arg(d.z)
                               .arg(s.x, 0, 'g', 4).arg(s.y, 0, 'g', 4).arg(s.z, 0, 'g', 4));
    setWindowTitle(tr("Fovea — %1").arg(m_scene.volume));
    const QSize size = m_view->pixelSize();
    m_scene.viewportWidth = size.width();
    m_scene.viewportHeight = size.height();
    m_scene.camera = m_controller->defaultCamera(m_scene);
    emit volumeLoaded();
    m_controller->requestFrame(m_scene);
}

void MainWindow::setSceneJson(const QJsonObject& json) {
    Scene next = Scene::fromJson(json);
    const bool newVolume = next.volume != m_scene.volume;
    next.viewportWidth = m_view->pixelSize().width();
    next.viewportHeight = m_view->pixelSize().height();
    m_scene = next;
    if (const auto w = m_scene.tf.windowLevel())
        m_windowLevel->setWindow(*w);
    if (newVolume)
        openVolume(m_scene.volume);
    else
        m_controller->requestFrame(m_scene);
}

void MainWindow::updateScene(const std::function<void(Scene&)>& change) {
    change(m_scene);
    m_controller->requestFrame(m_scene);
}

void MainWindow::onFrameReady(const QImage& frame, double ms, qint64 samples) {
    m_view->setFrame(frame);
    m_frameLabel->setText(tr("CPU frame %1 ms, %2 M samples").arg(ms, 0, 'f', 1).arg(double(samples) / 1e6, 0, 'f', 2));
}

void MainWindow::openFileDialog() {
    const QString path = QFileDialog::getOpenFileName(
        this, tr("Open Volume"), QString(), tr("Volumes (*.dcm DICOMDIR *.nrrd *.nhdr *.mha *.mhd *.nii *.nii.gz);;All files (*)"));
    if (!path.isEmpty())
        openVolume(path);
}

void MainWindow::exportScreenshot() {
    const QString path = QFileDialog::getSaveFileName(this, tr("Export Screenshot"), "fovea.png",
                                                      tr("PNG images (*.png)"));
    if (path.isEmpty())
        return;
    if (!m_view->lastFrame().convertToFormat(QImage::Format_RGB888).save(path, "PNG"))
        QMessageBox::warning(this, tr("Export Screenshot"), tr("Could not write %1.").arg(path));
}

void MainWindow::closeEvent(QCloseEvent* event) {
    QSettings settings;
    settings.setValue("mainWindow/geometry", saveGeometry());
    settings.setValue("mainWindow/state", saveState());
    QMainWindow::closeEvent(event);
}

} // namespace fovea
