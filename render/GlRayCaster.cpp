#include "GlRayCaster.h"

#include <QElapsedTimer>
#include <QFile>
#include <QOpenGLContext>
#include <QOpenGLFunctions_3_3_Core>
#include <QOpenGLVersionFunctionsFactory>

#include <algorithm>
#include <cmath>
#include <vector>

namespace fovea {
namespace {

std::atomic<int> injectedFailures{0};

// raycast.frag's MaxGradientOpacityPoints; the scene allows no more.
constexpr size_t MaxGradientOpacityPoints = 64;

QString builtInShader(const QString& name) {
    QFile file(QStringLiteral(":/fovea/shaders/") + name);
    if (!file.open(QIODevice::ReadOnly))
        throw GlError(QStringLiteral("shader %1 is missing from the resources").arg(name).toStdString());
    return QString::fromUtf8(file.readAll());
}

QString shaderLog(QOpenGLFunctions_3_3_Core* gl, GLuint shader) {
    GLint length = 0;
    gl->glGetShaderiv(shader, GL_INFO_LOG_LENGTH, &length);
    std::vector<char> log(size_t(std::max(length, 1)), '\0');
    gl->glGetShaderInfoLog(shader, GLsizei(log.size()), nullptr, log.data());
    return QString::fromUtf8(log.data()).trimmed();
}

GLuint compileShader(QOpenGLFunctions_3_3_Core* gl, GLenum type, const QString& source, const char* what) {
    const GLuint shader = gl->glCreateShader(type);
    const QByteArray utf8 = source.toUtf8();
    const char* text = utf8.constData();
    gl->glShaderSource(shader, 1, &text, nullptr);
    gl->glCompileShader(shader);
    GLint ok = GL_FALSE;
    gl->glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
    if (ok != GL_TRUE) {
        const QString log = shaderLog(gl, shader);
        gl->glDeleteShader(shader);
        throw GlError(QStringLiteral("the %1 shader does not compile: %2").arg(what, log).toStdString());
    }
    return shader;
}

void clearErrors(QOpenGLFunctions_3_3_Core* gl) {
    for (int i = 0; i < 16 && gl->glGetError() != GL_NO_ERROR; ++i) {
    }
}

// Packs the octant-major map (8 maps of one byte per block) into 8 bytes per
// block, so one texel fetch has the distance for any ray direction.
std::vector<uint32_t> packDistances(const EmptySpaceMap& map) {
    const Dims bd = map.blockDims();
    const int64_t count = bd.x * bd.y * bd.z;
    std::vector<uint32_t> packed(size_t(count) * 2, 0);
    for (int64_t b = 0; b < count; ++b)
        for (int o = 0; o < 8; ++o)
            packed[size_t(b * 2 + o / 4)] |= uint32_t(map.distanceAt(b, o)) << (8 * (o % 4));
    return packed;
}

// The source with the variant's defines after its #version line.
QString withFeatures(const QString& source, GlRayCaster::ShaderFeatures f) {
    QString defines;
    if (f.preintegrated)
        defines += QStringLiteral("#define FOVEA_PREINTEGRATED\n");
    if (f.gradient)
        defines += QStringLiteral("#define FOVEA_GRADIENT\n");
    if (f.lit)
        defines += QStringLiteral("#define FOVEA_LIT\n");
    if (f.gradientOpacity)
        defines += QStringLiteral("#define FOVEA_GRADIENT_OPACITY\n");
    if (isProjection(f.blend))
        defines += QStringLiteral("#define FOVEA_PROJECTION %1\n").arg(int(f.blend));
    if (f.cuts)
        defines += QStringLiteral("#define FOVEA_CUTS\n");
    if (f.jitter)
        defines += QStringLiteral("#define FOVEA_JITTER\n");
    const qsizetype versionEnd = source.startsWith(QStringLiteral("#version")) ? source.indexOf('\n') + 1 : 0;
    return source.left(versionEnd) + defines + source.mid(versionEnd);
}

} // namespace

void GlRayCaster::injectAllocationFailures(int count) { injectedFailures = count; }

GlRayCaster::GlRayCaster(const QString& fragmentSource) {
    QOpenGLContext* context = QOpenGLContext::currentContext();
    if (!context)
        throw GlError("no current OpenGL context");
    m_gl = QOpenGLVersionFunctionsFactory::get<QOpenGLFunctions_3_3_Core>(context);
    if (!m_gl || !m_gl->initializeOpenGLFunctions())
        throw GlError("the OpenGL context does not offer the 3.3 core functions");
    m_fragmentSource = fragmentSource.isEmpty() ? builtInShader("raycast.frag") : fragmentSource;
    // The plain variant now, so that a shader that cannot build fails here.
    programFor({});
    m_gl->glGenVertexArrays(1, &m_vao);
}

GlRayCaster::~GlRayCaster() {
    if (m_gl && QOpenGLContext::currentContext())
        release();
}

void GlRayCaster::abandon() {
    m_fences.clear();
    m_programs.clear();
    m_program = m_vao = m_volumeTexture = m_distanceTexture = 0;
    m_tableBuffer = m_tableTexture = m_segmentTexture = m_framebuffer = m_frameTexture = 0;
    m_refineTexture = 0;
    m_frameWidth = m_frameHeight = 0;
    m_textureBytes = 0;
    m_gl = nullptr;
}

void GlRayCaster::release() {
    for (void* fence : m_fences)
        m_gl->glDeleteSync(static_cast<GLsync>(fence));
    m_gl->glDeleteTextures(1, &m_volumeTexture);
    m_gl->glDeleteTextures(1, &m_distanceTexture);
    m_gl->glDeleteTextures(1, &m_tableTexture);
    m_gl->glDeleteTextures(1, &m_segmentTexture);
    m_gl->glDeleteBuffers(1, &m_tableBuffer);
    m_gl->glDeleteTextures(1, &m_refineTexture);
    m_gl->glDeleteTextures(1, &m_frameTexture);
    m_gl->glDeleteFramebuffers(1, &m_framebuffer);
    m_gl->glDeleteVertexArrays(1, &m_vao);
    for (const auto& [bits, program] : m_programs)
        m_gl->glDeleteProgram(program);
    abandon();
}

unsigned GlRayCaster::programFor(ShaderFeatures features) {
    auto [it, inserted] = m_programs.try_emplace(features.bits(), 0u);
    if (inserted) {
        try {
            it->second = compile(m_fragmentSource, features);
        } catch (...) {
            m_programs.erase(it);
            throw;
        }
    }
    return it->second;
}

GlRayCaster::ShaderFeatures GlRayCaster::featuresFor(const std::optional<ShadingFrame>& shading,
                                                     const RayCastSettings& settings) const {
    ShaderFeatures f;
    f.cuts = !settings.cuts.empty();
    f.jitter = settings.rayJitter;
    if (isProjection(m_blend)) {
        f.blend = m_blend;
        return f;
    }
    f.preintegrated = m_preintegrated;
    f.gradient = shading.has_value();
    f.lit = shading && shading->lit;
    f.gradientOpacity = shading && !shading->gradientOpacity.empty();
    return f;
}

unsigned GlRayCaster::compile(const QString& fragmentSource, ShaderFeatures features) {
    const GLuint vertex = compileShader(m_gl, GL_VERTEX_SHADER, builtInShader("raycast.vert"), "vertex");
    GLuint fragment = 0;
    try {
        fragment =
            compileShader(m_gl, GL_FRAGMENT_SHADER, withFeatures(fragmentSource, features), "ray-casting fragment");
    } catch (...) {
        m_gl->glDeleteShader(vertex);
        throw;
    }
    const GLuint program = m_gl->glCreateProgram();
    m_gl->glAttachShader(program, vertex);
    m_gl->glAttachShader(program, fragment);
    m_gl->glLinkProgram(program);
    m_gl->glDeleteShader(vertex);
    m_gl->glDeleteShader(fragment);
    GLint ok = GL_FALSE;
    m_gl->glGetProgramiv(program, GL_LINK_STATUS, &ok);
    if (ok != GL_TRUE) {
        GLint length = 0;
        m_gl->glGetProgramiv(program, GL_INFO_LOG_LENGTH, &length);
        std::vector<char> log(size_t(std::max(length, 1)), '\0');
        m_gl->glGetProgramInfoLog(program, GLsizei(log.size()), nullptr, log.data());
        m_gl->glDeleteProgram(program);
        throw GlError(QStringLiteral("the ray-casting shaders do not link: %1")
                          .arg(QString::fromUtf8(log.data()).trimmed())
                          .toStdString());
    }
    return program;
}

void GlRayCaster::allocate3D(unsigned& texture, int internalFormat, int format, int type, int w, int h,
                             int d, bool linear) {
    if (texture)
        m_gl->glDeleteTextures(1, &texture);
    m_gl->glGenTextures(1, &texture);
    m_gl->glBindTexture(GL_TEXTURE_3D, texture);
    for (GLenum p : {GLenum(GL_TEXTURE_MIN_FILTER), GLenum(GL_TEXTURE_MAG_FILTER)})
        m_gl->glTexParameteri(GL_TEXTURE_3D, p, linear ? GL_LINEAR : GL_NEAREST);
    for (GLenum p : {GLenum(GL_TEXTURE_WRAP_S), GLenum(GL_TEXTURE_WRAP_T), GLenum(GL_TEXTURE_WRAP_R)})
        m_gl->glTexParameteri(GL_TEXTURE_3D, p, GL_CLAMP_TO_EDGE);
    m_gl->glTexParameteri(GL_TEXTURE_3D, GL_TEXTURE_MAX_LEVEL, 0);
    clearErrors(m_gl);
    m_gl->glTexImage3D(GL_TEXTURE_3D, 0, internalFormat, w, h, d, 0, GLenum(format), GLenum(type), nullptr);
    const bool injected = injectedFailures.fetch_sub(1) > 0;
    if (injected || m_gl->glGetError() == GL_OUT_OF_MEMORY) {
        m_gl->glDeleteTextures(1, &texture);
        texture = 0;
        throw GlOutOfMemory(QStringLiteral("the GPU cannot hold a %1 x %2 x %3 texture%4")
                                .arg(w)
                                .arg(h)
                                .arg(d)
                                .arg(injected ? " (injected failure)" : "")
                                .toStdString());
    }
    if (injectedFailures < 0)
        injectedFailures = 0;
}

void GlRayCaster::uploadVolume(const Volume& volume, int64_t slabBytes) {
    beginVolume(volume.geometry());
    const Dims d = volume.dims();
    const int64_t slab = std::clamp<int64_t>(slabBytes / (d.x * d.y * 2), 1, d.z);
    for (int64_t z = 0; z < d.z; z += slab) {
        uploadSlices(z, std::min(slab, d.z - z), volume.data() + z * d.x * d.y);
        volume.releaseResidentPages(z, z + slab); // uploaded: a volume on disk lets go of it
    }
    endVolume();
}

void GlRayCaster::beginVolume(const VolumeGeometry& geometry) {
    const Dims d = geometry.dims;
    GLint maxTexture = 0;
    m_gl->glGetIntegerv(GL_MAX_3D_TEXTURE_SIZE, &maxTexture);
    if (d.x > maxTexture || d.y > maxTexture || d.z > maxTexture || d.x * d.y * d.z == 0)
        throw GlError(QStringLiteral("a %1 x %2 x %3 volume does not fit the GPU's 3-D texture limit of %4")
                          .arg(d.x)
                          .arg(d.y)
                          .arg(d.z)
                          .arg(maxTexture)
                          .toStdString());
    m_textureBytes = 0;
    allocate3D(m_volumeTexture, GL_R16_SNORM, GL_RED, GL_SHORT, int(d.x), int(d.y), int(d.z), true);
    m_dims = d;
    m_origin = geometry.origin;
    m_spacing = geometry.spacing;
    m_direction = geometry.direction;
    m_valueScale = std::abs(geometry.valueMap.scale);
}

void GlRayCaster::uploadSlices(int64_t z0, int64_t depth, const int16_t* voxels) {
    if (!m_volumeTexture || z0 < 0 || depth < 1 || z0 + depth > m_dims.z)
        throw GlError("slices outside the volume texture being uploaded");
    m_gl->glBindTexture(GL_TEXTURE_3D, m_volumeTexture);
    m_gl->glPixelStorei(GL_UNPACK_ALIGNMENT, 2);
    m_gl->glTexSubImage3D(GL_TEXTURE_3D, 0, 0, 0, GLint(z0), GLsizei(m_dims.x), GLsizei(m_dims.y), GLsizei(depth),
                          GL_RED, GL_SHORT, voxels);
}

void GlRayCaster::endVolume() {
    if (m_gl->glGetError() == GL_OUT_OF_MEMORY) {
        m_gl->glDeleteTextures(1, &m_volumeTexture);
        m_volumeTexture = 0;
        throw GlOutOfMemory("the GPU ran out of memory while the volume was uploaded");
    }
    m_textureBytes = m_dims.x * m_dims.y * m_dims.z * 2;
}

void GlRayCaster::uploadClassification(const PreparedTransferFunction& tf, double stepRatio,
                                       Classification classification, Blend blend) {
    m_blend = blend;
    const std::vector<ClassifiedSample> entries =
        isProjection(blend) ? tf.table.entries() : tf.table.forStep(stepRatio);
    uploadBuffer(m_tableBuffer, m_tableTexture, entries);
    m_tableLast = int(entries.size()) - 1;
    m_storedMin = float(tf.table.storedMin());
    if (isProjection(blend)) {
        m_projectionStop = float(tf.table.projectionStop(blend));
    }

    m_preintegrated = classification == Classification::Preintegrated && !isProjection(blend);
    if (m_preintegrated) {
        uploadSegments(*tf.preintegrated(stepRatio));
    }
    std::shared_ptr<const EmptySpaceMap> widened = m_preintegrated ? tf.preintegratedSpace() : nullptr;
    if (blend == Blend::Mip || blend == Blend::MinIp)
        widened = tf.projectionSpace(blend);
    const EmptySpaceMap& emptySpace = widened ? *widened : tf.emptySpace;
    const Dims bd = emptySpace.blockDims();
    const std::vector<uint32_t> packed = packDistances(emptySpace);
    allocate3D(m_distanceTexture, GL_RG32UI, GL_RG_INTEGER, GL_UNSIGNED_INT, int(bd.x), int(bd.y), int(bd.z), false);
    m_gl->glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
    m_gl->glTexSubImage3D(GL_TEXTURE_3D, 0, 0, 0, 0, GLsizei(bd.x), GLsizei(bd.y), GLsizei(bd.z),
                          GL_RG_INTEGER, GL_UNSIGNED_INT, packed.data());
}

void GlRayCaster::uploadBuffer(unsigned& buffer, unsigned& texture, const std::vector<ClassifiedSample>& entries) {
    if (!buffer) {
        m_gl->glGenBuffers(1, &buffer);
        m_gl->glGenTextures(1, &texture);
    }
    m_gl->glBindBuffer(GL_TEXTURE_BUFFER, buffer);
    m_gl->glBufferData(GL_TEXTURE_BUFFER, GLsizeiptr(entries.size() * sizeof(ClassifiedSample)), entries.data(),
                       GL_STATIC_DRAW);
    m_gl->glBindTexture(GL_TEXTURE_BUFFER, texture);
    m_gl->glTexBuffer(GL_TEXTURE_BUFFER, GL_RGBA32F, buffer);
}

void GlRayCaster::uploadSegments(const PreintegrationTable& table) {
    const int n = table.gridPoints(); // entries(): n x n, row = front, as the texture's rows
    if (!m_segmentTexture)
        m_gl->glGenTextures(1, &m_segmentTexture);
    m_gl->glBindTexture(GL_TEXTURE_2D, m_segmentTexture);
    m_gl->glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
    m_gl->glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, n, n, 0, GL_RGBA, GL_FLOAT, table.entries().data());
    for (GLenum p : {GLenum(GL_TEXTURE_MIN_FILTER), GLenum(GL_TEXTURE_MAG_FILTER)})
        m_gl->glTexParameteri(GL_TEXTURE_2D, p, GL_NEAREST);
    if (m_gl->glGetError() == GL_OUT_OF_MEMORY)
        throw GlOutOfMemory("the GPU ran out of memory for the pre-integration table");
    if (!m_refineTexture)
        m_gl->glGenTextures(1, &m_refineTexture);
    m_gl->glBindTexture(GL_TEXTURE_2D, m_refineTexture);
    m_gl->glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    const int flagBins = table.refinePoints() - 1;
    m_gl->glTexImage2D(GL_TEXTURE_2D, 0, GL_R8UI, flagBins, flagBins, 0, GL_RED_INTEGER, GL_UNSIGNED_BYTE,
                       table.refineFlags().data());
    for (GLenum p : {GLenum(GL_TEXTURE_MIN_FILTER), GLenum(GL_TEXTURE_MAG_FILTER)})
        m_gl->glTexParameteri(GL_TEXTURE_2D, p, GL_NEAREST);
    if (m_gl->glGetError() == GL_OUT_OF_MEMORY)
        throw GlOutOfMemory("the GPU ran out of memory for the pre-integration table");
    m_segmentPoints = n;
    m_segmentInverseBin = 1.0f / float(table.binWidth());
    m_refinePoints = table.refinePoints();
    m_refineInverseBin = 1.0f / float(table.refineBinWidth());
}

