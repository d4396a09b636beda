// Issue 17's benchmark: the local index against the loader's header scan,
// and retrieval from a real Orthanc on 127.0.0.1 against DCMTK's own tools.
//   bench_pacs [--size tiny|cenovix|vhf] [--runs N] [--out FILE.csv]
// A phantom is written as an uncompressed CT series (vhf: 1734 files, 911
// MB) and given to Orthanc over REST. Then, interleaved run by run:
//   index: scanDicom (the loader's header-only scan) | StudyIndex::rescan into
//          a fresh database | the same rescan again (nothing changed)
//   retrieve: Fovea's C-GET | getscu | Fovea's C-MOVE | movescu |
//             Fovea's WADO-RS (Orthanc's DICOMweb plugin) | curl fetching
//             the same WADO-RS answer into one file, unparsed
// and one JSON object with medians, throughputs and the ratios the issues
// ask for (index / scan < 2, Fovea / DCMTK >= 0.8, WADO-RS against C-GET).
#include "DicomScan.h"
#include "DicomWriter.h"
#include "Median.h"
#include "OrthancPeer.h"
#include "PacsClient.h"
#include "Phantom.h"
#include "StudyIndex.h"

#include <QCommandLineParser>
#include <QCoreApplication>
#include <QDir>
#include <QElapsedTimer>
#include <QFile>
#include <QJsonDocument>
#include <QJsonObject>
#include <QProcess>
#include <QStandardPaths>
#include <QTemporaryDir>
#include <QTextStream>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <vector>

using namespace fovea;

namespace {

double timedMs(const std::function<void()>& work) {
    QElapsedTimer t;
    t.start();
    work();
    return double(t.nsecsElapsed()) * 1e-6;
}

qint64 folderBytes(const QString& dir) {
    qint64 bytes = 0;
    for (const QFileInfo& f : QDir(dir).entryInfoList(QDir::Files))
        bytes += f.size();
    return bytes;
}

int filesIn(const QString& dir) {
    return int(QDir(dir).entryList(QDir::Files).size());
}

// A DCMTK tool run to completion; false (and its output) when it failed.
bool runTool(const QString& tool, const QStringList& args, QString* output) {
    QProcess p;
    QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
    env.insert("TCP_NODELAY", "1"); // the socket option Fovea's retrieves use
    p.setProcessEnvironment(env);
    p.setProcessChannelMode(QProcess::MergedChannels);
    p.start(tool, args);
    const bool ok =
        p.waitForFinished(600000) && p.exitStatus() == QProcess::NormalExit && p.exitCode() == 0;
    *output = QString::fromLocal8Bit(p.readAll().right(500));
    return ok;
}

} // namespace

