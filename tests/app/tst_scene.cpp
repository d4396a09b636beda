#include "CpuSceneRenderer.h"
#include "MemoryBudget.h"
#include "Scene.h"

#include <QFileInfo>
#include <QSettings>

#include <QJsonDocument>
#include <QTemporaryDir>
#include <QTest>

#include <sys/stat.h>

using namespace fovea;

class TestScene : public QObject {
    Q_OBJECT
  private slots:
    void defaultsAreDesignMd() {
        const Scene s = Scene::fromJson({});
        QCOMPARE(s.volume, QString("phantom:cenovix"));
        QCOMPARE(s.viewportWidth, 720);
        QCOMPARE(s.viewportHeight, 380);
        QVERIFY(!s.camera);
        QCOMPARE(s.tf.windowLevel(), std::optional(WindowLevel{50, 350}));
        QVERIFY(!s.lensTf && !s.roi && !s.sampleDistance && !s.vramBudgetMiB);
        QCOMPARE(s.raysPerPixel, 1);
        QCOMPARE(s.stepFactor, 1);
        QCOMPARE(s.mode, RenderMode::Hybrid);
        QCOMPARE(s.opacityUnitDistance, 1.0);
        QCOMPARE(s.background, (Rgb{0, 0, 0}));
        QCOMPARE(s.shading, Shading{}); // off, VTK's 0.1 / 0.7 / 0.2 / 10
        QVERIFY(!s.shading.enabled && !s.lensShading);
        QCOMPARE(&s.lensShadingOrPrimary(), &s.shading);
        QCOMPARE(s.classification, Classification::Post);
        QCOMPARE(s.blend, Blend::Composite);
        QVERIFY(!s.lensBlend && !s.hasLens());
        QCOMPARE(s.lensBlendOrPrimary(), Blend::Composite);
    }

