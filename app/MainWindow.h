#pragma once

#include "Scene.h"
#include "VolumeLoader.h"

#include <QFutureWatcher>
#include <QJsonObject>
#include <QMainWindow>

class QLabel;

namespace fovea {

class RenderController;
class VolumeView;
class WindowLevelDock;

// The workstation window: the volume view in the centre, dock panels around
// it, the scene model behind both.
class MainWindow : public QMainWindow {
    Q_OBJECT
  public:
    explicit MainWindow(QWidget* parent = nullptr);
    ~MainWindow() override;

    // Loads in the background; volumeLoaded or loadFailed follow.
    void openVolume(const QString& spec);
    VolumeView* view() const { return m_view; }
    const Scene& scene() const { return m_scene; }
    // The scene model as scene-file JSON, for tests and automation.
    QJsonObject sceneJson() const { return m_scene.toJson(); }
    void setSceneJson(const QJsonObject& json);

  signals:
    void volumeLoaded();
    void loadFailed(const QString& message);
    void frameShown();

  protected:
    void closeEvent(QCloseEvent* event) override;

  private:
    struct LoadResult {
        LoadedVolume loaded;
        QString error;
    };
    void buildMenus();
    void onVolumeLoaded();
    void onFrameReady(const QImage& frame, double ms, qint64 samples);
    void updateScene(const std::function<void(Scene&)>& change);
    void openFileDialog();
    void exportScreenshot();

    Scene m_scene;
    VolumeView* m_view;
    WindowLevelDock* m_windowLevel;
    RenderController* m_controller;
    QLabel* m_volumeLabel;
    QLabel* m_frameLabel;
    QFutureWatcher<LoadResult> m_loader;
};

} // namespace fovea
