#pragma once

#include "Camera.h"
#include "CpuRayCaster.h"
#include "GlContext.h"
#include "Volume.h"

#include <QElapsedTimer>
#include <QImage>
#include <QString>

#include <atomic>
#include <deque>
#include <map>
#include <optional>
#include <cstdint>

class QOpenGLFunctions_3_3_Core;

namespace fovea {

// The GL half of the context pass: one volume as a 16-bit signed normalised
// 3-D texture (R16_SNORM: every int16 exact, except -32768, which reads as
// -32767), filtered trilinearly by the texture unit, the step-corrected
// classification table as a buffer texture, the octant distance map as a
// block texture, and a fragment shader that marches each pixel's ray exactly
// as the CPU pass does (resources/shaders/raycast.frag). Every call needs the
// context it was made in to be current.
class GlRayCaster {
  public:
    // Compiles the shaders; a shader that fails reports its log as GlError.
    // `fragmentSource` replaces the built-in shader (tests force failures).
    explicit GlRayCaster(const QString& fragmentSource = {});
    ~GlRayCaster();
    GlRayCaster(const GlRayCaster&) = delete;
    GlRayCaster& operator=(const GlRayCaster&) = delete;

    // The context died with its objects: forget them instead of deleting.
    void abandon();

    // Uploads in z slabs of about `slabBytes`. GlOutOfMemory when the
    // driver cannot hold it (the caller picks a smaller volume).
    void uploadVolume(const Volume& volume, int64_t slabBytes = int64_t(16) << 20);
    // The same in steps, for a volume that arrives slab by slab (the
    // context volume, streamed as it is built): allocates the texture for
    // `geometry` (GlOutOfMemory when it cannot), takes whole slices in any
    // order, and checks for a late out-of-memory at the end.
    void beginVolume(const VolumeGeometry& geometry);
    void uploadSlices(int64_t z0, int64_t depth, const int16_t* voxels);
    void endVolume();
    // The table for steps of dt / opacity unit distance (the 1-D table, or
    // the pre-integrated segment table as a 2-D texture) and the empty-space
    // map, all derived from the TF for this volume's min/max blocks.
    // A projection (`blend`) takes the TF uncorrected and the projection's
    // empty-space map instead, and ignores the classification.
    void uploadClassification(const PreparedTransferFunction& tf, double stepRatio,
                              Classification classification = Classification::Post,
                              Blend blend = Blend::Composite);
    bool hasVolume() const { return m_volumeTexture != 0; }

    // Issues the whole width x height view into the frame texture, with a
    // fence behind it, and returns at once: the GPU works while the caller
    // goes on (docs/DESIGN.md, "Concurrent passes").
    // `rows`: only these rows of the view (a band; the rest of the frame
    // texture keeps what it had), so that a slow pass can be issued in parts.
    void issue(const Camera& camera, int width, int height, const RayCastSettings& settings,
               std::optional<PixelRect> rows = std::nullopt);
    // Waits up to `timeoutNs` (0: a poll) for the oldest issue in flight;
    // true once every issue is complete. Throws GlError when the driver
    // cannot tell.
    bool finished(uint64_t timeoutNs = 0);
    int issuesInFlight() const { return int(m_fences.size()); }
    // issue() and wait for it; returns the milliseconds from the issue to
    // the poll that found it complete.
    double render(const Camera& camera, int width, int height, const RayCastSettings& settings);
    // The last frame, RGBA8888, row 0 at the top.
    QImage readFrame();
    unsigned frameTexture() const { return m_frameTexture; }
    int64_t textureBytes() const { return m_textureBytes; }

    // Tests: the next `count` texture allocations fail as if out of memory.
    static void injectAllocationFailures(int count);

    // The features of the shader variant an issue runs (raycast.frag's
    // FOVEA_* defines), so that a frame pays only for what its scene uses.
    struct ShaderFeatures {
        bool preintegrated = false, gradient = false, lit = false, gradientOpacity = false;
        Blend blend = Blend::Composite; // a projection has none of the others
        bool cuts = false;              // a crop box or clip planes, in any blend
        bool jitter = false;            // ray-start jitter (RayJitter.h), in any blend
        unsigned bits() const {
            return unsigned(preintegrated) | unsigned(gradient) << 1 | unsigned(lit) << 2 |
                   unsigned(gradientOpacity) << 3 | unsigned(blend) << 4 | unsigned(cuts) << 6 |
                   unsigned(jitter) << 7;
        }
    };
    // The features the last issue ran with, and how many variants are built.
    ShaderFeatures lastFeatures() const { return m_lastFeatures; }
    int programCount() const { return int(m_programs.size()); }

  private:
    unsigned programFor(ShaderFeatures features);
    unsigned compile(const QString& fragmentSource, ShaderFeatures features);
    ShaderFeatures featuresFor(const std::optional<ShadingFrame>& shading, const RayCastSettings& settings) const;
    void allocate3D(unsigned& texture, int internalFormat, int format, int type, int w, int h, int d, bool linear);
    void ensureFrame(int width, int height);
    void uploadSegments(const PreintegrationTable& table);
    void uploadBuffer(unsigned& buffer, unsigned& texture, const std::vector<ClassifiedSample>& entries);
    // `shading`: the frame's shading terms, computed once per issue (none: unshaded).
    void setUniforms(const Camera& camera, int width, int height, const RayCastSettings& settings,
                     const std::optional<ShadingFrame>& shading);
    void release();

    QOpenGLFunctions_3_3_Core* m_gl = nullptr;
    QString m_fragmentSource;
    std::map<unsigned, unsigned> m_programs; // ShaderFeatures::bits() -> program, built on first use
    unsigned m_program = 0, m_vao = 0;        // m_program: the variant being issued
    ShaderFeatures m_lastFeatures;
    unsigned m_volumeTexture = 0, m_distanceTexture = 0;
    unsigned m_tableBuffer = 0, m_tableTexture = 0, m_segmentTexture = 0;
    unsigned m_refineTexture = 0; // pre-integrated classification's refine flags
    bool m_preintegrated = false;
    Blend m_blend = Blend::Composite;
    float m_projectionStop = 0;
    int m_segmentPoints = 0;
    float m_segmentInverseBin = 1;
    int m_refinePoints = 0;
    float m_refineInverseBin = 1;
    unsigned m_framebuffer = 0, m_frameTexture = 0;
    int m_frameWidth = 0, m_frameHeight = 0;
    int m_tableLast = 0;
    float m_storedMin = 0;
    Dims m_dims;
    Vec3 m_origin, m_spacing;
    Mat3 m_direction;
    double m_valueScale = 1;
    int64_t m_textureBytes = 0;
    std::deque<void*> m_fences; // GLsync of each issue in flight, oldest first
    QElapsedTimer m_issued;
    double m_lastMs = 0;
};

} // namespace fovea
