#pragma once

#include "Scene.h"
#include "Volume.h"

#include <QImage>
#include <atomic>
#include <functional>
#include <memory>
#include <vector>

namespace fovea {

// The 3-D view rendered offline for export (DESIGN.md, "Export"): the CPU
// pass over the full-resolution volume for every pixel, never the
// downsampled context, at `scale` times the scene's viewport (the same
// camera, so the same picture with more pixels) and `raysPerPixel` rays,
// the lens inside the scaled ROI when the scene has one. Rows are cast in
// strips so that `progress` (0..1) moves and `cancel` stops it between
// strips; a cancelled render returns a null image.
struct ExportRender {
    int scale = 1;        // 1 to 8
    int raysPerPixel = 1; // 1, 4, 16 or 64
};
QImage renderForExport(const Scene& scene, std::shared_ptr<const Volume> volume, ExportRender how,
                       const std::function<void(double)>& progress = {},
                       const std::atomic<bool>* cancel = nullptr);

// A movie's frames (Keyframes.h's scenes, all of one viewport), each as
// renderForExport renders it; `progress` gets the frame being rendered and
// the whole movie's fraction done. Cancelled: none.
std::vector<QImage> renderMovieFrames(const std::vector<Scene>& scenes,
                                      std::shared_ptr<const Volume> volume, ExportRender how,
                                      const std::function<void(int frame, double done)>& progress = {},
                                      const std::atomic<bool>* cancel = nullptr);

} // namespace fovea
