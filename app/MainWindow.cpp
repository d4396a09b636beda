#include "MainWindow.h"

#include "MemoryBudget.h"

#include "CpuSceneRenderer.h"
#include "CutDock.h"
#include "DicomTagsDock.h"
#include "EyeTrackerDock.h"
#include "GazeRoiDriver.h"
#include "HelpDialogs.h"
#include "ExportFile.h"
#include "ExportRenderer.h"
#include "ImageFile.h"
#include "LensDock.h"
#include "OpenVolumeFlow.h"
#include "OversamplingDock.h"
#include "PacsClient.h"
#include "PacsSettings.h"
#include "PerformanceDock.h"
#include "RecentFiles.h"
#include "RenderingDock.h"
#include "ShadingGroup.h"
#include "StudyBrowserDock.h"
#include "TransferFunctionDock.h"
#include "ViewArea.h"
#include "VolumeCache.h"
#include "VolumePicker.h"
#include "VolumeView.h"
#include "WidgetNames.h"
#include "WindowLevelDock.h"

#include <QAction>
#include <QCloseEvent>
#include <QDragEnterEvent>
#include <QDropEvent>
#include <QElapsedTimer>
#include <QFileDialog>
#include <QGuiApplication>
#include <QLabel>
#include <QMenuBar>
#include <QMessageBox>
#include <QMimeData>
#include <QScreen>
#include <QScrollArea>
#include <QSettings>
#include <QStatusBar>
#include <QToolBar>
#include <QProgressDialog>
#include <QFutureWatcher>
#include <QEventLoop>
#include <QPainter>
#include <QTimer>
#include <QUndoCommand>
#include <QUndoStack>
#include <QtConcurrent/QtConcurrentRun>

#include <cmath>

