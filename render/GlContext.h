#pragma once

#include <QString>

#include <cstdint>
#include <memory>
#include <stdexcept>

class QOpenGLContext;
class QOffscreenSurface;

namespace fovea {

// A GL failure the user can act on: no context, a shader that does not
// compile (with its log), an incomplete framebuffer.
class GlError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

// The driver could not allocate a texture (GL_OUT_OF_MEMORY, or an injected
// failure in tests): the caller retries with a smaller context volume.
class GlOutOfMemory : public GlError {
  public:
    using GlError::GlError;
};

// What the current context can hold.
struct GlLimits {
    int maxTexture3D = 0;
    // Video memory the driver says is free (GL_NVX_gpu_memory_info,
    // GL_ATI_meminfo); 0 when it does not say.
    int64_t driverFreeBytes = 0;
    QString renderer;
};
GlLimits queryGlLimits(); // needs a current context

// A 3.3 core context on an offscreen surface, current on construction, for
// tests, benchmarks and `fovea render` (needs a QGuiApplication with a
// platform that has GL: xcb under Xvfb here). Throws GlError when none can
// be made.
class OffscreenGl {
  public:
    OffscreenGl();
    ~OffscreenGl();
    OffscreenGl(const OffscreenGl&) = delete;
    OffscreenGl& operator=(const OffscreenGl&) = delete;

    QOpenGLContext* context() const { return m_context.get(); }
    void makeCurrent();

  private:
    std::unique_ptr<QOffscreenSurface> m_surface;
    std::unique_ptr<QOpenGLContext> m_context;
};

} // namespace fovea
