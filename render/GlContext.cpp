#include "GlContext.h"

#include <QGuiApplication>
#include <QOffscreenSurface>
#include <QOpenGLContext>
#include <QOpenGLFunctions>
#include <QSurfaceFormat>

namespace fovea {
namespace {

constexpr GLenum GpuMemoryCurrentAvailableNvx = 0x9049; // KiB
constexpr GLenum TextureFreeMemoryAti = 0x87FC;         // KiB, 4 values
constexpr GLenum Max3DTextureSize = 0x8073;

QSurfaceFormat coreFormat() {
    QSurfaceFormat format;
    format.setRenderableType(QSurfaceFormat::OpenGL);
    format.setVersion(3, 3);
    format.setProfile(QSurfaceFormat::CoreProfile);
    return format;
}

} // namespace

GlLimits queryGlLimits() {
    QOpenGLContext* context = QOpenGLContext::currentContext();
    if (!context)
        throw GlError("no current OpenGL context");
    QOpenGLFunctions* gl = context->functions();
    GlLimits limits;
    gl->glGetIntegerv(Max3DTextureSize, &limits.maxTexture3D);
    limits.renderer = QString::fromLatin1(reinterpret_cast<const char*>(gl->glGetString(GL_RENDERER)));
    while (gl->glGetError() != GL_NO_ERROR) {
    }
    if (context->hasExtension("GL_NVX_gpu_memory_info")) {
        GLint kib = 0;
        gl->glGetIntegerv(GpuMemoryCurrentAvailableNvx, &kib);
        limits.driverFreeBytes = int64_t(kib) * 1024;
    } else if (context->hasExtension("GL_ATI_meminfo")) {
        GLint kib[4] = {};
        gl->glGetIntegerv(TextureFreeMemoryAti, kib);
        limits.driverFreeBytes = int64_t(kib[0]) * 1024;
    }
    if (gl->glGetError() != GL_NO_ERROR)
        limits.driverFreeBytes = 0;
    return limits;
}

OffscreenGl::OffscreenGl() {
    if (!qobject_cast<QGuiApplication*>(QCoreApplication::instance()))
        throw GlError("OpenGL needs a display: run under a desktop session or xvfb-run");
    m_surface = std::make_unique<QOffscreenSurface>();
    m_surface->setFormat(coreFormat());
    m_surface->create();
    m_context = std::make_unique<QOpenGLContext>();
    m_context->setFormat(coreFormat());
    if (!m_surface->isValid() || !m_context->create())
        throw GlError("cannot create an OpenGL 3.3 core context on this display");
    const QSurfaceFormat got = m_context->format();
    if (got.version() < qMakePair(3, 3))
        throw GlError(QStringLiteral("OpenGL 3.3 core is needed; the driver gives %1.%2")
                          .arg(got.majorVersion())
                          .arg(got.minorVersion())
                          .toStdString());
    makeCurrent();
}

OffscreenGl::~OffscreenGl() {
    if (m_context)
        m_context->doneCurrent();
}

void OffscreenGl::makeCurrent() {
    if (!m_context->makeCurrent(m_surface.get()))
        throw GlError("cannot make the OpenGL context current");
}

} // namespace fovea
