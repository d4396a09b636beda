// `fovea info PATH [--series UID]`: the series found at PATH and the one
// loaded, as one JSON object on stdout (DESIGN.md, "Command line").
#include "CommandLine.h"
#include "Commands.h"

#include "DicomLoader.h"
#include "VolumeFileReader.h"

#include <QFileInfo>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>

#include <cstdio>

namespace fovea {
namespace {

QJsonArray jsonArray(Vec3 v) { return {v.x, v.y, v.z}; }
QJsonArray jsonDims(Dims d) { return {qint64(d.x), qint64(d.y), qint64(d.z)}; }

QJsonArray jsonDirection(const Mat3& m) {
    QJsonArray a;
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
            a.append(m.m[r][c]);
    return a;
}

QJsonArray jsonStrings(const std::vector<std::string>& strings) {
    QJsonArray a;
    for (const std::string& s : strings)
        a.append(QString::fromStdString(s));
    return a;
}

QJsonObject geometryJson(Dims dims, Vec3 spacing, Vec3 origin, const Mat3& direction) {
    return {{"dims", jsonDims(dims)},
            {"spacing", jsonArray(spacing)},
            {"origin", jsonArray(origin)},
            {"direction", jsonDirection(direction)}};
}

QJsonObject seriesJson(const DicomSeries& s) {
    QJsonObject o = geometryJson(s.geometry.dims, s.geometry.spacing, s.geometry.origin, s.geometry.direction);
    o["uid"] = QString::fromStdString(s.uid);
    o["modality"] = QString::fromStdString(s.modality);
    o["description"] = QString::fromStdString(s.description);
    o["files"] = qint64(s.files.size());
    o["warnings"] = jsonStrings(s.warnings);
    return o;
}

// min, max and mean of the mapped values, in one pass over the stored ones.
QJsonObject loadedJson(const std::string& uid, const Volume& v, const std::vector<std::string>& warnings) {
    QJsonObject o = geometryJson(v.dims(), v.spacing, v.origin, v.direction);
    int lo = 32767, hi = -32768;
    long double sum = 0;
    const int16_t* voxels = v.data();
    for (int64_t i = 0; i < v.voxelCount(); ++i) {
        lo = std::min<int>(lo, voxels[i]);
        hi = std::max<int>(hi, voxels[i]);
        sum += voxels[i];
    }
    const double meanStored = v.voxelCount() > 0 ? double(sum / static_cast<long double>(v.voxelCount())) : 0.0;
    const double a = v.valueMap.toValue(lo), b = v.valueMap.toValue(hi);
    o["uid"] = QString::fromStdString(uid);
    o["min"] = std::min(a, b);
    o["max"] = std::max(a, b);
    o["mean"] = v.valueMap.toValue(meanStored);
    o["warnings"] = jsonStrings(warnings);
    return o;
}

struct InfoResult {
    QJsonObject json{{"series", QJsonArray()}, {"skipped", QJsonArray()}, {"loaded", QJsonValue()}};
    QString error; // set when nothing loaded
};

InfoResult describeVolumeFile(const QString& path) {
    InfoResult r;
    try {
        const VolumeFile file = readVolumeFile(path.toStdString());
        const Volume& v = file.volume;
        QJsonObject series = geometryJson(v.dims(), v.spacing, v.origin, v.direction);
        series["uid"] = QFileInfo(path).fileName();
        series["modality"] = "";
        series["description"] = "";
        series["files"] = 1;
        series["warnings"] = jsonStrings(file.warnings);
        r.json["series"] = QJsonArray{series};
        r.json["loaded"] = loadedJson(QFileInfo(path).fileName().toStdString(), v, file.warnings);
    } catch (const InputError& e) {
        r.json["skipped"] = QJsonArray{QJsonObject{{"path", path}, {"reason", QString::fromUtf8(e.what())}}};
        r.error = QString::fromUtf8(e.what());
    }
    return r;
}

InfoResult describeDicom(const QString& path, const QString& uid) {
    InfoResult r;
    const DicomScan scan = scanDicom(path.toStdString());
    QJsonArray series, skipped;
    for (const DicomSeries& s : scan.series)
        series.append(seriesJson(s));
    for (const SkippedFile& s : scan.skipped)
        skipped.append(QJsonObject{{"path", QString::fromStdString(s.path)}, {"reason", QString::fromStdString(s.reason)}});
    r.json["series"] = series;
    r.json["skipped"] = skipped;
    const DicomSeries* chosen = chooseSeries(scan, uid.toStdString());
    if (!chosen) {
        r.error = QString::fromStdString(nothingLoadableMessage(path.toStdString(), scan, uid.toStdString()));
        return r;
    }
    try {
        const DicomVolume loaded = loadDicomSeries(*chosen);
        r.json["loaded"] = loadedJson(loaded.seriesUid, loaded.volume, loaded.warnings);
    } catch (const InputError& e) {
        r.error = QString::fromUtf8(e.what());
    }
    return r;
}

} // namespace

int runInfoCommand(const QStringList& args) {
    QCommandLineParser parser;
    parser.setApplicationDescription("Describe the image series found at PATH as JSON.");
    parser.addPositionalArgument("path", "DICOM file, folder or DICOMDIR; NRRD, MHA or NIfTI file.");
    parser.addOption({"series", "Load this series.", "UID"});
    if (const int code = parseSubcommand(parser, "info", args, 1); code >= 0)
        return code;
    const QString path = parser.positionalArguments().front();
    InfoResult result;
    if (!QFileInfo::exists(path)) {
        result.error = path + ": no such file or folder";
    } else {
        try {
            result = QFileInfo(path).isFile() && isVolumeFileName(path.toStdString())
                         ? describeVolumeFile(path)
                         : describeDicom(path, parser.value("series"));
        } catch (const std::exception& e) {
            result.error = path + ": " + QString::fromUtf8(e.what());
        } catch (...) {
            result.error = path + ": could not be read (an unknown error)";
        }
    }
    std::fputs(QJsonDocument(result.json).toJson(QJsonDocument::Indented).constData(), stdout);
    std::fflush(stdout);
    if (!result.error.isEmpty()) {
        printError("info", result.error.simplified()); // one line, whatever the library said
        return ExitBadInput;
    }
    return ExitOk;
}

} // namespace fovea
