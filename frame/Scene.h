#pragma once

#include "Blend.h"
#include "Camera.h"
#include "CpuRayCaster.h"
#include "Preintegration.h"
#include "Shading.h"
#include "TransferFunction.h"
#include "Volume.h"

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

// The ranges every scene file is checked against (docs/DESIGN.md, "Scene
// file"); a value outside them is refused with one line naming it.
namespace SceneLimits {
inline constexpr int MaxViewport = 16384;                 // pixels per side
inline constexpr int MaxStepFactor = 8;                   // the Oversampling dock's range
inline constexpr double MaxCoordinateMm = 1e7;            // camera points, lengths: 10 km
inline constexpr double MinLengthMm = 1e-6;               // any length or scale, before the volume is known
inline constexpr double RelativeTolerance = 1e-9;         // position vs focal point, view-up vs view direction
inline constexpr double MinViewAngle = 1e-3, MaxViewAngle = 179; // degrees
// 0.01 MiB (10 KiB) up to 1 TiB: below that every volume's context is the
// 2-sample minimum; the test suites replay small cards with 0.05-0.25 MiB
// on the 64^3 phantom, which a 1 MiB floor would forbid.
inline constexpr double MinVramBudgetMiB = 0.01, MaxVramBudgetMiB = 1024.0 * 1024.0;
inline constexpr double MinMemoryBudgetMiB = 0.01, MaxMemoryBudgetMiB = 1024.0 * 1024.0 * 1024.0;
// The finest sample distance is this fraction of the finest voxel spacing:
// below it a ray would take billions of steps and integration gains nothing.
inline constexpr int SamplesPerFinestVoxel = 16;
inline constexpr double MaxSpecularPower = 128; // VTK's range
inline constexpr int MaxGradientOpacityPoints = 64; // raycast.frag's uniform array
inline constexpr qint64 MaxSceneBytes = 16 * 1024 * 1024;
// Qt's JSON DOM takes ~40 bytes a value, so a file of millions of tiny
// values would take hundreds of MiB before any key is checked. The largest
// valid scene (two TFs of 4096 opacity and 4096 colour points, two gradient
// opacity curves of 64) holds under 70,000 values.
inline constexpr qint64 MaxSceneJsonValues = 100000;
} // namespace SceneLimits

enum class RenderMode { Hybrid, Cpu, Gpu };
QString classificationName(Classification c);
std::optional<Classification> classificationFromName(const QString& name);

QString renderModeName(RenderMode mode);
std::optional<RenderMode> renderModeFromName(const QString& name);

// The whole model of what is shown: DESIGN.md's scene file, key for key.
struct Scene {
    QString volume = QStringLiteral("phantom:cenovix");
    // The DICOM series of `volume` to load (its SeriesInstanceUID, ":N" for a
    // part of a split series); empty: the one with the most slices.
    QString series;
    int viewportWidth = 720;
    int viewportHeight = 380;
    std::optional<Camera> camera; // none: vtkCamera default + ResetCamera
    TransferFunction tf = TransferFunction::fromWindowLevel({50, 350});
    Shading shading;
    std::optional<TransferFunction> lensTf;
    std::optional<Shading> lensShading; // none: the primary's
    Classification classification = Classification::Post; // both TFs, both passes (DESIGN.md: why post)
    Blend blend = Blend::Composite;  // both passes; the lens may have its own
    std::optional<Blend> lensBlend; // none: the primary's
    Cuts cuts;                      // the crop box and clip planes, both passes and the lens

    std::optional<PixelRect> roi;
    int raysPerPixel = 1;
    int stepFactor = 1;
    bool rayJitter = true; // "ray_jitter": each ray starts a hashed fraction of a step nearer (RayJitter.h)
    RenderMode mode = RenderMode::Hybrid;
    std::optional<double> sampleDistance; // none: the volume's voxel diagonal
    double opacityUnitDistance = 1.0;
    std::optional<double> vramBudgetMiB; // none: the driver's figure, else 1024
    // Voxels beyond it go to a scratch file (MemoryBudget.h); none: the
    // setting, else what leaves a quarter of the RAM free.
    std::optional<double> memoryBudgetMiB;
    Rgb background;

    QJsonObject toJson() const;
    // Throws SceneError for a malformed scene. Unknown keys are appended to
    // *unknownKeys and otherwise ignored.
    static Scene fromJson(const QJsonObject& json, QStringList* unknownKeys = nullptr);
    // Parses a scene file's bytes (`name` for messages) within MaxSceneBytes
    // and MaxSceneJsonValues, counted before the JSON DOM is built.
    static Scene fromBytes(const QByteArray& bytes, const QString& name, QStringList* unknownKeys = nullptr);
    // Reads a scene file; a relative volume path becomes relative to the file.
    static Scene load(const QString& path, QStringList* unknownKeys = nullptr);
    void save(const QString& path) const;

    // The shading the lens TF is cast with.
    const Shading& lensShadingOrPrimary() const { return lensShading ? *lensShading : shading; }
    // A lens is its own TF, its own blend mode, or both, inside the ROI.
    bool hasLens() const { return lensTf || lensBlend; }
    const TransferFunction& lensTfOrPrimary() const { return lensTf ? *lensTf : tf; }
    // The blend mode the lens TF is cast with.
    Blend lensBlendOrPrimary() const { return lensBlend.value_or(blend); }

    friend bool operator==(const Scene&, const Scene&) = default;
};

// A "shading" block as the scene file holds it; throws SceneError naming
// `key` for a value out of range. Keys it does not know go to *unknownKeys.
Shading shadingFromJson(const QJsonValue& json, const QString& key, QStringList* unknownKeys = nullptr);
// A "gradient_opacity" list ([[magnitude, factor], ...], checked as the
// scene table says); throws SceneError naming `key`.
std::vector<std::pair<double, double>> gradientOpacityFromJson(const QJsonValue& v, const QString& key);
QJsonObject shadingToJson(const Shading& shading);

// Whether a scene file could hold this camera (its "camera" rules).
bool cameraWithinSceneLimits(const Camera& camera);

// The sample distances a volume allows: a SamplesPerFinestVoxel-th of its
// finest spacing up to its box's diagonal.
struct SampleDistanceRange {
    double lo, hi;
};
SampleDistanceRange sampleDistanceRange(const Volume& volume);
// The checks that need the volume (sample distance); throws SceneError.
void checkSceneForVolume(const Scene& scene, const Volume& volume);

} // namespace fovea
