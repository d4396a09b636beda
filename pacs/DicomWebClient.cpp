#include "DicomWebClient.h"

#include "DicomJson.h"
#include "MultipartReader.h"
#include "StoragePresentation.h"
#include "WebSession.h"

#include <QFile>
#include <QHttpMultiPart>
#include <QRandomGenerator>
#include <QUrlQuery>
#include <cerrno>
#include <cstring>
#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dcdeftag.h>
#include <dcmtk/dcmdata/dcmetinf.h>
#include <fcntl.h>
#include <filesystem>
#include <map>
#include <unistd.h>

namespace fovea {
namespace {

const WebSession::Headers SearchHeaders{{"Accept", "application/dicom+json"}};

// An image of a WADO-RS answer: at most this many bytes (a whole-body
// Enhanced CT is a few GiB; an answer without end is not an image).
constexpr uint64_t MaxImageBytes = uint64_t(8) << 30;

std::string statusLine(const WebReply& r) {
    return "HTTP " + std::to_string(r.status);
}

// The matching keys and return keys of a QIDO-RS search.
QByteArray searchQuery(const std::vector<std::string>& keywords,
                       const std::vector<std::pair<const char*, std::string>>& matches, int limit) {
    QUrlQuery q;
    for (const auto& [key, value] : matches)
        if (!value.empty())
            q.addQueryItem(QString::fromLatin1(key), QString::fromStdString(value));
    for (const std::string& k : keywords)
        q.addQueryItem("includefield", QString::fromStdString(k));
    q.addQueryItem("limit", QString::number(limit));
    return "?" + q.toString(QUrl::FullyEncoded).toLatin1();
}

std::vector<DicomRecord> search(WebSession& web, const QByteArray& resource,
                                const std::vector<std::string>& keywords,
                                const std::vector<std::pair<const char*, std::string>>& matches,
                                int maxAnswers) {
    // One more than allowed: a peer with more matches is told apart from one with exactly as many.
    const WebReply r =
        web.get(resource + searchQuery(keywords, matches, maxAnswers + 1), SearchHeaders);
    if (r.status == 204)
        return {};
    if (r.status != 200)
        throw PacsError(web.where() + " refused the search (" + statusLine(r) + ")");
    return recordsFromDicomJson(r.body, keywords, web.where(), maxAnswers);
}

// Patients are not a DICOMweb resource: the studies' patients, one record
// each, with their studies counted.
std::vector<DicomRecord> patientsOf(WebSession& web, const QueryFilter& f, int maxAnswers) {
    const std::vector<std::string> keys{"PatientName", "PatientID", "PatientBirthDate",
                                        "PatientSex"};
    const std::vector<DicomRecord> studies =
        search(web, "/studies", keys, {{"PatientID", f.patientId}, {"PatientName", f.patientName}},
               maxAnswers);
    std::map<std::string, DicomRecord> patients;
    std::map<std::string, int> count;
    std::vector<std::string> order;
    for (const DicomRecord& s : studies) {
        const std::string id = s.at("PatientID") + '\x01' + s.at("PatientName");
        if (patients.emplace(id, s).second)
            order.push_back(id);
        ++count[id];
    }
    std::vector<DicomRecord> records;
    for (const std::string& id : order) {
        DicomRecord r = patients[id];
        r["NumberOfPatientRelatedStudies"] = std::to_string(count[id]);
        records.push_back(std::move(r));
    }
    return records;
}

// One image of a WADO-RS answer, written as it arrives to a part file and
// renamed <SOPInstanceUID>.dcm (its meta header's) once whole.
class ImageSink {
  public:
    ImageSink(std::string dir, RetrieveResult& result) : m_dir(std::move(dir)), m_result(result) {}
    ~ImageSink() { discard(); }

