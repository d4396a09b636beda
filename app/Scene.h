#pragma once

#include "Camera.h"
#include "CpuRayCaster.h"
#include "TransferFunction.h"

#include <QJsonObject>
#include <QString>
#include <QStringList>

#include <optional>
#include <stdexcept>

namespace fovea {

// A scene file that cannot be used; the message is one line for the user.
class SceneError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

enum class RenderMode { Hybrid, Cpu, Gpu };
QString renderModeName(RenderMode mode);
std::optional<RenderMode> renderModeFromName(const QString& name);

// The whole model of what is shown: DESIGN.md's scene file, key for key.
struct Scene {
    QString volume = QStringLiteral("phantom:cenovix");
    int viewportWidth = 720;
    int viewportHeight = 380;
    std::optional<Camera> camera; // none: vtkCamera default + ResetCamera
    TransferFunction tf = TransferFunction::fromWindowLevel({50, 350});
    std::optional<TransferFunction> lensTf;
    std::optional<PixelRect> roi;
    int raysPerPixel = 1;
    int stepFactor = 1;
    RenderMode mode = RenderMode::Hybrid;
    std::optional<double> sampleDistance; // none: the volume's voxel diagonal
    double opacityUnitDistance = 1.0;
    std::optional<double> vramBudgetMiB; // none: the driver's figure, else 1024
    Rgb background;

    QJsonObject toJson() const;
    // Throws SceneError for a malformed scene. Unknown keys are appended to
    // *unknownKeys and otherwise ignored.
    static Scene fromJson(const QJsonObject& json, QStringList* unknownKeys = nullptr);
    // Reads a scene file; a relative volume path becomes relative to the file.
    static Scene load(const QString& path, QStringList* unknownKeys = nullptr);
    void save(const QString& path) const;

    friend bool operator==(const Scene&, const Scene&) = default;
};

} // namespace fovea