namespace fovea {
namespace {

constexpr int DockColumnWidth = 330;
constexpr double DefaultScreenShare = 0.8;

// The ROI kept inside a resized view (a layout switch): as it was where it
// still lies inside, else no larger than the view and centred in it.
PixelRect keptInside(PixelRect roi, QSize view) {
    if (roi.x >= 0 && roi.y >= 0 && roi.x + roi.width <= view.width() && roi.y + roi.height <= view.height())
        return roi;
    const int w = std::clamp(roi.width, 1, std::max(view.width(), 1)), h = std::clamp(roi.height, 1, std::max(view.height(), 1));
    return {(view.width() - w) / 2, (view.height() - h) / 2, w, h};
}

// The lens a freshly opened volume starts with: centred, 10 % of the view.
PixelRect defaultRoi(QSize view) {
    const int w = int(std::lround(view.width() * std::sqrt(0.1)));
    const int h = int(std::lround(view.height() * std::sqrt(0.1)));
    return {(view.width() - w) / 2, (view.height() - h) / 2, w, h};
}

QString droppedPath(const QMimeData* mime) {
    if (!mime || !mime->hasUrls() || mime->urls().isEmpty() || !mime->urls().first().isLocalFile())
        return {};
    return mime->urls().first().toLocalFile();
}

} // namespace

MainWindow::MainWindow(QWidget* parent) : QMainWindow(parent) {
    setObjectName("mainWindow");
    setAccessibleName("mainWindow");
    setWindowTitle("Fovea");
    setAcceptDrops(true);
    m_view = new VolumeView(this);
    m_area = new ViewArea(m_view, this);
    setCentralWidget(m_area);
    m_picker = new VolumePicker(this);
    m_controller = new RenderController(this);
    m_controller->setGlRunner(&m_glRunner);
    m_flow = new OpenVolumeFlow(this);
    m_recent = new RecentFiles(this);
    m_histogram = new QFutureWatcher<VolumeHistogram>(this);
    buildDocks();
    connect(m_histogram, &QFutureWatcher<VolumeHistogram>::finished, this, [this] {
        if (m_histogram->future().isValid() && m_histogram->future().resultCount() > 0 &&
            !(m_histogramCancel && m_histogramCancel->load()))
            m_transferFunction->setHistogram(m_histogram->result());
    });

    m_volumeLabel = new QLabel(this);
    m_volumeLabel->setObjectName("volumeStatusLabel");
    m_frameLabel = new QLabel(this);
    m_frameLabel->setObjectName("frameStatusLabel");
    m_cutLabel = named(new QLabel(this), "cutStatusLabel");
    statusBar()->addWidget(m_volumeLabel, 1);
    statusBar()->addPermanentWidget(m_cutLabel);
    statusBar()->addPermanentWidget(m_frameLabel);
    buildMenus();
    connectView();
    connectDocks();
    connectInspectionTools();

    connect(m_controller, &RenderController::frameReady, this, &MainWindow::onFrameReady);
    connect(m_controller, &RenderController::idle, this, &MainWindow::renderIdle);
    connect(m_controller, &RenderController::renderError, this, &MainWindow::showError);
    connect(m_controller, &RenderController::contextReady, this, [this](double scale, Dims dims, const QString& gpu) {
        m_rendering->setContextInfo(scale, dims, gpu);
        statusBar()->clearMessage();
    });
    connect(m_controller, &RenderController::contextProgress, this, [this](double done) {
        statusBar()->showMessage(tr("Downsampling the context volume for the GPU… %1 %").arg(int(done * 100)));
    });
    connect(m_flow, &OpenVolumeFlow::loaded, this, &MainWindow::onVolumeLoaded);
    connect(m_flow, &OpenVolumeFlow::failed, this, &MainWindow::onLoadFailed);
    connect(m_flow, &OpenVolumeFlow::cancelled, this, [this] {
        if (m_startingLoad) // the load a new one replaces: the new one's scene stands
            return;
        restoreFallback();
        m_volumeLabel->setText(tr("Opening cancelled"));
        m_view->setMessage(m_loadedOnce ? QString() : tr("Open a volume with File → Open"));
    });
    connect(m_recent, &RecentFiles::openRequested, this, [this](const QString& path) { openVolume(path); });

    QSettings settings;
    m_geometryRestored = restoreGeometry(settings.value("mainWindow/geometry").toByteArray());
    restoreState(settings.value("mainWindow/state").toByteArray());
}

MainWindow::~MainWindow() {
    if (m_histogramCancel)
        m_histogramCancel->store(true);
    m_histogram->waitForFinished();
    delete m_flow; // cancels and waits for a load in flight
    m_flow = nullptr;
    // The controller's GPU pass releases its GL objects in m_glRunner's context.
    delete m_controller;
    m_controller = nullptr;
}

// One column to the right of the view, so the view keeps most of the
// window: the picture's controls tabbed above, the inspection tools below.
void MainWindow::buildDocks() {
    m_windowLevel = new WindowLevelDock(this);
    m_transferFunction = new TransferFunctionDock(this);
    m_transferFunction->setTransferFunction(m_scene.tf);
    m_scene.shading = savedShading();
    m_rendering = new RenderingDock(this);
    m_rendering->setScene(m_scene);
    m_performance = new PerformanceDock(this);
    m_lens = new LensDock(this);
    m_oversampling = new OversamplingDock(this);
    m_cuts = new CutDock(this);
    m_eyeTracker = new EyeTrackerDock(this);
    m_studies = new StudyBrowserDock(this);
    m_tags = new DicomTagsDock(this);
    for (QDockWidget* dock : docks()) {
        scrollable(dock);
        addDockWidget(Qt::RightDockWidgetArea, dock);
    }
    tabifyDockWidget(m_windowLevel, m_transferFunction);
    tabifyDockWidget(m_transferFunction, m_rendering);
    tabifyDockWidget(m_rendering, m_performance);
    tabifyDockWidget(m_performance, m_studies);
    tabifyDockWidget(m_studies, m_tags);
    tabifyDockWidget(m_lens, m_oversampling);
    tabifyDockWidget(m_oversampling, m_cuts);
    tabifyDockWidget(m_cuts, m_eyeTracker);
    m_windowLevel->raise();
    m_lens->raise();
    resizeDocks({m_windowLevel}, {DockColumnWidth}, Qt::Horizontal);
    m_defaultState = saveState();
}

// A dock's controls scroll inside it rather than make the window taller
// than a laptop's screen.
void MainWindow::scrollable(QDockWidget* dock) {
    QWidget* body = dock->widget();
    auto* scroll = new QScrollArea(dock);
    scroll->setObjectName(dock->objectName() + "Scroll");
    scroll->setFrameShape(QFrame::NoFrame);
    scroll->setWidgetResizable(true);
    scroll->setWidget(body);
    dock->setWidget(scroll);
}

std::vector<QDockWidget*> MainWindow::docks() const {
    return {m_windowLevel, m_transferFunction, m_rendering, m_performance,
            m_studies,     m_tags,             m_lens, m_oversampling, m_cuts, m_eyeTracker};
}

// A share of the screen, centred, and never past it: a restored geometry
// from a larger screen is brought inside too.
void MainWindow::placeOnScreen() {
    const QRect available = (screen() ? screen() : QGuiApplication::primaryScreen())->availableGeometry();
    if (!m_geometryRestored)
        resize(available.size() * DefaultScreenShare);
    resize(size().boundedTo(available.size()));
    if (!m_geometryRestored || !available.contains(frameGeometry()))
        move(available.center() - QPoint(width() / 2, height() / 2));
}

void MainWindow::resetLayout() {
    restoreState(m_defaultState);
    for (QDockWidget* dock : findChildren<QDockWidget*>())
        dock->show();
    m_windowLevel->raise();
    m_lens->raise();
    m_geometryRestored = false;
    placeOnScreen();
}

void MainWindow::showStandardView(StandardView view) {
    if (!m_controller->hasVolume())
        return;
    double bounds[6];
    m_controller->volume()->bounds(bounds);
    const double aspect = double(m_scene.viewportWidth) / double(std::max(m_scene.viewportHeight, 1));
    const Camera projection = m_scene.camera.value_or(Camera{});
    updateScene([&](Scene& s) { s.camera = standardView(view, bounds, aspect, projection); });
}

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
    m_recent->menu()->setTitle(tr("Open &Recent"));
    file->addMenu(m_recent->menu());
    file->addSeparator();
    QAction* loadScene = file->addAction(tr("&Load Scene…"), this, &MainWindow::loadSceneDialog);
    loadScene->setObjectName("loadSceneAction");
    QAction* saveScene = file->addAction(tr("&Save Scene…"), this, &MainWindow::saveSceneDialog);
    saveScene->setObjectName("saveSceneAction");
    saveScene->setShortcut(QKeySequence::Save);
    file->addSeparator();
    QAction* exportView = file->addAction(tr("&Export…"), this, &MainWindow::exportDialog);
    exportView->setObjectName("exportAction");
    exportView->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_E));
    exportView->setToolTip(tr("The 3-D view at full quality, or a slice view, as PNG, TIFF or DICOM Secondary Capture"));
    QAction* shot = file->addAction(tr("Export &Screenshot…"), this, &MainWindow::exportScreenshot);
    shot->setObjectName("exportScreenshotAction");
    QAction* keyframe = file->addAction(tr("Add Movie &Keyframe"), this, &MainWindow::addMovieKeyframe);
    keyframe->setObjectName("movieKeyframeAction");
    keyframe->setToolTip(tr("The 3-D view as it is now becomes the movie's next keyframe (Export… makes the movie)"));
    QAction* clearKeys = file->addAction(tr("Clear Movie Keyframes"), this, [this] {
        m_movieKeyframes.clear();
        statusBar()->showMessage(tr("The movie keyframes are cleared"), 5000);
    });
    clearKeys->setObjectName("movieClearKeyframesAction");
    file->addSeparator();
    buildCacheAction(file);
    file->addSeparator();
    QAction* quit = file->addAction(tr("&Quit"), this, &QWidget::close);
    quit->setObjectName("quitAction");
    quit->setShortcut(QKeySequence::Quit);
    buildEditMenu();
    QMenu* view = menuBar()->addMenu(tr("&View"));
    view->setObjectName("viewMenu");
    for (QDockWidget* dock : docks())
        view->addAction(dock->toggleViewAction());
    view->addSeparator();
    view->addAction(tr("Reset &Layout"), this, &MainWindow::resetLayout)->setObjectName("resetLayoutAction");
    buildViewActions(view);
    buildSliceActions(view);
    buildHelpMenu();
}