void GlRayCaster::ensureFrame(int width, int height) {
    if (m_framebuffer && width == m_frameWidth && height == m_frameHeight)
        return;
    if (!m_framebuffer) {
        m_gl->glGenFramebuffers(1, &m_framebuffer);
        m_gl->glGenTextures(1, &m_frameTexture);
    }
    m_gl->glBindTexture(GL_TEXTURE_2D, m_frameTexture);
    m_gl->glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, width, height, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
    for (GLenum p : {GLenum(GL_TEXTURE_MIN_FILTER), GLenum(GL_TEXTURE_MAG_FILTER)})
        m_gl->glTexParameteri(GL_TEXTURE_2D, p, GL_NEAREST);
    m_gl->glBindFramebuffer(GL_FRAMEBUFFER, m_framebuffer);
    m_gl->glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, m_frameTexture, 0);
    if (m_gl->glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
        throw GlError(QStringLiteral("cannot make a %1 x %2 framebuffer").arg(width).arg(height).toStdString());
    m_frameWidth = width;
    m_frameHeight = height;
}

void GlRayCaster::setUniforms(const Camera& camera, int width, int height, const RayCastSettings& s,
                              const std::optional<ShadingFrame>& shading) {
    auto location = [&](const char* name) { return m_gl->glGetUniformLocation(m_program, name); };
    auto vec3 = [&](const char* name, Vec3 v) {
        m_gl->glUniform3f(location(name), float(v.x), float(v.y), float(v.z));
    };
    // World to index: D^T scaled by 1 / spacing, as IndexTransform.
    float m[9];
    Mat3 toIndex;
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) {
            toIndex.m[r][c] = m_direction.m[c][r] / m_spacing[r];
            m[r * 3 + c] = float(toIndex.m[r][c]);
        }
    m_gl->glUniformMatrix3fv(location("worldToIndex"), 1, GL_TRUE, m);
    const ViewRays rays(camera, width, height);
    const Vec3 start = camera.parallel ? camera.position + rays.corner() : camera.position;
    vec3("originIndex", toIndex * (start - m_origin));
    vec3("forwardWorld", camera.parallel ? rays.forward() : rays.forward() + rays.corner());
    vec3("xStepWorld", rays.xStep());
    vec3("yStepWorld", rays.yStep());
    m_gl->glUniform1i(location("parallelProjection"), camera.parallel ? 1 : 0);
    m_gl->glUniform3i(location("dims"), GLint(m_dims.x), GLint(m_dims.y), GLint(m_dims.z));
    m_gl->glUniform3f(location("inverseDims"), 1.0f / float(m_dims.x), 1.0f / float(m_dims.y), 1.0f / float(m_dims.z));
    m_gl->glUniform1i(location("tableLast"), m_tableLast);
    m_gl->glUniform1f(location("storedMin"), m_storedMin);
    m_gl->glUniform1i(location("skipping"), s.emptySpaceSkipping ? 1 : 0);
    if (!s.cuts.empty()) { // the cuts in the context volume's index space
        const IndexCuts cuts = indexCuts(s.cuts, m_origin, m_direction, m_spacing);
        std::vector<float> planes;
        for (int p = 0; p < cuts.count; ++p) {
            const IndexHalfSpace& h = cuts.planes[size_t(p)];
            planes.insert(planes.end(), {float(h.a[0]), float(h.a[1]), float(h.a[2]), float(h.b)});
        }
        m_gl->glUniform1i(location("cutCount"), cuts.count);
        m_gl->glUniform4fv(location("cutPlanes"), cuts.count, planes.data());
    }
    m_gl->glUniform1f(location("dt"), float(s.sampleDistance / std::max(s.stepFactor, 1)));
    m_gl->glUniform1f(location("opaque"), float(1.0 - s.earlyTerminationEpsilon));
    vec3("background", {s.background.r, s.background.g, s.background.b});
    if (shading) {
        const ShadingFrame& f = *shading;
        std::vector<float> points;
        for (const auto& [magnitude, factor] : f.gradientOpacity) {
            points.push_back(float(magnitude));
            points.push_back(float(factor));
        }
        const auto count = GLsizei(std::min<size_t>(f.gradientOpacity.size(), MaxGradientOpacityPoints));
        m_gl->glUniform1i(location("gradientOpacityCount"), count);
        if (count > 0)
            m_gl->glUniform2fv(location("gradientOpacityPoints"), count, points.data());
        m_gl->glUniform1f(location("valueScale"), float(f.valueScale));
        m_gl->glUniform1f(location("ambient"), float(f.ambient));
        m_gl->glUniform1f(location("diffuse"), float(f.diffuse));
        m_gl->glUniform1f(location("specular"), float(f.specular));
        m_gl->glUniform1f(location("specularPower"), float(f.specularPower));
        vec3("lightIndex", f.light);
        vec3("inverseSpacing", f.inverseSpacing);
        m_gl->glUniform1f(location("inverseFlat"), float(f.inverseFlat));
    }
    m_gl->glUniform1i(location("volumeTexture"), 0);
    m_gl->glUniform1i(location("distanceTexture"), 1);
    m_gl->glUniform1i(location("tableTexture"), 2);
    m_gl->glUniform1i(location("segmentTexture"), 3);
    m_gl->glUniform1i(location("refineTexture"), 4);
    m_gl->glUniform1f(location("projectionStop"), m_projectionStop);
    m_gl->glUniform1i(location("refineSteps"), PreintegrationTable::RefineSteps);
    m_gl->glUniform1i(location("refinePoints"), m_refinePoints);
    m_gl->glUniform1f(location("refineInverseBin"), m_refineInverseBin);
    m_gl->glUniform1i(location("segmentPoints"), m_segmentPoints);
    m_gl->glUniform1f(location("segmentInverseBin"), m_segmentInverseBin);
}

