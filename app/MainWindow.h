#pragma once

#include "Annotations.h"
#include "ExportDialog.h"

#include "PatientOrientation.h"
#include "RenderController.h"
#include "VolumeHistogram.h"
#include "Scene.h"
#include "VolumeLoader.h"

#include <QFutureWatcher>
#include <QJsonObject>
#include <QMainWindow>

#include <atomic>
#include <functional>
#include <memory>
#include <vector>

class QDockWidget;
class QLabel;
class QMenu;

class QUndoStack;

namespace fovea {

class EyeTrackerDock;
class GazeRoiDriver;
class LensDock;
class CutDock;
class OpenVolumeFlow;
class OversamplingDock;
class PerformanceDock;
class RecentFiles;
class RenderingDock;
class StudyBrowserDock;
class DicomTagsDock;
class TransferFunctionDock;
class ViewArea;
class VolumePicker;
class VolumeView;
class WindowLevelDock;

// The workstation window: the volume view in the centre, dock panels around
// it, the scene model behind both.
class MainWindow : public QMainWindow {
    Q_OBJECT
  public:
    explicit MainWindow(QWidget* parent = nullptr);
    ~MainWindow() override;

    // Loads in the background (series chooser and progress as needed);
    // volumeLoaded or loadFailed follow. Camera and ROI start afresh.
    // A DICOM folder with `seriesUid` opens that series without asking.
    void openVolume(const QString& spec, const QString& seriesUid = {});
    VolumeView* view() const { return m_view; }
    // The centre: the 3-D view, or it and the slice views (View → 3D + Slices).
    ViewArea* viewArea() const { return m_area; }
    VolumePicker* picker() const { return m_picker; }
    RenderController* controller() const { return m_controller; }
    OpenVolumeFlow* openFlow() const { return m_flow; }
    const Scene& scene() const { return m_scene; }
    // The scene model as scene-file JSON, for tests and automation.
    QJsonObject sceneJson() const { return m_scene.toJson(); }
    void setSceneJson(const QJsonObject& json);
    // Shows a whole scene (loading its volume when it names another one).
    void setScene(Scene scene);
    // File → Load Scene and Save Scene without the dialogs; false (and the
    // reason in the status bar) when the file cannot be used.
    bool loadScene(const QString& path);
    bool saveScene(const QString& path);
    // File → Export without its dialog: renders (the 3-D view offline at
    // full quality, with a progress dialog `exportProgressDialog` and its
    // cancel) and writes. Returns why not in plain words ("the export was
    // cancelled"), empty on success; the status bar says either.
    QString exportView(const ExportRequest& request);
    // File → Add Movie Keyframe: the scene now (its camera resolved) is the
    // next keyframe of a movie; one of another viewport starts a new list.
    void addMovieKeyframe();
    const std::vector<Scene>& movieKeyframes() const { return m_movieKeyframes; }
    // Where the window opens: the saved geometry, else about 80 % of the
    // screen's available area, centred.
    void placeOnScreen();
    // View → Reset Layout: the docks in one tabbed column beside the view,
    // all shown, and the default size.
    void resetLayout();
    // The camera of a standard view of the volume (the toolbar's A P L R S I).
    void showStandardView(StandardView view);
    // A failure in plain words, in the status bar; what is shown stays.
    void showError(const QString& message);
    QString lastError() const { return m_lastError; }

  signals:
    void volumeLoaded();
    void loadFailed(const QString& message);
    void frameShown();
    // The last requested frame is complete: no pass is running or waiting.
    void renderIdle();

  protected:
    void closeEvent(QCloseEvent* event) override;
    void dragEnterEvent(QDragEnterEvent* event) override;
    void dropEvent(QDropEvent* event) override;

