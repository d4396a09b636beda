#include "Scene.h"

#include "AtomicFile.h"

#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QJsonArray>
#include <QJsonDocument>

#include <QRegularExpression>

#include <algorithm>
#include <cmath>

namespace fovea {
namespace {

const QStringList KnownKeys = {"volume", "series", "viewport", "camera", "tf", "shading", "lens_tf", "lens_shading", "classification", "blend", "lens_blend", "crop", "clip_planes", "roi", "oversampling",
                               "ray_jitter", "mode", "sample_distance", "opacity_unit_distance",
                               "vram_budget_mib", "memory_budget_mib", "background"};

[[noreturn]] void fail(const QString& why) { throw SceneError(why.toStdString()); }

QString shown(double v) { return QString::number(v, 'g', 6); }

// One line naming the key, the value and the range allowed.
[[noreturn]] void outOfRange(const QString& key, double v, const QString& range) {
    fail(QStringLiteral("\"%1\" is %2; it must be %3").arg(key, shown(v), range));
}

double number(const QJsonValue& v, const QString& key) {
    if (!v.isDouble() || !std::isfinite(v.toDouble()))
        fail(QStringLiteral("\"%1\" must be a finite number").arg(key));
    return v.toDouble();
}

double inRange(const QJsonValue& v, const QString& key, double lo, double hi, const QString& unit = {}) {
    const double d = number(v, key);
    if (!(d >= lo && d <= hi))
        outOfRange(key, d, QStringLiteral("from %1 to %2%3").arg(shown(lo), shown(hi), unit));
    return d;
}

int wholeInRange(const QJsonValue& v, const QString& key, int lo, int hi) {
    const double d = number(v, key);
    if (d != std::floor(d) || d < lo || d > hi)
        outOfRange(key, d, QStringLiteral("a whole number from %1 to %2").arg(lo).arg(hi));
    return int(d);
}

Blend parseBlend(const QJsonValue& v, const QString& key) {
    const auto b = blendFromName(v.toString().toStdString());
    if (!v.isString() || !b)
        fail(QStringLiteral("\"%1\" must be \"composite\", \"mip\", \"minip\" or \"average\"").arg(key));
    return *b;
}

// Whether the JSON text holds at least `limit` values, counted by the
// commas and brackets outside strings (a value count to within one per
// container), in one pass with no allocation.
bool jsonValuesAtLeast(const QByteArray& bytes, qint64 limit) {
    qint64 tokens = 0;
    bool inString = false, escaped = false;
    for (const char c : bytes) {
        if (inString) {
            if (escaped)
                escaped = false;
            else if (c == '\\')
                escaped = true;
            else if (c == '"')
                inString = false;
        } else if (c == '"') {
            inString = true;
        } else if ((c == ',' || c == '[' || c == '{') && ++tokens >= limit) {
            return true;
        }
    }
    return false;
}

std::vector<double> numbers(const QJsonValue& v, qsizetype count, const QString& key) {
    if (!v.isArray() || v.toArray().size() != count)
        fail(QStringLiteral("\"%1\" must be an array of %2 numbers").arg(key).arg(count));
    std::vector<double> out;
    for (const QJsonValue& e : v.toArray())
        out.push_back(number(e, key));
    return out;
}

Vec3 point(const QJsonValue& v, const QString& key) {
    const auto n = numbers(v, 3, key);
    for (double c : n)
        if (std::abs(c) > SceneLimits::MaxCoordinateMm)
            outOfRange(key, c, QStringLiteral("within ±%1 mm on every axis").arg(shown(SceneLimits::MaxCoordinateMm)));
    return {n[0], n[1], n[2]};
}

QJsonArray toArray(Vec3 v) { return {v.x, v.y, v.z}; }

// "crop": [xmin, xmax, ymin, ymax, zmin, zmax] in mm, each min <= max.
CropBox parseCrop(const QJsonValue& v) {
    const std::vector<double> n = numbers(v, 6, "crop");
    CropBox box;
    for (int a = 0; a < 3; ++a) {
        for (int e = 0; e < 2; ++e)
            if (std::abs(n[size_t(2 * a + e)]) > SceneLimits::MaxCoordinateMm)
                outOfRange(QStringLiteral("crop[%1]").arg(2 * a + e), n[size_t(2 * a + e)],
                           QStringLiteral("within ±%1 mm").arg(shown(SceneLimits::MaxCoordinateMm)));
        if (!(n[size_t(2 * a)] <= n[size_t(2 * a + 1)]))
            fail(QStringLiteral("\"crop\" %1 is %2 to %3: its minimum must not exceed its maximum")
                     .arg(QChar('x' + a))
                     .arg(shown(n[size_t(2 * a)]), shown(n[size_t(2 * a + 1)])));
        box.lo[a] = n[size_t(2 * a)];
        box.hi[a] = n[size_t(2 * a + 1)];
    }
    return box;
}

// "clip_planes": up to six {"origin": [x, y, z], "normal": [nx, ny, nz]}.
std::vector<CutPlane> parseClipPlanes(const QJsonValue& v) {
    if (!v.isArray() || v.toArray().size() > Cuts::MaxClipPlanes)
        fail(QStringLiteral("\"clip_planes\" must be a list of at most %1 planes").arg(Cuts::MaxClipPlanes));
    std::vector<CutPlane> planes;
    for (qsizetype i = 0; i < v.toArray().size(); ++i) {
        const QString key = QStringLiteral("clip_planes[%1]").arg(i);
        const QJsonValue e = v.toArray()[i];
        if (!e.isObject() || !e.toObject().contains("origin") || !e.toObject().contains("normal"))
            fail(QStringLiteral("\"%1\" must be {\"origin\": [x, y, z], \"normal\": [nx, ny, nz]}").arg(key));
        const CutPlane plane{point(e.toObject()["origin"], key + ".origin"), point(e.toObject()["normal"], key + ".normal")};
        if (!(norm(plane.normal) > SceneLimits::RelativeTolerance))
            fail(QStringLiteral("\"%1.normal\" has length %2; it must not be zero").arg(key, shown(norm(plane.normal))));
        planes.push_back(plane); // any length: a cut needs only its direction
    }
    return planes;
}

QJsonArray cropToJson(const CropBox& box) {
    return {box.lo.x, box.hi.x, box.lo.y, box.hi.y, box.lo.z, box.hi.z};
}

QJsonArray clipPlanesToJson(const std::vector<CutPlane>& planes) {
    QJsonArray out;
    for (const CutPlane& p : planes)
        out.append(QJsonObject{{"origin", toArray(p.origin)}, {"normal", toArray(p.normal)}});
    return out;
}


void checkCameraFrame(const Camera& c) {
    const Vec3 view = c.focalPoint - c.position;
    const double scale = std::max({1.0, norm(c.position), norm(c.focalPoint)});
    if (!(norm(view) > SceneLimits::RelativeTolerance * scale))
        fail(QStringLiteral("camera position and focal point must differ (they are %1 mm apart, the least is "
                            "%2 of their distance from the origin)")
                 .arg(shown(norm(view)), shown(SceneLimits::RelativeTolerance)));
    if (!(norm(c.viewUp) > 0))
        fail("\"camera.view_up\" must not be the zero vector");
    const double sine = norm(cross(normalized(c.viewUp), normalized(view)));
    if (!(sine > SceneLimits::RelativeTolerance))
        fail(QStringLiteral("\"camera.view_up\" is parallel to the view direction (sine of the angle %1; it must "
                            "be above %2)")
                 .arg(shown(sine), shown(SceneLimits::RelativeTolerance)));
}

Camera parseCamera(const QJsonValue& v) {
    if (!v.isObject())
        fail("\"camera\" must be an object");
    const QJsonObject o = v.toObject();
    Camera c;
    for (const char* key : {"position", "focal_point", "view_up"})
        if (!o.contains(key))
            fail(QStringLiteral("\"camera\" needs \"%1\"").arg(key));
    c.position = point(o["position"], "camera.position");
    c.focalPoint = point(o["focal_point"], "camera.focal_point");
    c.viewUp = point(o["view_up"], "camera.view_up");
    checkCameraFrame(c);
    if (o.contains("view_angle"))
        c.viewAngle = inRange(o["view_angle"], "camera.view_angle", SceneLimits::MinViewAngle,
                              SceneLimits::MaxViewAngle, " degrees");
    if (o.contains("parallel")) {
        if (!o["parallel"].isBool())
            fail("\"camera.parallel\" must be true or false");
        c.parallel = o["parallel"].toBool();
    }
    if (o.contains("parallel_scale"))
        c.parallelScale = inRange(o["parallel_scale"], "camera.parallel_scale", SceneLimits::MinLengthMm,
                                  SceneLimits::MaxCoordinateMm, " mm");
    return c;
}

TransferFunction parseTf(const QJsonValue& v, const QString& key) {
    QString error;
    auto tf = TransferFunction::fromJson(v, &error);
    if (!tf)
        fail(QStringLiteral("\"%1\": %2").arg(key, error));
    return *tf;
}

} // namespace

// [[magnitude, factor], ...]: 0-64 points, magnitudes 0-1e7 and strictly
// increasing, factors 0-1.
std::vector<std::pair<double, double>> gradientOpacityFromJson(const QJsonValue& v, const QString& key) {
    if (!v.isArray() || v.toArray().size() > SceneLimits::MaxGradientOpacityPoints)
        fail(QStringLiteral("\"%1\" must be an array of at most %2 [magnitude, factor] pairs")
                 .arg(key)
                 .arg(SceneLimits::MaxGradientOpacityPoints));
    std::vector<std::pair<double, double>> points;
    for (const QJsonValue& e : v.toArray()) {
        const auto pair = numbers(e, 2, key + "[]");
        const double magnitude = pair[0], factor = pair[1];
        if (magnitude < 0 || magnitude > SceneLimits::MaxCoordinateMm)
            outOfRange(key + " magnitude", magnitude, QStringLiteral("from 0 to %1 per mm").arg(shown(SceneLimits::MaxCoordinateMm)));
        if (!points.empty() && !(magnitude > points.back().first))
            outOfRange(key + " magnitude", magnitude, QStringLiteral("above the one before it (%1)").arg(shown(points.back().first)));
        if (factor < 0 || factor > 1)
            outOfRange(key + " factor", factor, "from 0 to 1");
        points.emplace_back(magnitude, factor);
    }
    return points;
}

QJsonObject shadingToJson(const Shading& s) {
    QJsonArray points;
    for (const auto& [magnitude, factor] : s.gradientOpacity)
        points.append(QJsonArray{magnitude, factor});
    return {{"enabled", s.enabled},
            {"ambient", s.ambient},
            {"diffuse", s.diffuse},
            {"specular", s.specular},
            {"specular_power", s.specularPower},
            {"gradient_opacity", points}};
}

// A "shading" block: every key optional (VTK's defaults), each in its range.
Shading shadingFromJson(const QJsonValue& v, const QString& key, QStringList* unknownKeys) {
    if (!v.isObject())
        fail(QStringLiteral("\"%1\" must be an object").arg(key));
    const QJsonObject o = v.toObject();
    for (const QString& k : o.keys())
        if (!QStringList{"enabled", "ambient", "diffuse", "specular", "specular_power", "gradient_opacity"}.contains(k) &&
            unknownKeys)
            unknownKeys->append(key + "." + k);
    Shading s;
    if (o.contains("enabled")) {
        if (!o["enabled"].isBool())
            fail(QStringLiteral("\"%1.enabled\" must be true or false").arg(key));
        s.enabled = o["enabled"].toBool();
    }
    const auto term = [&](const char* name, double& value) {
        if (o.contains(name))
            value = inRange(o[name], key + "." + name, 0, 1);
    };
    term("ambient", s.ambient);
    term("diffuse", s.diffuse);
    term("specular", s.specular);
    if (o.contains("specular_power"))
        s.specularPower = inRange(o["specular_power"], key + ".specular_power", 1, SceneLimits::MaxSpecularPower);
    if (o.contains("gradient_opacity"))
        s.gradientOpacity = gradientOpacityFromJson(o["gradient_opacity"], key + ".gradient_opacity");
    return s;
}

QString renderModeName(RenderMode mode) {
    switch (mode) {
    case RenderMode::Hybrid:
        return "hybrid";
    case RenderMode::Cpu:
        return "cpu";
    case RenderMode::Gpu:
        return "gpu";
    }
    return {};
}

std::optional<RenderMode> renderModeFromName(const QString& name) {
    for (RenderMode m : {RenderMode::Hybrid, RenderMode::Cpu, RenderMode::Gpu})
        if (renderModeName(m) == name)
            return m;
    return std::nullopt;
}

QString classificationName(Classification c) {
    return c == Classification::Preintegrated ? QStringLiteral("preintegrated") : QStringLiteral("post");
}

std::optional<Classification> classificationFromName(const QString& name) {
    for (Classification c : {Classification::Preintegrated, Classification::Post})
        if (classificationName(c) == name)
            return c;
    return std::nullopt;
}

QJsonObject Scene::toJson() const {
    QJsonObject o;
    o["volume"] = volume;
    if (!series.isEmpty())
        o["series"] = series;
    o["viewport"] = QJsonArray{viewportWidth, viewportHeight};
    if (camera)
        o["camera"] = QJsonObject{{"position", toArray(camera->position)},
                                  {"focal_point", toArray(camera->focalPoint)},
                                  {"view_up", toArray(camera->viewUp)},
                                  {"view_angle", camera->viewAngle},
                                  {"parallel", camera->parallel},
                                  {"parallel_scale", camera->parallelScale}};
    o["tf"] = tf.toJson();
    o["shading"] = shadingToJson(shading);
    o["lens_tf"] = lensTf ? lensTf->toJson() : QJsonValue(QJsonValue::Null);
    o["lens_shading"] = lensShading ? QJsonValue(shadingToJson(*lensShading)) : QJsonValue(QJsonValue::Null);
    o["classification"] = classificationName(classification);
    o["blend"] = QString::fromLatin1(blendName(blend));
    o["lens_blend"] = lensBlend ? QJsonValue(QString::fromLatin1(blendName(*lensBlend))) : QJsonValue(QJsonValue::Null);
    o["crop"] = cuts.crop ? QJsonValue(cropToJson(*cuts.crop)) : QJsonValue(QJsonValue::Null);
    o["clip_planes"] = clipPlanesToJson(cuts.clipPlanes);
    o["roi"] = roi ? QJsonValue(QJsonArray{roi->x, roi->y, roi->width, roi->height})
                   : QJsonValue(QJsonValue::Null);
    o["oversampling"] = QJsonObject{{"rays_per_pixel", raysPerPixel}, {"step_factor", stepFactor}};
    o["ray_jitter"] = rayJitter;
    o["mode"] = renderModeName(mode);
    if (sampleDistance)
        o["sample_distance"] = *sampleDistance;
    o["opacity_unit_distance"] = opacityUnitDistance;
    o["vram_budget_mib"] = vramBudgetMiB ? QJsonValue(*vramBudgetMiB) : QJsonValue(QJsonValue::Null);
    if (memoryBudgetMiB)
        o["memory_budget_mib"] = *memoryBudgetMiB;
    o["background"] = QJsonArray{background.r, background.g, background.b};
    return o;
}

Scene Scene::fromJson(const QJsonObject& o, QStringList* unknownKeys) {
    Scene s;
    for (const QString& key : o.keys())
        if (!KnownKeys.contains(key) && unknownKeys)
            unknownKeys->append(key);
    if (o.contains("volume")) {
        if (!o["volume"].isString() || o["volume"].toString().isEmpty())
            fail("\"volume\" must be a non-empty string");
        s.volume = o["volume"].toString();
    }
    if (o.contains("series") && !o["series"].isNull()) {
        // A UID as the loader names series: digits and dots, a ":N" part of a split one.
        static const QRegularExpression uid(QStringLiteral("^[0-9.]{1,64}(:[0-9]{1,6})?$"));
        if (!o["series"].isString() || !uid.match(o["series"].toString()).hasMatch())
            fail("\"series\" must be a DICOM series UID (digits and dots, at most 64, or UID:N)");
        s.series = o["series"].toString();
    }
    if (o.contains("viewport")) {
        if (!o["viewport"].isArray() || o["viewport"].toArray().size() != 2)
            fail("\"viewport\" must be [width, height]");
        s.viewportWidth = wholeInRange(o["viewport"].toArray()[0], "viewport[0]", 1, SceneLimits::MaxViewport);
        s.viewportHeight = wholeInRange(o["viewport"].toArray()[1], "viewport[1]", 1, SceneLimits::MaxViewport);
    }
    if (o.contains("camera") && !o["camera"].isNull())
        s.camera = parseCamera(o["camera"]);
    if (o.contains("tf"))
        s.tf = parseTf(o["tf"], "tf");
    if (o.contains("shading"))
        s.shading = shadingFromJson(o["shading"], "shading", unknownKeys);
    if (o.contains("lens_tf") && !o["lens_tf"].isNull())
        s.lensTf = parseTf(o["lens_tf"], "lens_tf");
    if (o.contains("lens_shading") && !o["lens_shading"].isNull())
        s.lensShading = shadingFromJson(o["lens_shading"], "lens_shading", unknownKeys);
    if (o.contains("classification")) {
        const auto c = classificationFromName(o["classification"].toString());
        if (!c)
            fail("\"classification\" must be \"preintegrated\" or \"post\"");
        s.classification = *c;
    }
    if (o.contains("blend"))
        s.blend = parseBlend(o["blend"], "blend");
    if (o.contains("lens_blend") && !o["lens_blend"].isNull())
        s.lensBlend = parseBlend(o["lens_blend"], "lens_blend");
    if (o.contains("crop") && !o["crop"].isNull())
        s.cuts.crop = parseCrop(o["crop"]);
    if (o.contains("clip_planes") && !o["clip_planes"].isNull())
        s.cuts.clipPlanes = parseClipPlanes(o["clip_planes"]);
    if (o.contains("roi") && !o["roi"].isNull()) {
        if (!o["roi"].isArray() || o["roi"].toArray().size() != 4)
            fail("\"roi\" must be four whole numbers [x, y, width, height]");
        const QJsonArray r = o["roi"].toArray();
        const int limit = SceneLimits::MaxViewport;
        s.roi = PixelRect{wholeInRange(r[0], "roi[0]", -limit, limit), wholeInRange(r[1], "roi[1]", -limit, limit),
                          wholeInRange(r[2], "roi[2]", 0, limit), wholeInRange(r[3], "roi[3]", 0, limit)};
    }
    if (o.contains("oversampling")) {
        if (!o["oversampling"].isObject())
            fail("\"oversampling\" must be an object");
        const QJsonObject os = o["oversampling"].toObject();
        if (os.contains("rays_per_pixel")) {
            const double rpp = number(os["rays_per_pixel"], "oversampling.rays_per_pixel");
            if (rpp != 1 && rpp != 4 && rpp != 16 && rpp != 64)
                outOfRange("oversampling.rays_per_pixel", rpp, "1, 4, 16 or 64");
            s.raysPerPixel = int(rpp);
        }
        if (os.contains("step_factor"))
            s.stepFactor = wholeInRange(os["step_factor"], "oversampling.step_factor", 1, SceneLimits::MaxStepFactor);
    }
    if (o.contains("ray_jitter")) {
        if (!o["ray_jitter"].isBool())
            fail("\"ray_jitter\" must be true or false");
        s.rayJitter = o["ray_jitter"].toBool();
    }
    if (o.contains("mode")) {
        const auto m = renderModeFromName(o["mode"].toString());
        if (!m)
            fail("\"mode\" must be \"hybrid\", \"cpu\" or \"gpu\"");
        s.mode = *m;
    }
    if (o.contains("sample_distance") && !o["sample_distance"].isNull())
        s.sampleDistance = inRange(o["sample_distance"], "sample_distance", SceneLimits::MinLengthMm,
                                   SceneLimits::MaxCoordinateMm, " mm");
    if (o.contains("opacity_unit_distance"))
        s.opacityUnitDistance = inRange(o["opacity_unit_distance"], "opacity_unit_distance",
                                        SceneLimits::MinLengthMm, SceneLimits::MaxCoordinateMm, " mm");
    if (o.contains("vram_budget_mib") && !o["vram_budget_mib"].isNull())
        s.vramBudgetMiB = inRange(o["vram_budget_mib"], "vram_budget_mib", SceneLimits::MinVramBudgetMiB,
                                  SceneLimits::MaxVramBudgetMiB, " MiB");
    if (o.contains("memory_budget_mib") && !o["memory_budget_mib"].isNull())
        s.memoryBudgetMiB = inRange(o["memory_budget_mib"], "memory_budget_mib", SceneLimits::MinMemoryBudgetMiB,
                                    SceneLimits::MaxMemoryBudgetMiB, " MiB");
    if (o.contains("background")) {
        const auto c = numbers(o["background"], 3, "background");
        for (double v : c)
            if (v < 0 || v > 1)
                outOfRange("background", v, "a colour in 0..1");
        s.background = {c[0], c[1], c[2]};
    }
    return s;
}

Scene Scene::load(const QString& path, QStringList* unknownKeys) {
    // A FIFO or a device says size 0 and then never ends: regular files only,
    // and never more read than the limit allows.
    if (!QFileInfo(path).isFile())
        fail(QStringLiteral("scene file %1 is not a regular file").arg(path));
    QFile file(path);
    if (!file.open(QIODevice::ReadOnly))
        fail(QStringLiteral("cannot open scene file %1: %2").arg(path, file.errorString()));
    Scene s = fromBytes(file.read(SceneLimits::MaxSceneBytes + 1), QStringLiteral("scene file ") + path, unknownKeys);
    if (!s.volume.startsWith("phantom:") && QFileInfo(s.volume).isRelative())
        s.volume = QFileInfo(path).absoluteDir().filePath(s.volume);
    return s;
}

Scene Scene::fromBytes(const QByteArray& bytes, const QString& name, QStringList* unknownKeys) {
    if (bytes.size() > SceneLimits::MaxSceneBytes)
        fail(QStringLiteral("%1 is larger than 16 MiB").arg(name));
    if (jsonValuesAtLeast(bytes, SceneLimits::MaxSceneJsonValues))
        fail(QStringLiteral("%1 holds more than %2 JSON values (a scene of the largest transfer functions holds "
                            "under 70000)")
                 .arg(name)
                 .arg(SceneLimits::MaxSceneJsonValues));
    QJsonParseError error{};
    const QJsonDocument doc = QJsonDocument::fromJson(bytes, &error);
    if (error.error != QJsonParseError::NoError)
        fail(QStringLiteral("%1 is not valid JSON at offset %2: %3").arg(name).arg(error.offset).arg(error.errorString()));
    if (!doc.isObject())
        fail(QStringLiteral("%1 must hold a JSON object").arg(name));
    return fromJson(doc.object(), unknownKeys);
}

bool cameraWithinSceneLimits(const Camera& c) {
    try {
        for (Vec3 p : {c.position, c.focalPoint, c.viewUp})
            for (double v : {p.x, p.y, p.z})
                if (!(std::abs(v) <= SceneLimits::MaxCoordinateMm))
                    return false;
        checkCameraFrame(c);
    } catch (const SceneError&) {
        return false;
    }
    return c.viewAngle >= SceneLimits::MinViewAngle && c.viewAngle <= SceneLimits::MaxViewAngle &&
           c.parallelScale >= SceneLimits::MinLengthMm && c.parallelScale <= SceneLimits::MaxCoordinateMm;
}

SampleDistanceRange sampleDistanceRange(const Volume& volume) {
    const double finest = std::min({volume.spacing.x, volume.spacing.y, volume.spacing.z});
    double bounds[6];
    volume.bounds(bounds);
    const double diagonal = norm(Vec3{bounds[1] - bounds[0], bounds[3] - bounds[2], bounds[5] - bounds[4]});
    const double lo = finest / SceneLimits::SamplesPerFinestVoxel;
    return {lo, std::max(lo, diagonal)};
}

void checkSceneForVolume(const Scene& scene, const Volume& volume) {
    if (!scene.sampleDistance)
        return;
    const SampleDistanceRange range = sampleDistanceRange(volume);
    const double d = *scene.sampleDistance;
    if (!(d >= range.lo && d <= range.hi))
        outOfRange("sample_distance", d,
                   QStringLiteral("from %1 to %2 mm for this volume (a %3th of its finest voxel spacing to its "
                                  "diagonal)")
                       .arg(shown(range.lo), shown(range.hi))
                       .arg(SceneLimits::SamplesPerFinestVoxel));
}

void Scene::save(const QString& path) const {
    if (const QString error = writeFileAtomically(path, QJsonDocument(toJson()).toJson(QJsonDocument::Indented));
        !error.isEmpty())
        fail(QStringLiteral("the scene was not saved: %1").arg(error));
}

} // namespace fovea