    void begin() {
        discard();
        m_part = (std::filesystem::path(m_dir) / ("wado-" + std::to_string(++m_count))).string() +
                 partSuffix();
        m_fd = ::open(m_part.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
        if (m_fd < 0)
            m_error = "cannot write " + m_part + ": " + std::strerror(errno);
    }
    void data(std::string_view bytes) {
        while (m_fd >= 0 && !bytes.empty()) {
            const ssize_t n = ::write(m_fd, bytes.data(), bytes.size());
            if (n <= 0) {
                m_error = "cannot write " + m_part + ": " + std::strerror(errno);
                discard();
                return;
            }
            bytes.remove_prefix(size_t(n));
        }
    }
    // The image is whole: kept under its own name, or counted as failed.
    void end() {
        if (m_fd < 0) {
            ++m_result.failed;
            return;
        }
        // No fsync: a retrieved image is a copy of what the archive keeps, and a sync
        // each cost 60 ms here (a 1734-image series took 112 s, not 2). As for C-GET,
        // a process killed mid-series leaves the folder's incomplete marker.
        const bool written = ::close(m_fd) == 0;
        m_fd = -1;
        const std::string instance = written ? instanceOf(m_part) : std::string();
        const std::string final = (std::filesystem::path(m_dir) / (instance + ".dcm")).string();
        std::error_code ec;
        if (instance.empty() || (std::filesystem::rename(m_part, final, ec), ec)) {
            std::filesystem::remove(m_part, ec);
            ++m_result.failed;
            return;
        }
        m_part.clear();
        ++m_result.received;
        m_result.files.push_back(final);
    }
    const std::string& error() const { return m_error; }

  private:
    static std::string instanceOf(const std::string& path) {
        DcmMetaInfo meta;
        OFString uid;
        if (meta.loadFile(path.c_str()).bad() ||
            meta.findAndGetOFString(DCM_MediaStorageSOPInstanceUID, uid).bad() ||
            !isFileSafeUid(uid.c_str()))
            return {};
        return uid.c_str();
    }
    void discard() {
        if (m_fd >= 0)
            ::close(m_fd);
        m_fd = -1;
        if (!m_part.empty()) {
            std::error_code ec;
            std::filesystem::remove(m_part, ec);
            m_part.clear();
        }
    }

    std::string m_dir;
    RetrieveResult& m_result;
    std::string m_part, m_error;
    int m_fd = -1;
    int m_count = 0;
};

} // namespace

void webEcho(const PacsNode& node, const PacsSettings& settings) {
    WebSession web(node, settings);
    const WebReply r = web.get("/studies?limit=1", SearchHeaders);
    if (r.status != 200 && r.status != 204)
        throw PacsError(web.where() + " is no DICOMweb service here: a QIDO-RS search answered " +
                        statusLine(r));
    if (r.status == 200 && !r.contentType.contains("json"))
        throw PacsError(web.where() +
                        " is no DICOMweb service here: a QIDO-RS search answered with " +
                        (r.contentType.isEmpty() ? std::string("no content type")
                                                 : r.contentType.toStdString()));
    recordsFromDicomJson(r.body, {}, web.where(), 1);
}

std::vector<DicomRecord> webFind(const PacsNode& node, const PacsSettings& settings,
                                 QueryLevel level, const QueryFilter& f) {
    WebSession web(node, settings);
    if (level == QueryLevel::Patient)
        return patientsOf(web, f, settings.maxFindAnswers);
    if (level == QueryLevel::Study)
        return search(web, "/studies", returnKeys(level),
                      {{"PatientID", f.patientId},
                       {"PatientName", f.patientName},
                       {"StudyInstanceUID", f.studyUid},
                       {"StudyDate", f.studyDate},
                       {"ModalitiesInStudy", f.modality}},
                      settings.maxFindAnswers);
    return search(web, "/series", returnKeys(level),
                  {{"PatientID", f.patientId},
                   {"PatientName", f.patientName},
                   {"StudyInstanceUID", f.studyUid},
                   {"StudyDate", f.studyDate},
                   {"Modality", f.modality}},
                  settings.maxFindAnswers);
}

RetrieveResult webGet(const PacsNode& node, const PacsSettings& settings,
                      const RetrieveRequest& request, const RetrieveMonitor& monitor) {
    // The UIDs become the URL's path: digits and dots only, nothing that walks it.
    if (!isFileSafeUid(request.studyUid) || (!request.seriesUid.empty() && !isFileSafeUid(request.seriesUid)))
        throw PacsError("a WADO-RS retrieve needs UIDs of digits and dots, not '" + request.studyUid + "' / '" +
                        request.seriesUid + "'");
    WebSession web(node, settings);
    RetrieveResult result;
    ImageSink sink(request.outDir, result);
    std::unique_ptr<MultipartReader> reader;
    std::string refused;
    bool stop = false;
    // Once cancelled, the parts already read in the same chunk are dropped, not kept.
    MultipartReader::Handler handler{
        [&](const std::map<std::string, std::string>&) {
            if (!stop)
                sink.begin();
        },
        [&](std::string_view bytes) {
            if (!stop)
                sink.data(bytes);
        },
        [&] {
            if (stop)
                return;
            sink.end();
            if (monitor && !monitor({result.received, result.failed, -1}))
                stop = true;
        }};
    WebSession::Stream stream;
    stream.onHead = [&](int status, const QByteArray& type) {
        if (status < 200 || status >= 300)
            return true; // the body says why
        const auto boundary = multipartBoundary(type.toStdString());
        if (!boundary) {
            refused = "is " +
                      (type.isEmpty() ? std::string("no content type") : type.toStdString()) +
                      ", not multipart/related images";
            return false;
        }
        reader = std::make_unique<MultipartReader>(*boundary, handler, MaxImageBytes);
        return true;
    };
    stream.onData = [&](std::string_view bytes) {
        if (!reader->feed(bytes))
            refused = "sent a malformed multipart answer (" + reader->error() + ")";
        else if (!sink.error().empty())
            refused = "could not be saved: " + sink.error();
        return refused.empty() && !stop;
    };
    QByteArray resource = "/studies/" + QByteArray::fromStdString(request.studyUid);
    if (!request.seriesUid.empty())
        resource += "/series/" + QByteArray::fromStdString(request.seriesUid);
    WebReply r;
    try {
        // Identity: pixel data gain little from gzip, and Orthanc compresses whatever
        // the client says it accepts (Qt says gzip, deflate, br and zstd).
        r = web.get(resource,
                    {{"Accept", "multipart/related; type=\"application/dicom\"; transfer-syntax=*"},
                     {"Accept-Encoding", "identity"}},
                    stream);
    } catch (const PacsError& e) {
        if (result.received == 0)
            throw;
        throw PacsError("the WADO-RS retrieve from " + web.where() + " stopped after " +
                        std::to_string(result.received) + " images: " + e.what());
    }
    if (!refused.empty())
        throw PacsError("the WADO-RS retrieve from " + web.where() + " stopped after " +
                        std::to_string(result.received) + " images: the answer " + refused);
    // (a part whose meta header names no usable instance is counted failed, not kept)
    if (stop || web.cancelled()) {
        result.cancelled = true;
        return result;
    }
    if (r.status == 404 || r.status == 204)
        throw PacsError(web.where() + " holds no such " +
                        (request.seriesUid.empty() ? "study" : "series") + " (" + statusLine(r) +
                        ")");
    if (r.status < 200 || r.status >= 300)
        throw PacsError(web.where() + " refused the WADO-RS retrieve (" + statusLine(r) + ")");
    if (!reader || !reader->done())
        throw PacsError("the WADO-RS retrieve from " + web.where() + " stopped after " +
                        std::to_string(result.received) + " images: the answer was cut short");
    return result;
}

StoreResult webStore(const PacsNode& node, const PacsSettings& settings,
                     const std::vector<std::string>& files, const std::vector<FileKind>& kinds,
                     const StoreMonitor& monitor) {
    StoreResult result;
    const bool any =
        std::any_of(kinds.begin(), kinds.end(), [](const FileKind& k) { return k.error.empty(); });
    std::unique_ptr<WebSession> web = any ? std::make_unique<WebSession>(node, settings) : nullptr;
    StoreProgress progress{0, 0, int(files.size())};
    for (size_t i = 0; i < files.size(); ++i) {
        StoreOutcome outcome{files[i], false, kinds[i].error};
        if (outcome.message.empty()) {
            // One image a request: its outcome is its own, and Cancel acts between images.
            auto* body = new QHttpMultiPart(QHttpMultiPart::RelatedType);
            const QByteArray boundary =
                "fovea-" + QByteArray::number(QRandomGenerator::global()->generate64(), 16);
            body->setBoundary(boundary);
            QHttpPart part;
            part.setHeader(QNetworkRequest::ContentTypeHeader, "application/dicom");
            auto* file = new QFile(QString::fromStdString(files[i]), body);
            if (!file->open(QIODevice::ReadOnly)) {
                outcome.message = "cannot be read: " + file->errorString().toStdString();
            } else {
                part.setBodyDevice(file);
                body->append(part);
            }
            std::unique_ptr<QHttpMultiPart> owner(body);
            if (outcome.message.empty()) {
                WebReply r;
                try {
                    r = web->post(
                        "/studies",
                        {{"Content-Type",
                          "multipart/related; type=\"application/dicom\"; boundary=" + boundary},
                         {"Accept", "application/dicom+json"}},
                        body);
                } catch (const PacsError& e) {
                    throw PacsError("the STOW-RS to " + web->where() + " stopped after " +
                                    std::to_string(result.stored) + " of " +
                                    std::to_string(files.size()) + " file(s): " + e.what());
                }
                if (r.status == 200 || r.status == 202) {
                    outcome.message = stowOutcome(r.body, kinds[i].sopInstance);
                    outcome.stored = outcome.message.empty();
                    if (outcome.stored)
                        outcome.message =
                            r.status == 200 ? "stored" : "stored with a warning (HTTP 202)";
                } else if (r.status == 409 || r.status == 400) {
                    const std::string why = r.body.isEmpty()
                                                ? std::string()
                                                : stowOutcome(r.body, kinds[i].sopInstance);
                    outcome.message = why.empty() || why.starts_with("the PACS's answer")
                                          ? "refused by the PACS (" + statusLine(r) + ")"
                                          : why;
                } else {
                    outcome.message = "refused by the PACS (" + statusLine(r) + ")";
                }
            }
        }
        ++(outcome.stored ? result.stored : result.failed);
        result.files.push_back(std::move(outcome));
        progress.stored = result.stored;
        progress.failed = result.failed;
        if (monitor && !monitor(progress) && i + 1 < files.size()) {
            result.cancelled = true;
            break;
        }
    }
    return result;
}

} // namespace fovea
