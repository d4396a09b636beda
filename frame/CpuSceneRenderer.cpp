#include "CpuSceneRenderer.h"

#include "PatientOrientation.h"

#include <algorithm>

namespace fovea {

CpuSceneRenderer::CpuSceneRenderer(std::shared_ptr<const Volume> volume)
    : m_tables(std::move(volume)) {}

Camera defaultCamera(const Scene& scene, const Volume& volume) {
    double bounds[6];
    volume.bounds(bounds);
    return standardView(StandardView::Anterior, bounds, double(scene.viewportWidth) / double(scene.viewportHeight));
}

Camera sceneCamera(const Scene& scene, const Volume& volume) {
    return scene.camera ? *scene.camera : defaultCamera(scene, volume);
}

Camera CpuSceneRenderer::cameraFor(const Scene& scene) const { return sceneCamera(scene, volume()); }

RayCastSettings sceneSettings(const Scene& scene, const Volume& volume) {
    RayCastSettings s;
    // A scene is checked against its volume where it comes in (the CLI refuses,
    // the workstation resets); the clamp keeps a renderer safe regardless.
    const SampleDistanceRange range = sampleDistanceRange(volume);
    s.sampleDistance = std::clamp(scene.sampleDistance.value_or(volume.voxelDiagonal()), range.lo, range.hi);
    s.opacityUnitDistance = scene.opacityUnitDistance;
    s.raysPerPixel = scene.raysPerPixel;
    s.stepFactor = scene.stepFactor;
    s.rayJitter = scene.rayJitter;
    s.background = scene.background;
    s.shading = scene.shading;
    s.classification = scene.classification;
    s.blend = scene.blend;
    s.cuts = scene.cuts;
    return s;
}

const PreparedTransferFunction& CpuSceneRenderer::prepare(const TransferFunction& tf) { return m_tables.prepare(tf); }

CpuSceneRenderer::Frame CpuSceneRenderer::render(const Scene& scene, const std::atomic<bool>* cancel) {
    Frame frame;
    frame.image = QImage(scene.viewportWidth, scene.viewportHeight, QImage::Format_RGBA8888);
    frame.image.fill(Qt::black);
    const PreparedTransferFunction& tf = prepare(scene.tf);
    CpuRayCaster caster(volume(), m_tables.blocks());
    frame.stats = caster.render(cameraFor(scene), scene.viewportWidth, scene.viewportHeight,
                                {0, 0, scene.viewportWidth, scene.viewportHeight}, tf,
                                sceneSettings(scene, volume()), frame.image.bits(), frame.image.bytesPerLine(),
                                cancel);
    return frame;
}

} // namespace fovea