// The standard views, in the View menu and on a toolbar above the view.
// Volumes beyond the memory budget stay in the cache folder between runs
// (VolumeCache.h); this lets the user take that disk back. The text says
// what it would free each time the menu opens.
void MainWindow::buildCacheAction(QMenu* file) {
    QAction* remove = file->addAction(tr("Remove Cached Volumes"));
    remove->setObjectName("removeCachedVolumesAction");
    remove->setStatusTip(tr("Deletes the copies of volumes larger than the memory budget kept to open them "
                            "again quickly; open volumes are not affected"));
    auto describe = [remove] {
        const CacheFolderUse use = volumeCacheUse();
        remove->setEnabled(use.files > 0);
        remove->setText(use.files > 0 ? tr("Remove Cached Volumes (%n, %1)", "", use.files)
                                            .arg(QString::fromStdString(formatBytes(use.bytes)))
                                      : tr("Remove Cached Volumes"));
    };
    connect(file, &QMenu::aboutToShow, remove, describe);
    connect(remove, &QAction::triggered, this, [this, describe] {
        const CacheFolderUse removed = removeCachedVolumes();
        statusBar()->showMessage(removed.files > 0 ? tr("Removed %n cached volume(s), %1 freed", "", removed.files)
                                                         .arg(QString::fromStdString(formatBytes(removed.bytes)))
                                                   : tr("No cached volumes to remove"),
                                 10000);
        describe();
    });
    describe();
}

void MainWindow::buildViewActions(QMenu* viewMenu) {
    // Window-wide: they work whatever widget has the focus (a text field
    // keeps its typed letters: it takes them before any shortcut).
    QAction* reset = viewMenu->addAction(tr("&Reset Camera"));
    reset->setObjectName("resetCameraAction");
    reset->setShortcut(QKeySequence(Qt::Key_R));
    connect(reset, &QAction::triggered, this, [this] {
        updateScene([this](Scene& s) {
            if (m_controller->hasVolume())
                s.camera = m_controller->defaultCamera(s);
        });
    });
    QAction* lens = viewMenu->addAction(tr("ROI &Lens On/Off"));
    lens->setObjectName("roiToggleAction");
    lens->setShortcut(QKeySequence(Qt::Key_L));
    connect(lens, &QAction::triggered, m_view, &VolumeView::toggleRoi);
    QMenu* standard = named(viewMenu->addMenu(tr("&Standard Views")), "standardViewsMenu");
    QToolBar* bar = named(addToolBar(tr("Standard Views")), "viewsToolBar");
    const char* labels[] = {"A", "P", "L", "R", "S", "I"};
    int key = Qt::Key_1;
    for (StandardView v : AllStandardViews) {
        const QString name = QString::fromLatin1(standardViewName(v));
        const QString title = name.left(1).toUpper() + name.mid(1);
        auto* action = new QAction(labels[int(v)], this);
        action->setObjectName(name + "ViewAction");
        action->setToolTip(tr("%1 view (Ctrl+%2)").arg(title).arg(int(v) + 1));
        action->setShortcut(QKeySequence(Qt::CTRL | Qt::Key(key++)));
        connect(action, &QAction::triggered, this, [this, v] { showStandardView(v); });
        bar->addAction(action);
        QAction* item = standard->addAction(tr("%1 View").arg(title));
        item->setObjectName(name + "ViewMenuAction");
        connect(item, &QAction::triggered, action, &QAction::trigger);
    }
}

// The slice layout and its options, kept across sessions.
void MainWindow::buildSliceActions(QMenu* viewMenu) {
    viewMenu->addSeparator();
    auto toggle = [this, viewMenu](const QString& text, const char* name, const char* key, bool byDefault) {
        QAction* action = viewMenu->addAction(text);
        action->setObjectName(QString::fromLatin1(name));
        action->setCheckable(true);
        action->setChecked(QSettings().value(key, byDefault).toBool());
        connect(action, &QAction::toggled, this, [key](bool on) { QSettings().setValue(key, on); });
        return action;
    };
    QAction* layout = toggle(tr("3D + &Slices"), "sliceLayoutAction", "view/sliceLayout", false);
    layout->setShortcut(QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_L));
    connect(layout, &QAction::toggled, this, [this](bool on) {
        m_area->setSliceLayout(on);
        showCrosshairMarker();
    });
    m_area->setSliceLayout(layout->isChecked());
    QAction* smooth = toggle(tr("Smooth Slices"), "linearSlicesAction", "view/linearSlices", true);
    auto interpolation = [](bool on) { return on ? SliceInterpolation::Linear : SliceInterpolation::Nearest; };
    connect(smooth, &QAction::toggled, this, [this, interpolation](bool on) { m_area->setInterpolation(interpolation(on)); });
    m_area->setInterpolation(interpolation(smooth->isChecked()));
    m_annotationsAction = toggle(tr("&Annotations"), "annotationsAction", "view/annotations", true);
    m_anonymiseAction = toggle(tr("Anon&ymise"), "anonymiseAction", "view/anonymise", false);
    m_anonymiseAction->setToolTip(tr("Hide the patient's name, ID and dates (for screenshots and teaching)"));
    for (QAction* a : {m_annotationsAction, m_anonymiseAction})
        connect(a, &QAction::toggled, this, &MainWindow::showAnnotations);
    QAction* axes = viewMenu->addAction(tr("Reset Slice &Planes"));
    axes->setObjectName("resetSlicePlanesAction");
    axes->setToolTip(tr("Turn the oblique slice planes back to the acquisition axes"));
    axes->setShortcut(QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_A));
    connect(axes, &QAction::triggered, m_area, &ViewArea::resetTilt);
    m_roiFollowsCrosshair = toggle(tr("ROI Follows Crosshair"), "roiFollowsCrosshairAction", "view/roiFollowsCrosshair", false);
    connect(m_roiFollowsCrosshair, &QAction::toggled, this, [this](bool on) {
        if (on)
            onCrosshairChanged();
    });
}

