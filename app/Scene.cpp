#include "Scene.h"

#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QJsonArray>
#include <QJsonDocument>
#include <QSaveFile>

#include <cmath>

namespace fovea {
namespace {

const QStringList KnownKeys = {"volume", "viewport", "camera", "tf", "lens_tf", "roi", "oversampling",
                               "mode", "sample_distance", "opacity_unit_distance",
                               "vram_budget_mib", "background"};

[[noreturn]] void fail(const QString& why) { throw SceneError(why.toStdString()); }

double number(const QJsonValue& v, const QString& key) {
    if (!v.isDouble() || !std::isfinite(v.toDouble()))
        fail(QStringLiteral("\"%1\" must be a finite number").arg(key));
    return v.toDouble();
}

double positive(const QJsonValue& v, const QString& key) {
    const double d = number(v, key);
    if (!(d > 0))
        fail(QStringLiteral("\"%1\" must be positive").arg(key));
    return d;
}

int positiveInt(const QJsonValue& v, const QString& key) {
    const double d = positive(v, key);
    if (d != std::floor(d) || d > 1 << 20)
        fail(QStringLiteral("\"%1\" must be a whole number from 1 to 1048576").arg(key));
    return int(d);
}

std::vector<double> numbers(const QJsonValue& v, qsizetype count, const QString& key) {
    if (!v.isArray() || v.toArray().size() != count)
        fail(QStringLiteral("\"%1\" must be an array of %2 numbers").arg(key).arg(count));
    std::vector<double> out;
    for (const QJsonValue& e : v.toArray())
        out.push_back(number(e, key));
    return out;
}

Vec3 vec3(const QJsonValue& v, const QString& key) {
    const auto n = numbers(v, 3, key);
    return {n[0], n[1], n[2]};
}

QJsonArray toArray(Vec3 v) { return {v.x, v.y, v.z}; }

Camera parseCamera(const QJsonValue& v) {
    if (!v.isObject())
        fail("\"camera\" must be an object");
    const QJsonObject o = v.toObject();
    Camera c;
    for (const char* key : {"position", "focal_point", "view_up"})
        if (!o.contains(key))
            fail(QStringLiteral("\"camera\" needs \"%1\"").arg(key));
    c.position = vec3(o["position"], "camera.position");
    c.focalPoint = vec3(o["focal_point"], "camera.focal_point");
    c.viewUp = vec3(o["view_up"], "camera.view_up");
    if (norm(c.focalPoint - c.position) == 0)
        fail("camera position and focal point must differ");
    if (norm(cross(c.viewUp, c.focalPoint - c.position)) == 0)
        fail("camera view_up must not be parallel to the view direction");
    if (o.contains("view_angle")) {
        c.viewAngle = positive(o["view_angle"], "camera.view_angle");
        if (c.viewAngle >= 180)
            fail("\"camera.view_angle\" must be below 180 degrees");
    }
    if (o.contains("parallel")) {
        if (!o["parallel"].isBool())
            fail("\"camera.parallel\" must be true or false");
        c.parallel = o["parallel"].toBool();
    }
    if (o.contains("parallel_scale"))
        c.parallelScale = positive(o["parallel_scale"], "camera.parallel_scale");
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

QJsonObject Scene::toJson() const {
    QJsonObject o;
    o["volume"] = volume;
    o["viewport"] = QJsonArray{viewportWidth, viewportHeight};
    if (camera)
        o["camera"] = QJsonObject{{"position", toArray(camera->position)},
                                  {"focal_point", toArray(camera->focalPoint)},
                                  {"view_up", toArray(camera->viewUp)},
                                  {"view_angle", camera->viewAngle},
                                  {"parallel", camera->parallel},
                                  {"parallel_scale", camera->parallelScale}};
    o["tf"] = tf.toJson();
    o["lens_tf"] = lensTf ? lensTf->toJson() : QJsonValue(QJsonValue::Null);
    o["roi"] = roi ? QJsonValue(QJsonArray{roi->x, roi->y, roi->width, roi->height})
                   : QJsonValue(QJsonValue::Null);
    o["oversampling"] = QJsonObject{{"rays_per_pixel", raysPerPixel}, {"step_factor", stepFactor}};
    o["mode"] = renderModeName(mode);
    if (sampleDistance)
        o["sample_distance"] = *sampleDistance;
    o["opacity_unit_distance"] = opacityUnitDistance;
    o["vram_budget_mib"] = vramBudgetMiB ? QJsonValue(*vramBudgetMiB) : QJsonValue(QJsonValue::Null);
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
    if (o.contains("viewport")) {
        if (!o["viewport"].isArray() || o["viewport"].toArray().size() != 2)
            fail("\"viewport\" must be [width, height]");
        s.viewportWidth = positiveInt(o["viewport"].toArray()[0], "viewport");
        s.viewportHeight = positiveInt(o["viewport"].toArray()[1], "viewport");
        if (int64_t(s.viewportWidth) * s.viewportHeight > 64LL * 1024 * 1024)
            fail("\"viewport\" is larger than 64 megapixels");
    }
    if (o.contains("camera") && !o["camera"].isNull())
        s.camera = parseCamera(o["camera"]);
    if (o.contains("tf"))
        s.tf = parseTf(o["tf"], "tf");
    if (o.contains("lens_tf") && !o["lens_tf"].isNull())
        s.lensTf = parseTf(o["lens_tf"], "lens_tf");
    if (o.contains("roi") && !o["roi"].isNull()) {
        const auto r = numbers(o["roi"], 4, "roi");
        for (double v : r)
            if (v != std::floor(v) || std::abs(v) > 1 << 20)
                fail("\"roi\" must be four whole numbers [x, y, width, height]");
        if (r[2] < 0 || r[3] < 0)
            fail("\"roi\" width and height must not be negative");
        s.roi = PixelRect{int(r[0]), int(r[1]), int(r[2]), int(r[3])};
    }
    if (o.contains("oversampling")) {
        if (!o["oversampling"].isObject())
            fail("\"oversampling\" must be an object");
        const QJsonObject os = o["oversampling"].toObject();
        if (os.contains("rays_per_pixel")) {
            s.raysPerPixel = positiveInt(os["rays_per_pixel"], "oversampling.rays_per_pixel");
            if (s.raysPerPixel != 1 && s.raysPerPixel != 4 && s.raysPerPixel != 16 && s.raysPerPixel != 64)
                fail("\"oversampling.rays_per_pixel\" must be 1, 4, 16 or 64");
        }
        if (os.contains("step_factor")) {
            s.stepFactor = positiveInt(os["step_factor"], "oversampling.step_factor");
            if (s.stepFactor > 64)
                fail("\"oversampling.step_factor\" must be from 1 to 64");
        }
    }
    if (o.contains("mode")) {
        const auto m = renderModeFromName(o["mode"].toString());
        if (!m)
            fail("\"mode\" must be \"hybrid\", \"cpu\" or \"gpu\"");
        s.mode = *m;
    }
    if (o.contains("sample_distance") && !o["sample_distance"].isNull())
        s.sampleDistance = positive(o["sample_distance"], "sample_distance");
    if (o.contains("opacity_unit_distance"))
        s.opacityUnitDistance = positive(o["opacity_unit_distance"], "opacity_unit_distance");
    if (o.contains("vram_budget_mib") && !o["vram_budget_mib"].isNull())
        s.vramBudgetMiB = positive(o["vram_budget_mib"], "vram_budget_mib");
    if (o.contains("background")) {
        const auto c = numbers(o["background"], 3, "background");
        for (double v : c)
            if (v < 0 || v > 1)
                fail("\"background\" colours must be in 0..1");
        s.background = {c[0], c[1], c[2]};
    }
    return s;
}

Scene Scene::load(const QString& path, QStringList* unknownKeys) {
    QFile file(path);
    if (!file.open(QIODevice::ReadOnly))
        fail(QStringLiteral("cannot open scene file %1: %2").arg(path, file.errorString()));
    if (file.size() > 16 * 1024 * 1024)
        fail(QStringLiteral("scene file %1 is larger than 16 MiB").arg(path));
    QJsonParseError error{};
    const QJsonDocument doc = QJsonDocument::fromJson(file.readAll(), &error);
    if (error.error != QJsonParseError::NoError)
        fail(QStringLiteral("scene file %1 is not valid JSON at offset %2: %3")
                 .arg(path)
                 .arg(error.offset)
                 .arg(error.errorString()));
    if (!doc.isObject())
        fail(QStringLiteral("scene file %1 must hold a JSON object").arg(path));
    Scene s = fromJson(doc.object(), unknownKeys);
    if (!s.volume.startsWith("phantom:") && QFileInfo(s.volume).isRelative())
        s.volume = QFileInfo(path).absoluteDir().filePath(s.volume);
    return s;
}

void Scene::save(const QString& path) const {
    QSaveFile file(path);
    if (!file.open(QIODevice::WriteOnly))
        fail(QStringLiteral("cannot write scene file %1: %2").arg(path, file.errorString()));
    file.write(QJsonDocument(toJson()).toJson(QJsonDocument::Indented));
    if (!file.commit())
        fail(QStringLiteral("cannot write scene file %1: %2").arg(path, file.errorString()));
}

} // namespace fovea