void GlRayCaster::issue(const Camera& camera, int width, int height, const RayCastSettings& settings,
                        std::optional<PixelRect> rows) {
    if (!m_volumeTexture || !m_distanceTexture)
        throw GlError("the context pass has no volume or transfer function uploaded");
    ensureFrame(width, height);
    m_gl->glBindFramebuffer(GL_FRAMEBUFFER, m_framebuffer);
    m_gl->glViewport(0, 0, width, height);
    m_gl->glDisable(GL_BLEND);
    m_gl->glDisable(GL_DEPTH_TEST);
    std::optional<ShadingFrame> shading;
    if (settings.shading.needsGradient() && !isProjection(m_blend))
        shading = shadingFrame(settings.shading, camera, m_direction, m_spacing, double(m_tableLast), m_valueScale);
    m_lastFeatures = featuresFor(shading, settings);
    m_program = programFor(m_lastFeatures);
    m_gl->glUseProgram(m_program);
    m_gl->glActiveTexture(GL_TEXTURE0);
    m_gl->glBindTexture(GL_TEXTURE_3D, m_volumeTexture);
    m_gl->glActiveTexture(GL_TEXTURE1);
    m_gl->glBindTexture(GL_TEXTURE_3D, m_distanceTexture);
    m_gl->glActiveTexture(GL_TEXTURE2);
    m_gl->glBindTexture(GL_TEXTURE_BUFFER, m_tableTexture);
    m_gl->glActiveTexture(GL_TEXTURE3);
    m_gl->glBindTexture(GL_TEXTURE_2D, m_preintegrated ? m_segmentTexture : 0);
    m_gl->glActiveTexture(GL_TEXTURE4);
    m_gl->glBindTexture(GL_TEXTURE_2D, m_preintegrated ? m_refineTexture : 0);
    m_gl->glActiveTexture(GL_TEXTURE0);
    setUniforms(camera, width, height, settings, shading);
    if (rows) { // framebuffer row r is image row r (readFrame does not flip)
        m_gl->glEnable(GL_SCISSOR_TEST);
        m_gl->glScissor(rows->x, rows->y, rows->width, rows->height);
    }
    m_gl->glBindVertexArray(m_vao);
    m_gl->glDrawArrays(GL_TRIANGLES, 0, 3);
    m_gl->glBindVertexArray(0);
    m_gl->glDisable(GL_SCISSOR_TEST);
    m_gl->glActiveTexture(GL_TEXTURE0);
    if (m_fences.empty())
        m_issued.start();
    m_fences.push_back(m_gl->glFenceSync(GL_SYNC_GPU_COMMANDS_COMPLETE, 0));
    // Submitted now, so the GPU works while the caller returns to its loop.
    m_gl->glFlush();
}