void MainWindow::buildHelpMenu() {
    QMenu* help = named(menuBar()->addMenu(tr("&Help")), "helpMenu");
    help->addAction(tr("&Keyboard and Mouse…"), this, [this] {
            showHelpDialog(this, "bindingsDialog", tr("Keyboard and Mouse"), bindingsText());
        })->setObjectName("bindingsAction");
    help->addAction(tr("&About Fovea…"), this, [this] {
            showHelpDialog(this, "aboutDialog", tr("About Fovea"), aboutText(m_controller->glRenderer()));
        })->setObjectName("aboutAction");
}

void MainWindow::connectView() {
    connect(m_view, &VolumeView::rotateRequested, this, [this](double az, double el) {
        moveCamera([az, el](Camera& c) {
            azimuth(c, az);
            elevation(c, el);
            orthogonalizeViewUp(c);
        });
    });
    connect(m_view, &VolumeView::zoomRequested, this,
            [this](double factor) { moveCamera([factor](Camera& c) { dolly(c, factor); }); });
    connect(m_view, &VolumeView::panRequested, this, [this](double dx, double dy) {
        const int height = m_scene.viewportHeight;
        moveCamera([dx, dy, height](Camera& c) { pan(c, dx, dy, height); });
    });
    connect(m_view, &VolumeView::roiChangeRequested, this, &MainWindow::setRoi);
    connect(m_view, &VolumeView::interactionStarted, this, [this] { m_controller->setInteracting(true); });
    connect(m_view, &VolumeView::interactionFinished, this, [this] { m_controller->setInteracting(false); });
    connect(m_view, &VolumeView::pixelSizeChanged, this, [this](QSize size) {
        updateScene([size](Scene& s) {
            s.viewportWidth = size.width();
            s.viewportHeight = size.height();
            if (s.roi)
                s.roi = keptInside(*s.roi, size);
        });
        m_gazeRoi->setRoi(m_scene.roi);
        showRoi();
    });
    connect(m_view, &VolumeView::frameShown, this, &MainWindow::frameShown);
    connect(m_view, &VolumeView::frameShown, m_performance, qOverload<>(&PerformanceDock::framePainted));
    // In the slice layout a click in the 3-D view puts the crosshair on what it shows there.
    connect(m_view, &VolumeView::clicked, this, [this](QPointF pixel) {
        if (m_area->sliceLayout() && m_controller->hasVolume())
            m_picker->pick(m_scene, pixel);
    });
    connect(m_picker, &VolumePicker::picked, this, [this](std::optional<Vec3> point) {
        if (point)
            m_area->setCrosshair(*point);
        else
            statusBar()->showMessage(tr("Nothing visible there to place the crosshair on"), 5000);
    });
    connect(m_area, &ViewArea::crosshairChanged, this, &MainWindow::onCrosshairChanged);
}

// The 3-D view marks where the crosshair projects, and the ROI follows it
// when asked to (its size kept, its centre on the crosshair).
void MainWindow::showSliceTags() {
    if (!m_tags->isVisible() || !m_controller->hasVolume())
        return;
    if (m_slicePaths.isEmpty()) {
        m_tags->setFile({}, tr("No DICOM file: the volume is not a DICOM series"));
        return;
    }
    const double z = m_controller->volume()->worldToIndex(m_area->crosshair()).z;
    const qsizetype k = std::isfinite(z) ? qsizetype(std::clamp<double>(std::round(z), 0, double(m_slicePaths.size() - 1))) : 0;
    m_tags->setFile(m_slicePaths[k]);
}

void MainWindow::onCrosshairChanged() {
    showCrosshairMarker();
    showSliceTags();
    if (!m_roiFollowsCrosshair || !m_roiFollowsCrosshair->isChecked() || !m_area->sliceLayout() ||
        m_scene.mode != RenderMode::Hybrid || !m_controller->hasVolume())
        return;
    const auto at = ViewRays(sceneCamera(m_scene, *m_controller->volume()), m_scene.viewportWidth,
                             m_scene.viewportHeight)
                        .project(m_area->crosshair());
    if (!at)
        return;
    PixelRect roi = m_scene.roi.value_or(defaultRoi({m_scene.viewportWidth, m_scene.viewportHeight}));
    roi.x = int(std::lround((*at)[0] - 0.5 * roi.width));
    roi.y = int(std::lround((*at)[1] - 0.5 * roi.height));
    setRoi(roi);
}

// The scene's cuts where they show: the status line, the slice views'
// crop outlines and the 3-D view's handles.
void MainWindow::showCuts() {
    m_cutLabel->setText(m_cuts->croppedSizeText());
    m_area->setCropBox(m_scene.cuts.crop);
    m_view->setCutHandles(m_cuts->handlesShown() ? std::optional(m_scene.cuts) : std::nullopt, m_cuts->volumeBounds());
}

