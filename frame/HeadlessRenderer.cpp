#include "HeadlessRenderer.h"

#include "CpuSceneRenderer.h"

#include <QElapsedTimer>
#include <QtConcurrent/QtConcurrentRun>

#include <exception>

namespace fovea {
namespace {

double msSince(const QElapsedTimer& t) { return double(t.nsecsElapsed()) / 1e6; }
constexpr uint64_t OneSecondNs = 1'000'000'000;

} // namespace

HeadlessRenderer::HeadlessRenderer(std::shared_ptr<const Volume> volume, const GlLimits& limits,
                                   std::optional<double> vramBudgetOverrideMiB)
    : m_volume(std::move(volume)), m_limits(limits), m_planner(m_volume, limits), m_tables(m_volume) {
    m_options.vramBudgetOverrideMiB = vramBudgetOverrideMiB;
}

void HeadlessRenderer::prepare(const Scene& scene) {
    if (m_preparedFor == scene)
        return;
    m_planner.forgetShown();
    const FramePlan plan = m_planner.plan(scene, m_options);
    if (plan.contextPass) {
        if (!m_pass || m_builtBudget != plan.contextBudgetBytes) {
            m_pass.emplace(m_volume);
            m_pass->build(plan.contextBudgetBytes, m_limits.maxTexture3D);
            m_builtBudget = plan.contextBudgetBytes;
        }
        m_pass->setTransferFunction(scene.tf);
        // The driver compiles the shader for the GPU at its first draw: that
        // is preparation, not frame time.
        m_pass->render(sceneCamera(scene, *m_volume), scene.viewportWidth, scene.viewportHeight,
                       plan.contextSettings);
    }
    if (!plan.cpu.rects.empty())
        m_tables.prepare(plan.cpu.lens ? scene.lensTfOrPrimary() : scene.tf);
    m_preparedFor = scene;
}

QImage HeadlessRenderer::render(const Scene& scene, bool concurrent, HeadlessTimes* times) {
    prepare(scene);
    m_planner.forgetShown();
    const FramePlan plan = m_planner.plan(scene, m_options);
    HeadlessTimes t;
    QElapsedTimer wall;
    wall.start();
    const Camera camera = sceneCamera(scene, *m_volume);
    const int w = scene.viewportWidth, h = scene.viewportHeight;

    double contextStart = 0, contextEnd = 0;
    auto contextPass = [&] {
        contextStart = msSince(wall);
        m_pass->issue(camera, w, h, plan.contextSettings);
        while (!m_pass->finished(OneSecondNs)) {
        }
        contextEnd = msSince(wall);
        t.context = contextEnd - contextStart;
        m_planner.setContextImage(m_pass->readFrame());
    };

    std::vector<uint8_t> rgba;
    double cpuStart = 0, cpuEnd = 0;
    std::exception_ptr cpuError;
    auto cpuPass = [&] {
        cpuStart = msSince(wall);
        try {
            t.cpuStats = castCpuWork(m_tables, scene, plan.cpu, rgba.data());
        } catch (...) { // rethrown on the caller's thread
            cpuError = std::current_exception();
        }
        cpuEnd = msSince(wall);
    };

    const bool cpu = !plan.cpu.rects.empty();
    if (cpu)
        rgba.assign(size_t(w) * size_t(h) * 4, 0);
    QFuture<void> cpuJob;
    if (plan.contextPass && !concurrent)
        contextPass();
    if (cpu)
        cpuJob = QtConcurrent::run(cpuPass); // first: it needs nothing from the GPU
    if (plan.contextPass && concurrent)
        contextPass();
    if (cpu) {
        cpuJob.waitForFinished();
        if (cpuError)
            std::rethrow_exception(cpuError);
        t.roi = cpuEnd - cpuStart;
        m_planner.store(plan.cpu, rgba.data(), int64_t(w) * 4);
    }
    QElapsedTimer composeTimer;
    composeTimer.start();
    QImage frame = m_planner.compose();
    t.compose = msSince(composeTimer);
    t.total = msSince(wall);
    if (cpu && plan.contextPass)
        t.overlap = std::max(0.0, std::min(contextEnd, cpuEnd) - std::max(contextStart, cpuStart));
    if (times)
        *times = t;
    return frame;
}

} // namespace fovea