int main(int argc, char** argv) {
    QCoreApplication app(argc, argv);
    QCommandLineParser parser;
    parser.addHelpOption();
    parser.addOptions({{"size", "Phantom: tiny, cenovix or vhf.", "NAME", "vhf"},
                       {"runs", "Runs of each contender (interleaved).", "N", "3"},
                       {"out", "CSV of every run.", "FILE", "pacs.csv"},
                       {"index-only", "Only the index against the header scan (no Orthanc)."}});
    parser.process(app);
    const auto size = phantomSizeFromName(parser.value("size").toStdString());
    const int runs = std::max(1, parser.value("runs").toInt());
    if (!size) {
        std::fprintf(stderr, "bench_pacs: --size is tiny, cenovix or vhf\n");
        return 1;
    }
    const QString getscu = QStandardPaths::findExecutable("getscu"),
                  movescu = QStandardPaths::findExecutable("movescu");
    if (getscu.isEmpty() || movescu.isEmpty()) {
        std::fprintf(stderr, "bench_pacs: DCMTK's getscu and movescu are needed (Debian: dcmtk)\n");
        return 1;
    }
    QTemporaryDir work;
    const QString series = work.filePath("series");
    DicomWriteOptions options;
    options.studyUid = "1.2.826.0.1.3680043.10.1000.17";
    const std::vector<std::string> files =
        writeDicomSeries(makePhantom(*size), series.toStdString(), options);
    const qint64 bytes = folderBytes(series);
    std::fprintf(stderr, "bench_pacs: %zu files, %.0f MB written\n", files.size(),
                 double(bytes) / 1e6);

    const bool indexOnly = parser.isSet("index-only");
    const uint16_t movePort = test::freePort();
    test::OrthancPeer peer("FOVEA", movePort);
    peer.enableDicomWeb();
    const QString curl = QStandardPaths::findExecutable("curl");
    QString error;
    if (!indexOnly && !peer.start(&error)) {
        std::fprintf(stderr, "bench_pacs: %s\n", qPrintable(error));
        return 1;
    }
    PacsNode node, web;
    const PacsSettings settings;
    QString seriesUid, port;
    const QString studyUid = QString::fromStdString(options.studyUid);
    if (!indexOnly) {
        for (const std::string& f : files)
            if (!peer.upload(QString::fromStdString(f))) {
                std::fprintf(stderr, "bench_pacs: Orthanc refused %s\n", f.c_str());
                return 1;
            }
        node = *parsePacsNode(peer.node().toStdString());
        web = *parsePacsNode(peer.webNode().toStdString());
        const auto found =
            find(node, settings, QueryLevel::Series, QueryFilter{"", "", options.studyUid, "", ""});
        if (found.size() != 1) {
            std::fprintf(stderr, "bench_pacs: Orthanc holds %zu series, not 1\n", found.size());
            return 1;
        }
        seriesUid = QString::fromStdString(found.front().at("SeriesInstanceUID"));
        port = QString::number(peer.dicomPort());
    }
    const QStringList keys{"-k", "QueryRetrieveLevel=SERIES",
                           "-k", "StudyInstanceUID=" + studyUid,
                           "-k", "SeriesInstanceUID=" + seriesUid};

    std::map<QString, std::vector<double>> ms;
    QFile csv(parser.value("out"));
    if (!csv.open(QIODevice::WriteOnly | QIODevice::Text)) {
        std::fprintf(stderr, "bench_pacs: cannot write %s\n", qPrintable(parser.value("out")));
        return 1;
    }
    QTextStream out(&csv);
    out << "run,contender,ms,files,mb_per_s\n";
    auto record = [&](int run, const QString& name, double t, int count) {
        ms[name].push_back(t);
        out << run << ',' << name << ',' << t << ',' << count << ','
            << double(bytes) / 1e6 / (t / 1000.0) << '\n';
        std::fprintf(stderr, "bench_pacs: run %d %s %.0f ms (%d files)\n", run, qPrintable(name), t,
                     count);
    };
    for (int run = 0; run < runs; ++run) {
        int scanned = 0;
        const double scanMs = timedMs(
            [&] { scanned = int(scanDicom(series.toStdString()).series.front().files.size()); });
        record(run, "loader-header-scan", scanMs, scanned);
        const QString db = work.filePath(QString("index-%1.sqlite").arg(run));
        RescanReport first, again;
        {
            StudyIndex index(db);
            index.addFolder(series);
            const double freshMs = timedMs([&] { first = index.rescan(series); });
            record(run, "index-fresh", freshMs, first.headersRead);
            const double againMs = timedMs([&] { again = index.rescan(series); });
            record(run, "index-unchanged", againMs, again.unchanged);
        }
        if (indexOnly)
            continue;
        auto retrieve = [&](const QString& name, const std::function<bool(const QString&)>& fetch,
                            bool oneFile = false) {
            const QString dir = work.filePath("out-" + name);
            QDir(dir).removeRecursively();
            QDir().mkpath(dir);
            bool ok = false;
            const double t = timedMs([&] { ok = fetch(dir); }); // before filesIn(dir) below
            if (!ok || filesIn(dir) != (oneFile ? 1 : int(files.size())))
                std::fprintf(stderr, "bench_pacs: %s got %d of %zu files\n", qPrintable(name),
                             filesIn(dir), files.size());
            record(run, name, t, oneFile ? int(files.size()) : filesIn(dir));
            QDir(dir).removeRecursively();
        };
        retrieve("fovea-wado", [&](const QString& dir) {
            return getImages(web, settings,
                             {studyUid.toStdString(), seriesUid.toStdString(), dir.toStdString()})
                       .received > 0;
        });
        if (!curl.isEmpty())
            retrieve(
                "curl-wado",
                [&](const QString& dir) {
                    QString log;
                    const bool ok = runTool(
                        curl,
                        {"-sf", "-H", "Accept: multipart/related; type=\"application/dicom\"; transfer-syntax=*",
                         "-o", dir + "/answer.multipart",
                         peer.webNode().mid(QString("dicomweb+").size()) + "/studies/" + studyUid +
                             "/series/" + seriesUid},
                        &log);
                    if (!ok)
                        std::fprintf(stderr, "curl: %s\n", qPrintable(log));
                    return ok;
                },
                true);
        retrieve("fovea-get", [&](const QString& dir) {
            return getImages(node, settings,
                             {studyUid.toStdString(), seriesUid.toStdString(), dir.toStdString()})
                       .received > 0;
        });
        retrieve("dcmtk-getscu", [&](const QString& dir) {
            QString log;
            const bool ok =
                runTool(getscu,
                        QStringList{"-S", "-aet", "FOVEA", "-aec", "ORTHANC", "-od", dir} + keys +
                            QStringList{"127.0.0.1", port},
                        &log);
            if (!ok)
                std::fprintf(stderr, "getscu: %s\n", qPrintable(log));
            return ok;
        });
        retrieve("fovea-move", [&](const QString& dir) {
            return moveImages(node, settings,
                              {studyUid.toStdString(), seriesUid.toStdString(), dir.toStdString()},
                              movePort)
                       .received > 0;
        });
        retrieve("dcmtk-movescu", [&](const QString& dir) {
            QString log;
            const bool ok =
                runTool(movescu,
                        QStringList{"-S", "-aet", "FOVEA", "-aem", "FOVEA", "-aec", "ORTHANC",
                                    "--port", QString::number(movePort), "-od", dir} +
                            keys + QStringList{"127.0.0.1", port},
                        &log);
            if (!ok)
                std::fprintf(stderr, "movescu: %s\n", qPrintable(log));
            return ok;
        });
    }
    auto med = [&](const char* name) { return ms[name].empty() ? std::nan("") : median(ms[name]); };
    const double mb = double(bytes) / 1e6;
    const QJsonObject result{
        {"files", int(files.size())},
        {"mb", mb},
        {"runs", runs},
        {"loader_header_scan_ms", med("loader-header-scan")},
        {"index_fresh_ms", med("index-fresh")},
        {"index_unchanged_ms", med("index-unchanged")},
        {"index_over_scan", med("index-fresh") / med("loader-header-scan")},
        {"fovea_get_mb_s", mb / (med("fovea-get") / 1000)},
        {"getscu_mb_s", mb / (med("dcmtk-getscu") / 1000)},
        {"fovea_move_mb_s", mb / (med("fovea-move") / 1000)},
        {"movescu_mb_s", mb / (med("dcmtk-movescu") / 1000)},
        {"get_ratio", med("dcmtk-getscu") / med("fovea-get")},
        {"fovea_wado_mb_s", mb / (med("fovea-wado") / 1000)},
        {"curl_wado_mb_s", mb / (med("curl-wado") / 1000)},
        {"wado_over_get", med("fovea-get") / med("fovea-wado")},
        {"wado_over_curl", med("curl-wado") / med("fovea-wado")},
        {"move_ratio", med("dcmtk-movescu") / med("fovea-move")},
    };
    std::printf("%s\n", QJsonDocument(result).toJson(QJsonDocument::Compact).constData());
    return 0;
}