namespace {

// One TF edit: redo shows `after`, undo `before`. Edits within a moment of
// each other that keep the TF's shape (a point dragged, a window's spin box
// held) are one step; a preset or a point added or removed is its own.
class TransferFunctionEdit : public QUndoCommand {
  public:
    static constexpr int Id = 1;
    static constexpr qint64 MergeMs = 600;
    TransferFunctionEdit(TransferFunction before, TransferFunction after, std::function<void(const TransferFunction&)> apply)
        : m_before(std::move(before)), m_after(std::move(after)), m_apply(std::move(apply)) {
        setText(QCoreApplication::translate("MainWindow", "transfer function edit"));
        m_clock.start();
    }
    int id() const override { return Id; }
    void redo() override { m_apply(m_after); }
    void undo() override { m_apply(m_before); }
    bool mergeWith(const QUndoCommand* other) override {
        if (other->id() != Id || m_clock.elapsed() > MergeMs)
            return false;
        const TransferFunction& next = static_cast<const TransferFunctionEdit*>(other)->m_after;
        if (!sameShape(m_after, next))
            return false;
        m_after = next;
        m_clock.restart();
        return true;
    }

  private:
    static bool sameShape(const TransferFunction& a, const TransferFunction& b) {
        return a.windowLevel().has_value() == b.windowLevel().has_value() &&
               a.opacityPoints().size() == b.opacityPoints().size() && a.colorPoints().size() == b.colorPoints().size();
    }
    TransferFunction m_before, m_after;
    std::function<void(const TransferFunction&)> m_apply;
    QElapsedTimer m_clock;
};

} // namespace

void MainWindow::buildEditMenu() {
    m_tfHistory = new QUndoStack(this);
    QMenu* edit = named(menuBar()->addMenu(tr("&Edit")), "editMenu");
    QAction* undo = m_tfHistory->createUndoAction(this, tr("&Undo"));
    undo->setObjectName("undoAction");
    undo->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_Z));
    QAction* redo = m_tfHistory->createRedoAction(this, tr("&Redo"));
    redo->setObjectName("redoAction");
    redo->setShortcuts({QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_Z), QKeySequence(Qt::CTRL | Qt::Key_Y)});
    edit->addAction(undo);
    edit->addAction(redo);
}

void MainWindow::changeTransferFunction(const TransferFunction& tf) {
    if (tf == m_scene.tf)
        return;
    m_tfHistory->push(new TransferFunctionEdit(m_scene.tf, tf, [this](const TransferFunction& t) { applyTransferFunction(t); }));
}

// The scene's TF, shown in the TF dock and, for a grey ramp, in the W/L dock.
void MainWindow::applyTransferFunction(const TransferFunction& tf) {
    updateScene([&tf](Scene& s) { s.tf = tf; });
    m_transferFunction->setTransferFunction(tf);
    if (const auto w = tf.windowLevel()) {
        m_windowLevel->setWindow(*w);
        m_area->setWindow(*w);
    }
}

// Whose study this is, in the views' corners and the title; the mode in the
// 3-D view's lower right.
CornerText MainWindow::cornerText(bool evenWhenHidden) const {
    const bool shown = m_controller->hasVolume() && (evenWhenHidden || m_annotationsAction->isChecked());
    const bool anonymise = m_anonymiseAction->isChecked();
    CornerText text;
    if (shown) {
        text.topLeft = patientLines(m_study, anonymise);
        text.topRight = studyLines(m_study, anonymise);
        text.bottomRight = {renderModeName(m_scene.mode) + " · " + QString::fromLatin1(blendName(m_scene.blend))};
    }
    return text;
}

void MainWindow::showAnnotations() {
    const bool open = m_controller->hasVolume();
    const bool shown = open && m_annotationsAction->isChecked(), anonymise = m_anonymiseAction->isChecked();
    m_view->setAnnotations(cornerText());
    m_area->setAnnotations(shown, m_study.sliceThicknessMm);
    setWindowTitle(open ? windowTitleFor(m_study, anonymise) : tr("Fovea"));
}

void MainWindow::showCrosshairMarker() {
    if (!m_area->sliceLayout() || !m_controller->hasVolume() || !m_scene.camera) {
        m_view->setCrosshairMarker(std::nullopt);
        return;
    }
    const auto at = ViewRays(*m_scene.camera, m_scene.viewportWidth, m_scene.viewportHeight).project(m_area->crosshair());
    m_view->setCrosshairMarker(at ? std::optional<QPointF>(QPointF((*at)[0], (*at)[1])) : std::nullopt);
}

