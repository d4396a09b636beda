#pragma once

#include "CpuRayCaster.h"
#include "Scene.h"
#include "TransferFunctionCache.h"
#include "Volume.h"

#include <QImage>

#include <atomic>
#include <memory>
#include <optional>

namespace fovea {

// The scene's camera when it has one, else the anterior standard view (the
// patient seen from the front, head up) fitted to the volume's bounds for
// the scene's viewport (DESIGN.md, "Coordinates").
Camera sceneCamera(const Scene& scene, const Volume& volume);
Camera defaultCamera(const Scene& scene, const Volume& volume);
// The ray-casting settings a scene asks for (sample distance defaults to the
// voxel diagonal).
RayCastSettings sceneSettings(const Scene& scene, const Volume& volume);

// Renders a Scene's whole view on the CPU at full resolution. Keeps what
// does not change between frames: the min/max blocks per volume and the
// classification of the last transfer function.
class CpuSceneRenderer {
  public:
    explicit CpuSceneRenderer(std::shared_ptr<const Volume> volume);

    const Volume& volume() const { return m_tables.volume(); }
    // The scene's camera, or VTK's default camera reset on the volume.
    Camera cameraFor(const Scene& scene) const;
    // Builds the min/max blocks once, and the table and empty-space map when
    // the TF changed.
    const PreparedTransferFunction& prepare(const TransferFunction& tf);

    struct Frame {
        QImage image; // RGBA8888, viewport-sized, row 0 at the top
        RayCastStats stats;
    };
    Frame render(const Scene& scene, const std::atomic<bool>* cancel = nullptr);

  private:
    TransferFunctionCache m_tables;
};

} // namespace fovea