bool GlRayCaster::finished(uint64_t timeoutNs) {
    if (m_fences.empty())
        return true;
    const auto oldest = static_cast<GLsync>(m_fences.front());
    const GLenum state = m_gl->glClientWaitSync(oldest, GL_SYNC_FLUSH_COMMANDS_BIT, timeoutNs);
    if (state == GL_WAIT_FAILED)
        throw GlError("the driver lost track of the context pass (glClientWaitSync failed)");
    if (state == GL_TIMEOUT_EXPIRED)
        return false;
    m_gl->glDeleteSync(oldest);
    m_fences.pop_front();
    if (!m_fences.empty())
        return false;
    m_lastMs = double(m_issued.nsecsElapsed()) / 1e6;
    return true;
}

double GlRayCaster::render(const Camera& camera, int width, int height, const RayCastSettings& settings) {
    issue(camera, width, height, settings);
    constexpr uint64_t OneSecondNs = 1'000'000'000;
    while (!finished(OneSecondNs)) {
    }
    return m_lastMs;
}

QImage GlRayCaster::readFrame() {
    QImage image(m_frameWidth, m_frameHeight, QImage::Format_RGBA8888);
    if (image.isNull())
        return image;
    m_gl->glBindFramebuffer(GL_FRAMEBUFFER, m_framebuffer);
    m_gl->glPixelStorei(GL_PACK_ALIGNMENT, 4);
    m_gl->glReadPixels(0, 0, m_frameWidth, m_frameHeight, GL_RGBA, GL_UNSIGNED_BYTE, image.bits());
    return image;
}

} // namespace fovea