void MainWindow::connectDocks() {
    // The window is the slices'; the 3-D view follows it only while its TF
    // is a window's grey ramp: a colour map is the TF dock's and no W/L
    // preset overwrites it.
    connect(m_windowLevel, &WindowLevelDock::windowChanged, this, [this](WindowLevel w) {
        m_area->setWindow(w);
        if (!m_scene.tf.windowLevel())
            return;
        changeTransferFunction(TransferFunction::fromWindowLevel(w));
    });
    connect(m_transferFunction, &TransferFunctionDock::transferFunctionChanged, this,
            [this](const TransferFunction& tf) { changeTransferFunction(tf); });
    connect(m_transferFunction, &TransferFunctionDock::presetChosen, m_lens, &LensDock::offerStartingTransferFunction);
    connect(m_transferFunction, &TransferFunctionDock::message, this,
            [this](const QString& text) { statusBar()->showMessage(text, 15000); });
    // A preset that says how it is lit sets the Rendering dock's shading (the user's setting from then on).
    connect(m_transferFunction, &TransferFunctionDock::presetShadingChosen, this, [this](bool shaded) {
        Shading shading = m_scene.shading;
        shading.enabled = shaded;
        saveShading(shading);
        updateScene([&shading](Scene& s) { s.shading = shading; });
        m_rendering->setScene(m_scene);
    });
    connect(m_transferFunction, &TransferFunctionDock::presetBlendChosen, this, [this](Blend b) {
        m_rendering->setBlend(b);
        updateScene([b](Scene& s) { s.blend = b; });
    });
    connect(m_studies, &StudyBrowserDock::openSeriesRequested, this,
            [this](const QString& folder, const QString& uid) { openVolume(folder, uid); });
    connect(m_rendering, &RenderingDock::modeChanged, this, [this](RenderMode mode) {
        updateScene([mode](Scene& s) { s.mode = mode; });
        showRoi();
        m_performance->clear();
    });
    connect(m_rendering, &RenderingDock::classificationChanged, this,
            [this](Classification c) { updateScene([c](Scene& s) { s.classification = c; }); });
    connect(m_rendering, &RenderingDock::blendChanged, this,
            [this](Blend b) { updateScene([b](Scene& s) { s.blend = b; }); });
    connect(m_rendering, &RenderingDock::rayJitterChanged, this,
            [this](bool on) { updateScene([on](Scene& s) { s.rayJitter = on; }); });
    connect(m_rendering, &RenderingDock::sampleDistanceChanged, this,
            [this](std::optional<double> mm) { updateScene([mm](Scene& s) { s.sampleDistance = mm; }); });
    connect(m_rendering, &RenderingDock::vramBudgetChanged, this,
            [this](std::optional<double> mib) { updateScene([mib](Scene& s) { s.vramBudgetMiB = mib; }); });
    connect(m_rendering, &RenderingDock::keepFullResolutionChanged, m_controller,
            &RenderController::setKeepFullResolution);
    // Refinement is a setting of the workstation, not of a scene (on unless turned off).
    const bool refine = QSettings().value("render/progressiveRefinement", true).toBool();
    m_rendering->setProgressiveRefinement(refine);
    m_controller->setProgressiveRefinement(refine);
    connect(m_rendering, &RenderingDock::progressiveRefinementChanged, this, [this](bool on) {
        QSettings().setValue("render/progressiveRefinement", on);
        m_controller->setProgressiveRefinement(on);
    });
    // The dock's shading is the user's: kept across sessions, replaced by a scene file's own.
    connect(m_rendering, &RenderingDock::shadingChanged, this, [this](const Shading& shading) {
        saveShading(shading);
        updateScene([&shading](Scene& s) { s.shading = shading; });
    });
    connect(m_rendering, &RenderingDock::overlayChanged, this, [this](bool show) {
        if (show)
            m_view->setFullResolutionMask(m_controller->cache().heldMask());
        m_view->setOverlayVisible(show);
    });
}

void MainWindow::connectInspectionTools() {
    connect(m_lens, &LensDock::lensChanged, this,
            [this](std::optional<TransferFunction> tf) {
                updateScene([&tf, this](Scene& s) {
                    s.lensTf = tf;
                    s.lensShading = m_lens->lensShading();
                    s.lensBlend = tf ? m_lens->lensBlend() : std::nullopt;
                });
            });
    connect(m_cuts, &CutDock::cutsChanged, this, [this](const Cuts& cuts) {
        updateScene([&cuts](Scene& s) { s.cuts = cuts; });
        showCuts();
    });
    connect(m_cuts, &CutDock::handlesShownChanged, this, &MainWindow::showCuts);
    connect(m_tags, &QDockWidget::visibilityChanged, this, [this](bool shown) {
        if (shown)
            showSliceTags();
    });
    connect(m_view, &VolumeView::cutsDragged, m_cuts, &CutDock::setActiveCuts);
    connect(m_cuts, &CutDock::addPlaneRequested, this, &MainWindow::addClipPlaneFacingTheCamera);
    connect(m_area, &ViewArea::cropBoxDragged, m_cuts, &CutDock::setCropBox);
    connect(m_area, &ViewArea::clipHereRequested, this, [this](const CutPlane& plane) {
        m_cuts->addClipPlane(plane);
        m_cuts->raise();
    });
    connect(m_oversampling, &OversamplingDock::oversamplingChanged, this, [this](int rpp, int step) {
        updateScene([rpp, step](Scene& s) {
            s.raysPerPixel = rpp;
            s.stepFactor = step;
        });
    });
    m_gazeRoi = new GazeRoiDriver(m_view, this);
    m_gazeRoi->setObjectName("gazeRoiDriver");
    connect(m_eyeTracker, &EyeTrackerDock::gazePoint, m_gazeRoi, &GazeRoiDriver::onGaze);
    connect(m_eyeTracker, &EyeTrackerDock::governorChanged, m_gazeRoi, &GazeRoiDriver::setGovernor);
    connect(m_gazeRoi, &GazeRoiDriver::roiRequested, this, [this](PixelRect roi) {
        if (m_scene.mode == RenderMode::Hybrid)
            setRoi(roi);
    });
}

void MainWindow::setRoi(std::optional<PixelRect> roi) {
    updateScene([roi](Scene& s) { s.roi = roi; });
    m_gazeRoi->setRoi(roi);
    showRoi();
}

void MainWindow::showRoi() { m_view->setRoi(m_scene.mode == RenderMode::Hybrid ? m_scene.roi : std::nullopt); }

void MainWindow::openVolume(const QString& spec, const QString& seriesUid) {
    keepFallback();
    m_scene.volume = spec;
    m_scene.series = seriesUid;
    m_scene.camera.reset();
    m_scene.roi.reset();
    m_wantDefaultRoi = true;
    m_volumeLabel->setText(tr("Opening %1…").arg(spec));
    m_view->setMessage(tr("Opening %1…").arg(spec));
    startLoad(spec, seriesUid);
}

