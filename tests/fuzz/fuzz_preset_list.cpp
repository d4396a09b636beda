// A volume-rendering preset list (the built-in file, a user's list, an
// imported one): every entry parses or is skipped with a reason, and what
// is accepted survives its own round trip.
#include "FuzzSupport.h"
#include "VolumeRenderingPresets.h"

#include <QJsonDocument>
#include <cstdio>
#include <cstdlib>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace fovea;
    if (size > fuzz::MaxInputBytes)
        return 0;
    const QJsonDocument doc = QJsonDocument::fromJson(
        QByteArray::fromRawData(reinterpret_cast<const char*>(data), qsizetype(size)));
    if (!doc.isArray() || doc.array().size() > UserPresets::MaxPresets)
        return 0;
    QStringList skipped;
    const QList<VolumeRenderingPreset> presets = parseVolumeRenderingPresets(doc.array(), &skipped);
    if (presets.size() + skipped.size() != doc.array().size()) {
        std::fprintf(stderr, "an entry was neither kept nor skipped\n");
        std::abort();
    }
    QStringList again;
    const QList<VolumeRenderingPreset> back =
        parseVolumeRenderingPresets(volumeRenderingPresetsToJson(presets), &again);
    bool same = again.isEmpty() && back.size() == presets.size();
    for (qsizetype i = 0; same && i < back.size(); ++i)
        same = back[i].name == presets[i].name && back[i].modality == presets[i].modality &&
               back[i].tf == presets[i].tf && back[i].blend == presets[i].blend &&
               back[i].shaded == presets[i].shaded && back[i].isDefault == presets[i].isDefault;
    if (!same) {
        std::fprintf(stderr, "a preset list did not survive its own round trip\n");
        std::abort();
    }
    return 0;
}
