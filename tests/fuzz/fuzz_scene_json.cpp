// The scene file: JSON parse, every key's type and range, the checks that
// need the volume (sample distance), and the round trip a saved scene
// makes: whatever is accepted must save and load back to the same scene.
#include "FuzzSupport.h"
#include "Scene.h"

#include <QJsonDocument>
#include <QJsonObject>

#include <cstdio>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace fovea;
    if (size > fuzz::MaxInputBytes)
        return 0;
    Scene scene;
    try {
        QStringList unknown;
        scene = Scene::fromBytes(QByteArray::fromRawData(reinterpret_cast<const char*>(data), qsizetype(size)),
                                 QStringLiteral("scene"), &unknown);
    } catch (const SceneError&) {
        return 0;
    }
    static const Volume volume = [] {
        Volume v(Dims{8, 8, 8});
        std::fill(v.data(), v.data() + v.voxelCount(), int16_t(0));
        v.spacing = {0.5, 0.5, 2.0};
        return v;
    }();
    try {
        checkSceneForVolume(scene, volume);
    } catch (const SceneError&) {
    }
    if (!(Scene::fromJson(scene.toJson()) == scene)) {
        std::fprintf(stderr, "a scene did not survive its own round trip\n");
        std::abort();
    }
    return 0;
}