void MainWindow::onVolumeLoaded(const LoadedVolume& loaded, const QString& path) {
    m_slicePaths = loaded.slicePaths; // before the slice views place the crosshair
    m_fallback.reset();
    m_loadedOnce = true;
    m_scene.volume = path;
    m_scene.series = loaded.seriesUid; // a saved scene opens this series again, no chooser
    m_controller->setVolume(loaded.volume);
    m_picker->setVolume(loaded.volume);
    m_area->setVolume(loaded.volume);
    m_area->setWindow(m_windowLevel->window());
    computeHistogram(loaded.volume);
    m_recent->add(path);
    const Volume& v = *loaded.volume;
    const Dims d = v.dims();
    m_volumeLabel->setText(tr("%1 — %2×%3×%4 voxels, %5×%6×%7 mm")
                               .arg(path)
                               .arg(d.x).arg(d.y).arg(d.z)
                               .arg(v.spacing.x, 0, 'g', 4).arg(v.spacing.y, 0, 'g', 4).arg(v.spacing.z, 0, 'g', 4));
    if (loaded.cache == CacheUse::Reused)
        statusBar()->showMessage(tr("Opened from the volume cache, without decoding again"), 15000);
    for (const QString& w : loaded.warnings)
        statusBar()->showMessage(w, 15000);
    double bounds[6];
    v.bounds(bounds);
    m_cuts->setVolumeBounds({{bounds[0], bounds[2], bounds[4]}, {bounds[1], bounds[3], bounds[5]}});
    showCuts();
    const SampleDistanceRange range = sampleDistanceRange(v);
    m_rendering->setSampleDistanceRange(range.lo, range.hi);
    fitSceneToVolume(v);
    m_study = loaded.study;
    showSliceTags();
    showAnnotations();
    m_rendering->setVoxelDiagonal(v.voxelDiagonal());
    m_rendering->clearContextInfo();
    m_performance->clear();
    const QSize size = m_view->pixelSize();
    m_scene.viewportWidth = size.width();
    m_scene.viewportHeight = size.height();
    if (!m_scene.camera)
        m_scene.camera = m_controller->defaultCamera(m_scene);
    // A study the user opens starts on its modality's volume-rendering
    // preset (a scene keeps its own TF; phantoms keep the paper's ramp).
    if (m_wantDefaultRoi)
        if (const auto preset = m_transferFunction->defaultFor(loaded.modality)) {
            m_scene.tf = *preset;
            if (const auto shaded = m_transferFunction->defaultShadingFor(loaded.modality)) {
                m_scene.shading.enabled = *shaded; // a diagnostic first picture: lit
                m_rendering->setScene(m_scene);
            }
            m_transferFunction->setTransferFunction(*preset);
            m_lens->offerStartingTransferFunction(*preset);
        }
    if (m_wantDefaultRoi && m_scene.mode == RenderMode::Hybrid && !m_scene.roi)
        m_scene.roi = defaultRoi(size);
    m_wantDefaultRoi = false;
    m_gazeRoi->setRoi(m_scene.roi);
    m_oversampling->clearMeasurements();
    showRoi();
    emit volumeLoaded();
    requestFrame();
}

void MainWindow::computeHistogram(std::shared_ptr<const Volume> volume) {
    if (m_histogramCancel)
        m_histogramCancel->store(true);
    m_histogram->waitForFinished();
    m_histogramCancel = std::make_shared<std::atomic<bool>>(false);
    m_transferFunction->setHistogram({});
    m_histogram->setFuture(QtConcurrent::run([volume, cancel = m_histogramCancel] {
        try {
            return volumeHistogram(*volume, 256, cancel.get());
        } catch (const std::exception&) { // a histogram is a help, not a need: none on failure
            return VolumeHistogram{};
        }
    }));
}

void MainWindow::onLoadFailed(const QString& message) {
    m_volumeLabel->setText(tr("Could not open %1").arg(m_scene.volume));
    // With a volume on screen, it stays there, with its scene: the error goes
    // to the status bar. Without one, the view itself says what went wrong.
    if (restoreFallback())
        showError(message);
    else
        m_view->setMessage(message);
    emit loadFailed(message);
}

// The checks a scene can only pass against its volume; a value the volume
// does not allow is said in plain words and replaced by the default.
void MainWindow::fitSceneToVolume(const Volume& volume) {
    try {
        checkSceneForVolume(m_scene, volume);
    } catch (const SceneError& e) {
        showError(tr("%1; using the voxel diagonal instead").arg(QString::fromUtf8(e.what())));
        m_scene.sampleDistance.reset();
        m_rendering->setScene(m_scene);
    }
}

void MainWindow::startLoad(const QString& spec, const QString& seriesUid) {
    applyMemoryBudget(m_scene.memoryBudgetMiB); // where this load's voxels go: the scene's, the setting's
    m_startingLoad = true;
    m_flow->open(spec, seriesUid);
    m_startingLoad = false;
}

void MainWindow::keepFallback() {
    if (m_controller->hasVolume() && !m_fallback)
        m_fallback = m_scene;
}

bool MainWindow::restoreFallback() {
    if (!m_fallback)
        return false;
    m_scene = *m_fallback;
    m_fallback.reset();
    showSceneInDocks();
    requestFrame();
    return true;
}

// The docks, the gaze driver and the ROI outline show m_scene; a new scene
// or volume starts a new TF history.
void MainWindow::showSceneInDocks() {
    m_tfHistory->clear();
    if (const auto w = m_scene.tf.windowLevel())
        m_windowLevel->setWindow(*w);
    m_area->setWindow(m_windowLevel->window());
    m_transferFunction->setTransferFunction(m_scene.tf);
    m_rendering->setScene(m_scene);
    m_lens->setLens(m_scene.hasLens() ? std::optional(m_scene.lensTfOrPrimary()) : std::nullopt);
    m_lens->setLensShading(m_scene.lensShading);
    m_lens->setLensBlend(m_scene.lensBlend);
    m_oversampling->setOversampling(m_scene.raysPerPixel, m_scene.stepFactor);
    m_cuts->setCuts(m_scene.cuts);
    showCuts();
    m_gazeRoi->setRoi(m_scene.roi);
    showRoi();
}

