// `fovea pacs echo|find|get NODE ...`: Fovea's DICOM network client from
// the command line, for scripts and tests (DESIGN.md, "Command line").
#include "AtomicFile.h"
#include "CommandLine.h"
#include "Commands.h"
#include "PacsClient.h"

#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <cstdio>

namespace fovea {
namespace {

QJsonObject recordJson(const DicomRecord& record) {
    QJsonObject o;
    for (const auto& [keyword, value] : record)
        o[QString::fromStdString(keyword)] = QString::fromStdString(value);
    return o;
}

void printJson(const QJsonDocument& doc) {
    std::fputs(doc.toJson(QJsonDocument::Compact).constData(), stdout);
    std::fputc('\n', stdout);
}

struct PacsArgs {
    QString action;
    PacsNode node;
    PacsSettings settings;
};

int runFind(const QCommandLineParser& parser, const PacsArgs& a) {
    const auto level = queryLevelFromName(parser.value("level").toStdString());
    if (!level) {
        printError("pacs", "--level is patient, study or series");
        return ExitUsage;
    }
    QueryFilter filter;
    filter.patientId = parser.value("patient-id").toStdString();
    filter.patientName = parser.value("patient-name").toStdString();
    filter.studyUid = parser.value("study-uid").toStdString();
    filter.modality = parser.value("modality").toStdString();
    filter.studyDate = parser.value("date").toStdString();
    QJsonArray out;
    for (const DicomRecord& r : find(a.node, a.settings, *level, filter))
        out.append(recordJson(r));
    printJson(QJsonDocument(out));
    return ExitOk;
}

int runGet(const QCommandLineParser& parser, const PacsArgs& a) {
    RetrieveRequest request;
    request.studyUid = parser.value("study-uid").toStdString();
    request.seriesUid = parser.value("series-uid").toStdString();
    request.outDir = parser.value("out").toStdString();
    if (request.studyUid.empty() || request.outDir.empty()) {
        printError("pacs", "get needs --study-uid and --out");
        return ExitUsage;
    }
    removeStalePartFilesIn(QString::fromStdString(request.outDir)); // a killed retrieve's unfinished images
    RetrieveResult result;
    if (parser.isSet("move")) {
        bool ok = false;
        const uint port = parser.value("port").toUInt(&ok);
        if (!ok || port < 1 || port > 65535) {
            printError(
                "pacs",
                "--move needs --port P, the port Fovea's storage SCP listens on (1 to 65535)");
            return ExitUsage;
        }
        result = moveImages(a.node, a.settings, request, uint16_t(port));
    } else {
        result = getImages(a.node, a.settings, request);
    }
    printJson(QJsonDocument(QJsonObject{{"received", result.received},
                                        {"failed", result.failed},
                                        {"out", QString::fromStdString(request.outDir)}}));
    return result.received > 0 || result.failed == 0 ? ExitOk : ExitBadInput;
}

// One line per file on stderr in plain words, the summary as JSON on stdout;
// exit 0 only when every file was stored.
int runStore(const QStringList& files, const PacsArgs& a) {
    std::vector<std::string> paths;
    for (const QString& f : files)
        paths.push_back(f.toStdString());
    const StoreResult result = storeFiles(a.node, a.settings, paths);
    QJsonArray outcomes;
    for (const StoreOutcome& o : result.files) {
        if (!o.stored)
            printError("pacs", QStringLiteral("%1: %2").arg(QString::fromStdString(o.file), QString::fromStdString(o.message)));
        outcomes.append(QJsonObject{{"file", QString::fromStdString(o.file)},
                                    {"stored", o.stored},
                                    {"status", QString::fromStdString(o.message)}});
    }
    printJson(QJsonDocument(QJsonObject{{"stored", result.stored}, {"failed", result.failed}, {"files", outcomes}}));
    return result.failed == 0 ? ExitOk : ExitBadInput;
}

} // namespace

int runPacsCommand(const QStringList& args) {
    QCommandLineParser parser;
    parser.setApplicationDescription(
        "Talk to a PACS: echo (C-ECHO), find (C-FIND), get (C-GET, or C-MOVE "
        "with --move) or store FILES (C-STORE). NODE is AET@HOST:PORT, or a DICOMweb service "
        "dicomweb+http(s)://HOST:PORT/PATH (QIDO-RS, WADO-RS, STOW-RS).");
    parser.addPositionalArgument("action", "echo, find, get or store");
    parser.addPositionalArgument("node", "The PACS: AET@HOST:PORT or dicomweb+http(s)://HOST:PORT/PATH.");
    parser.addPositionalArgument("files", "store: the DICOM files to send.", "[FILES...]");
    parser.addOptions({
        {"aet", "Fovea's own (calling) AE title.", "TITLE", "FOVEA"},
        {"timeout", "Seconds to wait for the peer (connection and each message).", "S", "30"},
        {"level", "find: patient, study or series.", "LEVEL", "study"},
        {"patient-id", "find: match the patient ID (wildcards * ?).", "ID"},
        {"patient-name", "find: match the patient name (wildcards * ?).", "PATTERN"},
        {"study-uid", "find: match the study; get: the study to retrieve.", "UID"},
        {"series-uid", "get: only this series of the study.", "UID"},
        {"modality", "find: match the modality.", "MOD"},
        {"date", "find: the study date, YYYYMMDD or a range FROM-TO.", "FROM-TO"},
        {"out", "get: the folder the images land in.", "DIR"},
        {"move", "get: by C-MOVE to Fovea's own storage SCP instead of C-GET."},
        {"port", "get --move: the port Fovea's storage SCP listens on.", "P"},
        {"user", "DICOMweb: the user for HTTP basic authentication.", "NAME"},
        {"password-file", "DICOMweb: the file holding that user's password (never the password itself).", "FILE"},
        {"token-file", "DICOMweb: the file holding a bearer token.", "FILE"},
        {"ca-file", "DICOMweb over https: the PEM certificates of the authorities to trust.", "FILE"},
    });
    if (const int code = parseSubcommand(parser, "pacs", args, 2, true); code >= 0)
        return code;
    PacsArgs a;
    a.action = parser.positionalArguments().at(0);
    if ((a.action == "store") != (parser.positionalArguments().size() > 2)) {
        printError("pacs", a.action == "store" ? QStringLiteral("store needs the files to send")
                                               : QStringLiteral("only store takes files"));
        return ExitUsage;
    }
    std::string error;
    const auto node = parsePacsNode(parser.positionalArguments().at(1).toStdString(), &error);
    if (!node) {
        printError("pacs", QString::fromStdString(error));
        return ExitUsage;
    }
    a.node = *node;
    a.node.access = {parser.value("user").toStdString(), parser.value("password-file").toStdString(),
                     parser.value("token-file").toStdString(), parser.value("ca-file").toStdString()};
    const bool signsIn = !(a.node.access == WebAccess{});
    if (signsIn && !a.node.web) {
        printError("pacs", "--user, --password-file, --token-file and --ca-file are for a DICOMweb node");
        return ExitUsage;
    }
    if (a.node.web && parser.isSet("move")) {
        printError("pacs", "--move is DIMSE's: a DICOMweb node is retrieved by WADO-RS (leave --move out)");
        return ExitUsage;
    }
    a.settings.callingAeTitle = parser.value("aet").toStdString();
    if (!validAeTitle(a.settings.callingAeTitle)) {
        printError("pacs", "--aet: '" + parser.value("aet") + "' is no AE title");
        return ExitUsage;
    }
    bool ok = false;
    const int timeout = parser.value("timeout").toInt(&ok);
    if (!ok || timeout < 1 || timeout > 3600) {
        printError("pacs", "--timeout is 1 to 3600 seconds");
        return ExitUsage;
    }
    a.settings.connectTimeoutSeconds = std::min(timeout, 30);
    a.settings.dimseTimeoutSeconds = timeout;
    try {
        if (a.action == "echo") {
            echo(a.node, a.settings);
            printJson(QJsonDocument(
                QJsonObject{{"echo", "ok"}, {"node", QString::fromStdString(nodeName(a.node))}}));
            return ExitOk;
        }
        if (a.action == "find")
            return runFind(parser, a);
        if (a.action == "get")
            return runGet(parser, a);
        if (a.action == "store")
            return runStore(parser.positionalArguments().mid(2), a);
    } catch (const PacsError& e) {
        printError("pacs", QString::fromUtf8(e.what()));
        return ExitBadInput;
    }
    printError("pacs", "the action is echo, find, get or store, not '" + a.action + "'");
    return ExitUsage;
}

} // namespace fovea