  private:
    QString m_lastError;
    // The scene shown before a load began; back in place if the load fails.
    std::optional<Scene> m_fallback;
    bool m_startingLoad = false;
    void keepFallback();
    bool restoreFallback();
    void startLoad(const QString& spec, const QString& seriesUid = {});
    void moveCamera(const std::function<void(Camera&)>& move);
    void fitSceneToVolume(const Volume& volume);
    void showSceneInDocks();
    void buildDocks();
    std::vector<QDockWidget*> docks() const;
    static void scrollable(QDockWidget* dock);
    void buildMenus();
    void buildCacheAction(QMenu* file);
    void buildViewActions(QMenu* viewMenu);
    void buildHelpMenu();
    void buildSliceActions(QMenu* viewMenu);
    void onCrosshairChanged();
    void showCrosshairMarker();
    void showCuts();
    void showAnnotations();
    // The tag dock lists the file of the crosshair's slice (while it shows).
    void showSliceTags();
    // A TF the user made (the dock, a preset, the W/L ramp), undoably.
    void changeTransferFunction(const TransferFunction& tf);
    void applyTransferFunction(const TransferFunction& tf);
    void buildEditMenu();
    void requestFrame();
    void computeHistogram(std::shared_ptr<const Volume> volume);
    void connectView();
    void connectDocks();
    void connectInspectionTools();
    void setRoi(std::optional<PixelRect> roi);
    void onVolumeLoaded(const LoadedVolume& loaded, const QString& path);
    void onLoadFailed(const QString& message);
    void onFrameReady(const QImage& frame, const FrameTimes& times);
    void updateScene(const std::function<void(Scene&)>& change);
    void showRoi();
    void addClipPlaneFacingTheCamera();
    void openFileDialog();
    void exportScreenshot();
    void exportDialog();
    // C-STORE of an exported file to a configured node, behind a progress
    // dialog with Cancel; why not, empty when stored.
    QString sendExport(const QStringList& files, const QString& nodeName);
    // The 3-D view's pixels for an export: a still or a movie's frames,
    // rendered behind `exportProgressDialog`; none when cancelled.
    std::vector<QImage> renderExportFrames(const ExportRequest& request);
    // The corner text the 3-D view shows now (empty where annotations are
    // off, unless `evenWhenHidden`: an export that burns it in).
    CornerText cornerText(bool evenWhenHidden = false) const;
    void saveSceneDialog();
    void loadSceneDialog();

    Scene m_scene;
    std::vector<Scene> m_movieKeyframes; // File → Add Movie Keyframe
    VolumeView* m_view;
    ViewArea* m_area;
    VolumePicker* m_picker;
    QAction* m_roiFollowsCrosshair = nullptr;
    QAction* m_annotationsAction = nullptr;
    QAction* m_anonymiseAction = nullptr;
    StudyLabel m_study; // whose volume is open
    QUndoStack* m_tfHistory = nullptr; // the user's TF edits, for Edit > Undo / Redo
    WindowLevelDock* m_windowLevel = nullptr;
    TransferFunctionDock* m_transferFunction = nullptr;
    RenderingDock* m_rendering = nullptr;
    PerformanceDock* m_performance = nullptr;
    LensDock* m_lens = nullptr;
    OversamplingDock* m_oversampling = nullptr;
    CutDock* m_cuts = nullptr;
    EyeTrackerDock* m_eyeTracker = nullptr;
    StudyBrowserDock* m_studies = nullptr;
    DicomTagsDock* m_tags = nullptr;
    QStringList m_slicePaths; // the open DICOM series' file per z index
    GazeRoiDriver* m_gazeRoi = nullptr;
    OffscreenGlRunner m_glRunner; // the context pass's GL context: outlives the controller
    RenderController* m_controller;
    OpenVolumeFlow* m_flow;
    RecentFiles* m_recent;
    QLabel* m_volumeLabel;
    QLabel* m_frameLabel;
    QLabel* m_cutLabel; // the crop box's kept size
    // The histogram of the volume shown, counted on a pool thread.
    QFutureWatcher<VolumeHistogram>* m_histogram;
    std::shared_ptr<std::atomic<bool>> m_histogramCancel;
    QByteArray m_defaultState; // the docks as buildDocks() lays them out
    bool m_geometryRestored = false;
    bool m_wantDefaultRoi = false;
    bool m_loadedOnce = false;
};

} // namespace fovea