// A clip plane through the crosshair, its normal along the view: it cuts
// away what lies in front of the crosshair.
void MainWindow::addClipPlaneFacingTheCamera() {
    if (!m_controller->hasVolume() || !m_scene.camera)
        return;
    const Vec3 forward = normalized(m_scene.camera->focalPoint - m_scene.camera->position);
    m_cuts->addClipPlane({m_area->crosshair(), forward});
}

void MainWindow::showError(const QString& message) {
    m_lastError = message;
    statusBar()->showMessage(message, 15000);
}

void MainWindow::setSceneJson(const QJsonObject& json) { setScene(Scene::fromJson(json)); }

void MainWindow::setScene(Scene next) {
    // A scene without a series keeps the series shown of the same volume.
    if (next.series.isEmpty() && next.volume == m_scene.volume)
        next.series = m_scene.series;
    const bool newVolume = next.volume != m_scene.volume || next.series != m_scene.series || !m_controller->hasVolume();
    if (newVolume)
        keepFallback();
    next.viewportWidth = m_view->pixelSize().width();
    next.viewportHeight = m_view->pixelSize().height();
    m_scene = next;
    showSceneInDocks();
    if (newVolume) {
        m_wantDefaultRoi = false;
        startLoad(m_scene.volume, m_scene.series);
    } else {
        fitSceneToVolume(*m_controller->volume());
        requestFrame();
    }
}

bool MainWindow::saveScene(const QString& path) {
    try {
        m_scene.save(path);
        statusBar()->showMessage(tr("Saved the scene to %1").arg(path), 5000);
        return true;
    } catch (const SceneError& e) {
        statusBar()->showMessage(QString::fromUtf8(e.what()), 15000);
        return false;
    }
}

bool MainWindow::loadScene(const QString& path) {
    try {
        setScene(Scene::load(path));
        return true;
    } catch (const SceneError& e) {
        showError(QString::fromUtf8(e.what()));
        return false;
    }
}

void MainWindow::saveSceneDialog() {
    const QString path = QFileDialog::getSaveFileName(this, tr("Save Scene"), "scene.json", tr("Scenes (*.json)"));
    if (!path.isEmpty() && !saveScene(path))
        QMessageBox::warning(this, tr("Save Scene"), statusBar()->currentMessage()); // what saveScene said
}

void MainWindow::loadSceneDialog() {
    const QString path = QFileDialog::getOpenFileName(this, tr("Load Scene"), QString(), tr("Scenes (*.json)"));
    if (!path.isEmpty() && !loadScene(path))
        QMessageBox::warning(this, tr("Load Scene"), statusBar()->currentMessage());
}

// A move that would take the camera outside what a scene file may hold
// (zoomed out past 10 km, into its own focal point) is not made: the saved
// scene must load again.
void MainWindow::moveCamera(const std::function<void(Camera&)>& move) {
    if (!m_scene.camera)
        return;
    Camera moved = *m_scene.camera;
    move(moved);
    if (!cameraWithinSceneLimits(moved))
        return;
    updateScene([&moved](Scene& s) { s.camera = moved; });
}

void MainWindow::updateScene(const std::function<void(Scene&)>& change) {
    change(m_scene);
    requestFrame();
}

void MainWindow::requestFrame() {
    m_view->setOrientation(m_scene.camera);
    m_transferFunction->setLook(m_study.modality, m_scene.blend, m_scene.shading.enabled);
    if (m_annotationsAction)
        showAnnotations();
    showCrosshairMarker();
    m_controller->requestFrame(m_scene);
}

void MainWindow::onFrameReady(const QImage& frame, const FrameTimes& times) {
    m_view->setFrame(frame);
    if (m_view->overlayVisible()) // the mask costs a pass over the view
        m_view->setFullResolutionMask(m_controller->cache().heldMask());
    if (times.refinement)
        return; // a tile of spare time: no frame rate, cost or gaze measurement
    m_performance->addFrame(times.contextMs, times.roiMs, times.roiFraction);
    m_performance->setBlend(m_scene.blend, m_scene.hasLens() ? std::optional(m_scene.lensBlendOrPrimary()) : std::nullopt);
    if (std::isfinite(times.roiMs))
        m_oversampling->addMeasurement(m_scene.raysPerPixel, m_scene.stepFactor, times.roiMs, times.roiFraction);
    m_gazeRoi->onFrame(times);
    auto ms = [](double v) { return std::isfinite(v) ? QString::number(v, 'f', 1) + " ms" : QStringLiteral("—"); };
    m_frameLabel->setText(
        tr("%1 — context %2, ROI %3").arg(renderModeName(m_scene.mode), ms(times.contextMs), ms(times.roiMs)));
}

void MainWindow::openFileDialog() {
    const QString path = QFileDialog::getOpenFileName(
        this, tr("Open Volume"), QString(),
        tr("Volumes (*.dcm DICOMDIR *.nrrd *.nhdr *.mha *.mhd *.nii *.nii.gz);;All files (*)"));
    if (!path.isEmpty())
        openVolume(path);
}

void MainWindow::dragEnterEvent(QDragEnterEvent* event) {
    if (!droppedPath(event->mimeData()).isEmpty())
        event->acceptProposedAction();
}

void MainWindow::dropEvent(QDropEvent* event) {
    const QString path = droppedPath(event->mimeData());
    if (path.isEmpty())
        return;
    event->acceptProposedAction();
    openVolume(path);
}

void MainWindow::closeEvent(QCloseEvent* event) {
    QSettings settings;
    settings.setValue("mainWindow/geometry", saveGeometry());
    settings.setValue("mainWindow/state", saveState());
    QMainWindow::closeEvent(event);
}

} // namespace fovea