    void everyKeyRoundTrips() {
        const QByteArray json = R"({
          "volume": "phantom:tiny", "series": "1.2.840.99.7:2", "viewport": [640, 480],
          "camera": {"position": [1, 2, 300], "focal_point": [1, 2, 3], "view_up": [0, 1, 0],
                     "view_angle": 25, "parallel": true, "parallel_scale": 80},
          "tf": {"opacity": [[0, 0], [500, 0.7]], "color": [[0, 1, 0, 0], [500, 1, 1, 1]]},
          "shading": {"enabled": true, "ambient": 0.2, "diffuse": 0.6, "specular": 0.4, "specular_power": 32,
                      "gradient_opacity": [[0, 0], [50, 0.5], [400, 1]]},
          "lens_tf": {"window": {"level": 400, "width": 1000}},
          "lens_shading": {"enabled": false},
          "classification": "preintegrated", "blend": "minip", "lens_blend": "mip",
          "crop": [-50, 50.5, -20, 30, 0, 0],
          "clip_planes": [{"origin": [1, 2, 3], "normal": [0, 0, 2]}, {"origin": [0, 0, 0], "normal": [1, 1, 0]}],
          "roi": [10, 20, 100, 50],
          "oversampling": {"rays_per_pixel": 16, "step_factor": 2}, "ray_jitter": %1,
          "mode": "cpu", "sample_distance": 0.5, "opacity_unit_distance": 2.0,
          "vram_budget_mib": 256, "memory_budget_mib": 2048, "background": [0.1, 0.2, 0.3]})";
        const bool jitter = !Scene{}.rayJitter; // not the default, so the key is read
        const Scene s = Scene::fromJson(
            QJsonDocument::fromJson(QString::fromUtf8(json).arg(jitter ? "true" : "false").toUtf8()).object());
        QCOMPARE(s.viewportWidth, 640);
        QCOMPARE(s.rayJitter, jitter);
        QCOMPARE(s.series, QString("1.2.840.99.7:2"));
        QVERIFY(s.camera && s.camera->parallel && s.camera->parallelScale == 80);
        QCOMPARE(s.roi, std::optional(PixelRect{10, 20, 100, 50}));
        QCOMPARE(s.raysPerPixel, 16);
        QCOMPARE(s.mode, RenderMode::Cpu);
        QCOMPARE(s.vramBudgetMiB, std::optional(256.0));
        QCOMPARE(s.memoryBudgetMiB, std::optional(2048.0));
        QVERIFY(s.shading.enabled);
        QCOMPARE(s.shading.specularPower, 32.0);
        QCOMPARE(s.shading.gradientOpacity.size(), size_t(3));
        QCOMPARE(s.shading.gradientOpacity[1], (std::pair<double, double>{50, 0.5}));
        QVERIFY(s.lensShading && !s.lensShading->enabled);
        QCOMPARE(s.lensShading->diffuse, 0.7); // the keys it leaves out keep VTK's defaults
        QCOMPARE(s.classification, Classification::Preintegrated);
        QCOMPARE(s.blend, Blend::MinIp);
        QCOMPARE(s.lensBlend, std::optional(Blend::Mip));
        QVERIFY(s.cuts.crop && s.cuts.crop->hi.x == 50.5 && s.cuts.crop->lo.z == 0 && s.cuts.crop->hi.z == 0);
        QCOMPARE(s.cuts.clipPlanes.size(), size_t(2));
        QCOMPARE(s.cuts.clipPlanes[0].normal, (Vec3{0, 0, 2})); // as written: only its direction counts
        QCOMPARE(Scene::fromJson(s.toJson()), s);
        // A lens of its own mode alone is a lens: the primary TF, projected.
        const Scene mipLens = Scene::fromJson(QJsonDocument::fromJson(R"({"lens_blend": "average"})").object());
        QVERIFY(mipLens.hasLens() && !mipLens.lensTf);
        QCOMPARE(&mipLens.lensTfOrPrimary(), &mipLens.tf);
        QCOMPARE(mipLens.lensBlendOrPrimary(), Blend::Average);
    }

    void unknownKeysAreReportedAndIgnored() {
        QStringList unknown;
        const Scene s = Scene::fromJson(QJsonDocument::fromJson(R"({"colour": 1, "mode": "gpu"})").object(), &unknown);
        QCOMPARE(unknown, QStringList{"colour"});
        QStringList inShading;
        Scene::fromJson(QJsonDocument::fromJson(R"({"shading": {"shininess": 3}})").object(), &inShading);
        QCOMPARE(inShading, QStringList{"shading.shininess"});
        QCOMPARE(s.mode, RenderMode::Gpu);
    }

    void malformedScenesThrow_data() {
        QTest::addColumn<QByteArray>("json");
        QTest::newRow("viewport") << QByteArray(R"({"viewport": [0, 10]})");
        QTest::newRow("viewport huge") << QByteArray(R"({"viewport": [100000, 100000]})");
        QTest::newRow("mode") << QByteArray(R"({"mode": "fast"})");
        QTest::newRow("classification") << QByteArray(R"({"classification": "pre"})");
        QTest::newRow("classification type") << QByteArray(R"({"classification": 1})");
        QTest::newRow("blend") << QByteArray(R"({"blend": "max"})");
        QTest::newRow("blend type") << QByteArray(R"({"blend": 1})");
        QTest::newRow("lens blend") << QByteArray(R"({"lens_blend": "MIP"})");
        QTest::newRow("crop short") << QByteArray(R"({"crop": [0, 1, 0, 1, 0]})");
        QTest::newRow("crop inverted") << QByteArray(R"({"crop": [0, 1, 5, 4, 0, 1]})");
        QTest::newRow("crop huge") << QByteArray(R"({"crop": [0, 1e9, 0, 1, 0, 1]})");
        QTest::newRow("crop text") << QByteArray(R"({"crop": [0, "1", 0, 1, 0, 1]})");
        QTest::newRow("clip not a list") << QByteArray(R"({"clip_planes": {"origin": [0, 0, 0]}})");
        QTest::newRow("clip zero normal") << QByteArray(R"({"clip_planes": [{"origin": [0, 0, 0], "normal": [0, 0, 0]}]})");
        QTest::newRow("clip no origin") << QByteArray(R"({"clip_planes": [{"normal": [0, 0, 1]}]})");
        QTest::newRow("clip seven") << QByteArray(R"({"clip_planes": [{"origin":[0,0,0],"normal":[0,0,1]},{"origin":[0,0,0],"normal":[0,0,1]},{"origin":[0,0,0],"normal":[0,0,1]},{"origin":[0,0,0],"normal":[0,0,1]},{"origin":[0,0,0],"normal":[0,0,1]},{"origin":[0,0,0],"normal":[0,0,1]},{"origin":[0,0,0],"normal":[0,0,1]}]})");
        QTest::newRow("rays") << QByteArray(R"({"oversampling": {"rays_per_pixel": 3}})");
        QTest::newRow("ray jitter type") << QByteArray(R"({"ray_jitter": 1})");
        QTest::newRow("camera") << QByteArray(R"({"camera": {"position": [0, 0, 1]}})");
        QTest::newRow("camera same") << QByteArray(R"({"camera": {"position": [1,1,1], "focal_point": [1,1,1], "view_up": [0,1,0]}})");
        QTest::newRow("tf") << QByteArray(R"({"tf": 3})");
        QTest::newRow("sample distance") << QByteArray(R"({"sample_distance": -1})");
        QTest::newRow("background") << QByteArray(R"({"background": [2, 0, 0]})");
        QTest::newRow("roi") << QByteArray(R"({"roi": [0, 0, -5, 5]})");
        QTest::newRow("volume") << QByteArray(R"({"volume": ""})");
        QTest::newRow("series not a uid") << QByteArray(R"({"series": "../etc"})");
        QTest::newRow("series too long") << QByteArray(R"({"series": "1111111111111111111111111111111111111111111111111111111111111111.1"})");
        QTest::newRow("series type") << QByteArray(R"({"series": 7})");
        // The validation layer's ranges (docs/DESIGN.md, "Scene file").
        QTest::newRow("viewport above 16384") << QByteArray(R"({"viewport": [16385, 10]})");
        QTest::newRow("viewport fraction") << QByteArray(R"({"viewport": [100.5, 10]})");
        QTest::newRow("sample distance overflows a float") << QByteArray(R"({"sample_distance": 1e39})");
        QTest::newRow("sample distance tiny") << QByteArray(R"({"sample_distance": 1e-300})");
        QTest::newRow("vram budget below 0.01 MiB") << QByteArray(R"({"vram_budget_mib": 0.005})");
        QTest::newRow("vram budget above 1 TiB") << QByteArray(R"({"vram_budget_mib": 2e6})");
        QTest::newRow("memory budget of nothing") << QByteArray(R"({"memory_budget_mib": 0})");
        QTest::newRow("memory budget as text") << QByteArray(R"({"memory_budget_mib": "lots"})");
        QTest::newRow("camera far away") << QByteArray(
            R"({"camera": {"position": [1e200, 0, 0], "focal_point": [0, 0, 0], "view_up": [0, 0, 1]}})");
        QTest::newRow("camera points nearly equal") << QByteArray(
            R"({"camera": {"position": [1e6, 0, 0], "focal_point": [1000000.0000001, 0, 0], "view_up": [0, 0, 1]}})");
        QTest::newRow("view up along the view") << QByteArray(
            R"({"camera": {"position": [0, 0, 10], "focal_point": [0, 0, 0], "view_up": [0, 1e-12, 1]}})");
        QTest::newRow("view up zero") << QByteArray(
            R"({"camera": {"position": [0, 0, 10], "focal_point": [0, 0, 0], "view_up": [0, 0, 0]}})");
        QTest::newRow("view angle tiny") << QByteArray(
            R"({"camera": {"position": [0, 0, 10], "focal_point": [0, 0, 0], "view_up": [0, 1, 0], "view_angle": 1e-300}})");
        QTest::newRow("step factor") << QByteArray(R"({"oversampling": {"step_factor": 9}})");
        QTest::newRow("tf value overflows") << QByteArray(
            R"({"tf": {"window": {"level": 1.7e308, "width": 1.7e308}}})");
        QTest::newRow("tf point huge") << QByteArray(
            R"({"tf": {"opacity": [[1e300, 1]], "color": [[0, 1, 1, 1]]}})");
        QTest::newRow("roi huge") << QByteArray(R"({"roi": [0, 0, 1e9, 5]})");
        QTest::newRow("shading not an object") << QByteArray(R"({"shading": true})");
        QTest::newRow("shading enabled not a bool") << QByteArray(R"({"shading": {"enabled": 1}})");
        QTest::newRow("ambient above 1") << QByteArray(R"({"shading": {"ambient": 1.5}})");
        QTest::newRow("diffuse negative") << QByteArray(R"({"shading": {"diffuse": -0.1}})");
        QTest::newRow("specular power 0") << QByteArray(R"({"shading": {"specular_power": 0}})");
        QTest::newRow("specular power above 128") << QByteArray(R"({"shading": {"specular_power": 129}})");
        QTest::newRow("lens specular NaN-like") << QByteArray(R"({"lens_shading": {"specular": "x"}})");
        QTest::newRow("gradient opacity not pairs") << QByteArray(R"({"shading": {"gradient_opacity": [1, 2]}})");
        QTest::newRow("gradient opacity unordered") << QByteArray(R"({"shading": {"gradient_opacity": [[5, 0], [5, 1]]}})");
        QTest::newRow("gradient opacity factor") << QByteArray(R"({"shading": {"gradient_opacity": [[0, 1.5]]}})");
        QTest::newRow("gradient opacity negative") << QByteArray(R"({"shading": {"gradient_opacity": [[-1, 0]]}})");
        QTest::newRow("gradient opacity huge") << QByteArray(R"({"shading": {"gradient_opacity": [[1e300, 0]]}})");
    }
    void malformedScenesThrow() {
        QFETCH(QByteArray, json);
        QVERIFY_THROWS_EXCEPTION(SceneError, Scene::fromJson(QJsonDocument::fromJson(json).object()));
    }

    // A bad value is one line naming the key, the value and the range.
    void errorsNameKeyValueAndRange() {
        try {
            Scene::fromJson(QJsonDocument::fromJson(R"({"vram_budget_mib": 2e6})").object());
            QFAIL("no error");
        } catch (const SceneError& e) {
            QCOMPARE(QString(e.what()), QString("\"vram_budget_mib\" is 2e+06; it must be from 0.01 to 1.04858e+06 MiB"));
        }
        try {
            Scene::fromJson(QJsonDocument::fromJson(R"({"blend": "maximum"})").object());
            QFAIL("no error");
        } catch (const SceneError& e) {
            QCOMPARE(QString(e.what()), QString("\"blend\" must be \"composite\", \"mip\", \"minip\" or \"average\""));
        }
        try {
            Scene::fromJson(QJsonDocument::fromJson(R"({"crop": [0, 1, 5, 4, 0, 1]})").object());
            QFAIL("no error");
        } catch (const SceneError& e) {
            QCOMPARE(QString(e.what()), QString("\"crop\" y is 5 to 4: its minimum must not exceed its maximum"));
        }
        try {
            Scene::fromJson(QJsonDocument::fromJson(R"({"lens_shading": {"specular_power": 500}})").object());
            QFAIL("no error");
        } catch (const SceneError& e) {
            QCOMPARE(QString(e.what()), QString("\"lens_shading.specular_power\" is 500; it must be from 1 to 128"));
        }
    }

    // The sample distance a volume allows: a 16th of its finest spacing to
    // its diagonal; the renderer's settings are clamped into it regardless.
    void sampleDistanceIsCheckedAgainstTheVolume() {
        Volume v(Dims{11, 11, 11});
        v.spacing = {0.5, 1.0, 2.0};
        const SampleDistanceRange range = sampleDistanceRange(v);
        QCOMPARE(range.lo, 0.5 / 16);
        QCOMPARE(range.hi, norm(Vec3{5, 10, 20}));
        Scene s;
        s.sampleDistance = 1e-7;
        QVERIFY_THROWS_EXCEPTION(SceneError, checkSceneForVolume(s, v));
        QCOMPARE(sceneSettings(s, v).sampleDistance, range.lo);
        s.sampleDistance = 1000;
        QVERIFY_THROWS_EXCEPTION(SceneError, checkSceneForVolume(s, v));
        s.sampleDistance = 0.7;
        checkSceneForVolume(s, v);
        s.sampleDistance.reset();
        checkSceneForVolume(s, v);
    }

    // A FIFO (or a device) as a scene file: refused at once, never read.
    void aFifoIsRefusedNotRead() {
        QTemporaryDir dir;
        const QByteArray fifo = dir.filePath("scene.json").toLocal8Bit();
        QCOMPARE(::mkfifo(fifo.constData(), 0600), 0);
        QVERIFY_THROWS_EXCEPTION(SceneError, Scene::load(QString::fromLocal8Bit(fifo)));
        QVERIFY_THROWS_EXCEPTION(SceneError, Scene::load("/dev/zero"));
    }

    // Millions of tiny TF points in a file under 16 MiB took ~630 MiB of JSON
    // DOM before the point limit was checked; they are refused by their
    // count before the DOM is built. The largest valid scene still loads.
    void aSceneOfMillionsOfValuesIsRefusedBeforeItsDom() {
        QByteArray points = "{\"tf\": {\"color\": [[0,1,1,1]], \"opacity\": [";
        for (int i = 0; i < 2000000; ++i)
            points.append("[0,0],");
        points.append("[0,0]]}}");
        QVERIFY(points.size() < SceneLimits::MaxSceneBytes);
        try {
            Scene::fromBytes(points, QStringLiteral("scene file big.json"));
            QFAIL("accepted");
        } catch (const SceneError& e) {
            QVERIFY2(QString(e.what()).contains("more than 100000 JSON values"), e.what());
        }
        // Commas inside strings are no values.
        const QByteArray commas = "{\"volume\": \"" + QByteArray(200000, ',') + "\"}";
        QCOMPARE(Scene::fromBytes(commas, QStringLiteral("commas")).volume.size(), 200000);

        Scene largest;
        std::vector<TransferFunction::OpacityPoint> opacity;
        std::vector<TransferFunction::ColorPoint> color;
        for (int i = 0; i < 4096; ++i) {
            opacity.push_back({double(i), 0.5});
            color.push_back({double(i), {0.25, 0.5, 1.0}});
        }
        largest.tf = TransferFunction(opacity, color);
        largest.lensTf = TransferFunction(opacity, color);
        const QByteArray json = QJsonDocument(largest.toJson()).toJson(QJsonDocument::Compact);
        QCOMPARE(Scene::fromBytes(json, QStringLiteral("largest")).lensTf, largest.lensTf);
    }

    void fileRelativeVolumePaths() {
        QTemporaryDir dir;
        Scene s;
        s.volume = "ct/head.mha";
        s.save(dir.filePath("scene.json"));
        const Scene back = Scene::load(dir.filePath("scene.json"));
        QCOMPARE(back.volume, dir.filePath("ct/head.mha"));
        QFile bad(dir.filePath("bad.json"));
        QVERIFY(bad.open(QIODevice::WriteOnly));
        bad.write("{ not json");
        bad.close();
        QVERIFY_THROWS_EXCEPTION(SceneError, Scene::load(dir.filePath("bad.json")));
        QVERIFY_THROWS_EXCEPTION(SceneError, Scene::load(dir.filePath("missing.json")));
    }

    // The scene's memory_budget_mib wins; the setting counts only inside the
    // scene key's range; otherwise the default applies.
    void memoryBudgetFromSceneSettingOrDefault() {
        QTemporaryDir dir;
        QSettings::setPath(QSettings::NativeFormat, QSettings::UserScope, dir.path());
        qputenv("XDG_CACHE_HOME", dir.filePath("cache").toLocal8Bit());
        QSettings settings;
        const long long mib = 1 << 20;
        settings.setValue("memory/budgetMiB", 512);
        settings.sync();
        QCOMPARE(applyMemoryBudget(std::optional(64.0)), 64 * mib);
        QCOMPARE(applyMemoryBudget({}), 512 * mib);
        QCOMPARE(voxelStoragePolicy().memoryBudgetBytes, 512 * mib);
        QVERIFY(QFileInfo(QString::fromStdString(voxelStoragePolicy().folder)).isDir());
        for (const QVariant& bad : {QVariant(-5), QVariant(0.001), QVariant("lots"), QVariant(1e12)}) {
            settings.setValue("memory/budgetMiB", bad);
            settings.sync();
            const long long budget = applyMemoryBudget({});
            QVERIFY2(budget != 512 * mib && budget >= 256 * mib, qPrintable(bad.toString()));
        }
        setVoxelStoragePolicy({});
    }
};

QTEST_GUILESS_MAIN(TestScene)
#include "tst_scene.moc"
