#include "PacsClient.h"

#include "DicomWebClient.h"
#include "FileKind.h"

#include "StoragePresentation.h"
#include "StorageReceiver.h"

#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dcdeftag.h>
#include <dcmtk/dcmdata/dcfilefo.h>
#include <dcmtk/dcmdata/dcmetinf.h>
#include <dcmtk/dcmdata/dcuid.h>
#include <dcmtk/dcmnet/scu.h>

#if PACKAGE_VERSION_NUMBER > 367
#error "check who owns the dataset handleSTORERequest receives in this DCMTK (GetAssociation)"
#endif

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>

namespace fovea {
namespace {

constexpr Uint16 StatusPending = 0xFF00, StatusPendingWarning = 0xFF01;

// One association with the peer, released when it goes out of scope.
class Association : public DcmSCU {
  public:
    Association(const PacsNode& node, const PacsSettings& settings) : m_node(node) {
        prepareDcmtkNetwork();
        setAETitle(settings.callingAeTitle.c_str());
        setPeerHostName(node.host.c_str());
        setPeerPort(node.port);
        setPeerAETitle(node.aeTitle.c_str());
        setConnectionTimeout(settings.connectTimeoutSeconds);
        setACSETimeout(Uint32(settings.connectTimeoutSeconds));
        setDIMSEBlockingMode(DIMSE_NONBLOCKING);
        setDIMSETimeout(Uint32(settings.dimseTimeoutSeconds));
        setProgressNotificationMode(OFFalse);
    }
    ~Association() override {
        if (isConnected())
            releaseAssociation();
    }
    Association(const Association&) = delete;
    Association& operator=(const Association&) = delete;

    void propose(const char* sopClass, T_ASC_SC_ROLE role = ASC_SC_ROLE_DEFAULT,
                 bool storage = false) {
        addPresentationContext(sopClass, transferSyntaxes(storage), role);
    }

    void open() {
        if (!validAeTitle(getAETitle().c_str()))
            throw PacsError("'" + std::string(getAETitle().c_str()) + "' is no AE title for Fovea");
        OFCondition c = initNetwork();
        if (c.bad())
            throw PacsError("cannot start DICOM networking: " + std::string(c.text()));
        c = negotiateAssociation();
        if (c == DUL_ASSOCIATIONREJECTED)
            throw PacsError(where(m_node) +
                            " rejected the association: check its AE title and that it accepts '" +
                            std::string(getAETitle().c_str()) + "'");
        if (c.bad())
            throw PacsError("cannot reach " + where(m_node) + ": " + std::string(c.text()));
    }

    T_ASC_PresentationContextID context(const char* sopClass, const std::string& service) {
        const T_ASC_PresentationContextID id = findPresentationContextID(sopClass, "");
        if (id == 0)
            throw PacsError(where(m_node) + " does not offer " + service);
        return id;
    }

    const PacsNode& node() const { return m_node; }

  private:
    PacsNode m_node;
};

std::string statusText(Uint16 status) {
    char hex[8];
    std::snprintf(hex, sizeof hex, "%04X", unsigned(status));
    return std::string("status 0x") + hex;
}

DicomRecord recordOf(DcmDataset& ds, QueryLevel level) {
    DicomRecord record;
    for (const std::string& keyword : returnKeys(level)) {
        DcmTag tag;
        if (DcmTag::findTagFromName(keyword.c_str(), tag).bad())
            continue;
        OFString value;
        if (ds.findAndGetOFStringArray(tag, value).good())
            record[keyword] = value.c_str();
        else
            record[keyword] = "";
    }
    return record;
}

void putKey(DcmDataset& q, const char* keyword, const std::string& value) {
    DcmTag tag;
    if (DcmTag::findTagFromName(keyword, tag).good())
        q.putAndInsertString(tag, value.c_str());
}

// A matching key must fit its VR: a value the peer would misread is refused here.
void checkKey(const std::string& what, const std::string& value, size_t maxLength) {
    if (value.size() > maxLength)
        throw PacsError(what + " is longer than DICOM allows (" + std::to_string(maxLength) + ")");
    for (const char c : value)
        if (static_cast<unsigned char>(c) < 0x20 || c == '\\')
            throw PacsError(what + " holds a control character or a backslash");
}

void checkFilter(const QueryFilter& f) {
    checkKey("the patient ID", f.patientId, 64);
    checkKey("the patient name", f.patientName, 64 * 5);
    checkKey("the study UID", f.studyUid, 64);
    checkKey("the modality", f.modality, 16);
    checkKey("the study date", f.studyDate, 17);
    if (f.studyDate.find_first_not_of("0123456789-") != std::string::npos ||
        std::count(f.studyDate.begin(), f.studyDate.end(), '-') > 1)
        throw PacsError("the study date is YYYYMMDD or a range YYYYMMDD-YYYYMMDD");
}

// Saves a received dataset (taken over) as <SOPInstanceUID>.dcm under
// `dir`: written to a temporary name (partSuffix) first and renamed once whole. Empty on
// failure.
std::string saveWhole(std::unique_ptr<DcmDataset> dataset, const std::string& dir) {
    OFString instance;
    if (!dataset || dataset->findAndGetOFString(DCM_SOPInstanceUID, instance).bad() ||
        !isFileSafeUid(instance.c_str()))
        return {};
    const std::filesystem::path final =
        std::filesystem::path(dir) / (std::string(instance.c_str()) + ".dcm");
    const std::filesystem::path part =
        (std::filesystem::path(dir) / std::string(instance.c_str())).string() + partSuffix();
    DcmFileFormat file(dataset.release(), OFFalse); // takes the dataset over: no copy of the pixels
    if (file.saveFile(part.c_str(), EXS_Unknown).bad())
        return {};
    std::error_code ec;
    std::filesystem::rename(part, final, ec);
    if (ec) {
        std::filesystem::remove(part, ec);
        return {};
    }
    return final.string();
}

// C-FIND, stopped once the peer has sent more matches than it may, so a
// peer that answers without end cannot fill the memory.
class FindAssociation : public Association {
  public:
    FindAssociation(const PacsNode& node, const PacsSettings& settings)
        : Association(node, settings), m_limit(settings.maxFindAnswers) {}
    bool overflowed = false;

  protected:
    OFCondition handleFINDResponse(const T_ASC_PresentationContextID presID, QRResponse* response,
                                   OFBool& waitForNextResponse) override {
        const OFCondition c = DcmSCU::handleFINDResponse(presID, response, waitForNextResponse);
        if (response && response->m_dataset && ++m_answers > m_limit) {
            overflowed = true;
            waitForNextResponse = OFFalse;
        }
        return c;
    }

  private:
    int m_limit, m_answers = 0;
};

// C-GET: the peer sends the images back on this association as C-STOREs.
class GetAssociation : public Association {
  public:
    GetAssociation(const PacsNode& node, const PacsSettings& settings,
                   const RetrieveRequest& request, const RetrieveMonitor& monitor)
        : Association(node, settings), m_dir(request.outDir), m_monitor(monitor) {}

    RetrieveResult result;
    RetrieveProgress progress;

  protected:
    OFCondition handleSTORERequest(const T_ASC_PresentationContextID, DcmDataset* incoming,
                                   OFBool& continueSession, Uint16& status) override {
        // DCMTK 3.6.7 hands the dataset over (scu.h); later releases delete it
        // in handleCGETSession, hence the version check at the top.
        const std::string file = saveWhole(std::unique_ptr<DcmDataset>(incoming), m_dir);
        if (file.empty()) {
            ++result.failed;
            status = STATUS_STORE_Refused_OutOfResources;
        } else {
            ++result.received;
            result.files.push_back(file);
            status = STATUS_Success;
        }
        progress.received = result.received;
        progress.failed = result.failed;
        if (m_monitor && !m_monitor(progress)) {
            result.cancelled = true;
            continueSession = OFFalse;
        }
        return EC_Normal;
    }

    OFCondition handleCGETResponse(const T_ASC_PresentationContextID presID,
                                   RetrieveResponse* response, OFBool& continueSession) override {
        const OFCondition c = DcmSCU::handleCGETResponse(presID, response, continueSession);
        if (response) {
            progress.remaining = response->m_numberOfRemainingSubops;
            m_lastStatus = response->m_status;
        }
        return c;
    }

  public:
    Uint16 lastStatus() const { return m_lastStatus; }

  private:
    std::string m_dir;
    RetrieveMonitor m_monitor;
    Uint16 m_lastStatus = 0;
};

// C-MOVE: the peer answers with counts while it sends the images to our SCP.
class MoveAssociation : public Association {
  public:
    MoveAssociation(const PacsNode& node, const PacsSettings& settings, StorageReceiver& receiver,
                    const RetrieveMonitor& monitor)
        : Association(node, settings), m_receiver(receiver), m_monitor(monitor) {}

    bool cancelled = false;
    Uint16 lastStatus = 0;
    int peerFailed = 0;

  protected:
    OFCondition handleMOVEResponse(const T_ASC_PresentationContextID presID,
                                   RetrieveResponse* response, OFBool& waitForNext) override {
        const OFCondition c = DcmSCU::handleMOVEResponse(presID, response, waitForNext);
        if (!response)
            return c;
        lastStatus = response->m_status;
        peerFailed = response->m_numberOfFailedSubops;
        RetrieveProgress p{m_receiver.received(), m_receiver.failed(),
                           int(response->m_numberOfRemainingSubops)};
        if (waitForNext && m_monitor && !m_monitor(p)) {
            cancelled = true;
            m_receiver.refuseFromNowOn();
            sendCANCELRequest(presID);
        }
        return c;
    }

  private:
    StorageReceiver& m_receiver;
    RetrieveMonitor m_monitor;
};

DcmDataset retrieveKeys(const RetrieveRequest& request) {
    if (request.studyUid.empty())
        throw PacsError("a retrieve needs a study UID");
    checkKey("the study UID", request.studyUid, 64);
    checkKey("the series UID", request.seriesUid, 64);
    DcmDataset keys;
    keys.putAndInsertString(DCM_QueryRetrieveLevel, request.seriesUid.empty() ? "STUDY" : "SERIES");
    keys.putAndInsertString(DCM_StudyInstanceUID, request.studyUid.c_str());
    if (!request.seriesUid.empty())
        keys.putAndInsertString(DCM_SeriesInstanceUID, request.seriesUid.c_str());
    return keys;
}

void prepareOutDir(const std::string& dir) {
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec || !std::filesystem::is_directory(dir))
        throw PacsError("cannot create the folder " + dir + ": " + ec.message());
}

std::string retrieveFailure(const std::string& how, const PacsNode& node, int received,
                            const OFCondition& c) {
    return how + " from " + where(node) + " stopped after " + std::to_string(received) +
           " images: " + std::string(c.text());
}

} // namespace

std::optional<QueryLevel> queryLevelFromName(const std::string& name) {
    if (name == "patient")
        return QueryLevel::Patient;
    if (name == "study")
        return QueryLevel::Study;
    if (name == "series")
        return QueryLevel::Series;
    return std::nullopt;
}

const std::vector<std::string>& returnKeys(QueryLevel level) {
    static const std::vector<std::string> patient{"PatientName", "PatientID", "PatientBirthDate",
                                                  "PatientSex", "NumberOfPatientRelatedStudies"};
    static const std::vector<std::string> study{"PatientName",
                                                "PatientID",
                                                "PatientBirthDate",
                                                "StudyInstanceUID",
                                                "StudyDate",
                                                "StudyTime",
                                                "StudyDescription",
                                                "AccessionNumber",
                                                "ModalitiesInStudy",
                                                "NumberOfStudyRelatedSeries",
                                                "NumberOfStudyRelatedInstances"};
    static const std::vector<std::string> series{
        "PatientName", "PatientID",         "StudyInstanceUID",
        "StudyDate",   "SeriesInstanceUID", "SeriesNumber",
        "Modality",    "SeriesDescription", "NumberOfSeriesRelatedInstances"};
    switch (level) {
    case QueryLevel::Patient:
        return patient;
    case QueryLevel::Study:
        return study;
    case QueryLevel::Series:
        break;
    }
    return series;
}

void echo(const PacsNode& node, const PacsSettings& settings) {
    if (node.web)
        return webEcho(node, settings);
    Association a(node, settings);
    a.propose(UID_VerificationSOPClass);
    a.open();
    const OFCondition c =
        a.sendECHORequest(a.context(UID_VerificationSOPClass, "verification (C-ECHO)"));
    if (c.bad())
        throw PacsError("C-ECHO to " + where(node) + " failed: " + std::string(c.text()));
}

std::vector<DicomRecord> find(const PacsNode& node, const PacsSettings& settings, QueryLevel level,
                              const QueryFilter& filter) {
    checkFilter(filter);
    if (node.web)
        return webFind(node, settings, level, filter);
    // Patient level exists only in the Patient Root model; the others use Study Root.
    const char* model = level == QueryLevel::Patient
                            ? UID_FINDPatientRootQueryRetrieveInformationModel
                            : UID_FINDStudyRootQueryRetrieveInformationModel;
    FindAssociation a(node, settings);
    a.propose(model);
    a.open();
    DcmDataset q;
    q.putAndInsertString(DCM_QueryRetrieveLevel,
                         level == QueryLevel::Patient
                             ? "PATIENT"
                             : (level == QueryLevel::Study ? "STUDY" : "SERIES"));
    for (const std::string& keyword : returnKeys(level))
        putKey(q, keyword.c_str(), "");
    auto match = [&q](const char* keyword, const std::string& value) {
        if (!value.empty())
            putKey(q, keyword, value);
    };
    match("PatientID", filter.patientId);
    match("PatientName", filter.patientName);
    if (level != QueryLevel::Patient) {
        match("StudyInstanceUID", filter.studyUid);
        match("StudyDate", filter.studyDate);
    }
    if (level == QueryLevel::Series)
        match("Modality", filter.modality);
    else if (level == QueryLevel::Study)
        match("ModalitiesInStudy", filter.modality);

    OFList<QRResponse*> responses;
    const OFCondition c =
        a.sendFINDRequest(a.context(model, "C-FIND in this query model"), &q, &responses);
    std::vector<DicomRecord> records;
    std::string refused;
    if (a.overflowed) {
        a.abortAssociation();
        for (QRResponse* r : responses)
            delete r;
        throw PacsError(where(node) + " answered with more than " +
                        std::to_string(settings.maxFindAnswers) + " matches: narrow the query");
    }
    for (QRResponse* r : responses) {
        if ((r->m_status == StatusPending || r->m_status == StatusPendingWarning) && r->m_dataset)
            records.push_back(recordOf(*r->m_dataset, level));
        else if (r->m_status != 0 && refused.empty())
            refused = statusText(r->m_status);
        delete r;
    }
    if (c.bad())
        throw PacsError("C-FIND at " + where(node) + " failed: " + std::string(c.text()));
    if (!refused.empty())
        throw PacsError(where(node) + " refused the query (" + refused + ")");
    return records;
}

RetrieveResult getImages(const PacsNode& node, const PacsSettings& settings,
                         const RetrieveRequest& request, const RetrieveMonitor& monitor) {
    DcmDataset keys = retrieveKeys(request);
    prepareOutDir(request.outDir);
    if (node.web)
        return webGet(node, settings, request, monitor);
    GetAssociation a(node, settings, request, monitor);
    a.propose(UID_GETStudyRootQueryRetrieveInformationModel);
    for (const char* sopClass : storageSopClasses())
        a.propose(sopClass, ASC_SC_ROLE_SCP, true);
    a.open();
    const OFCondition c = a.sendCGETRequest(
        a.context(UID_GETStudyRootQueryRetrieveInformationModel, "C-GET"), &keys, nullptr);
    if (a.result.cancelled) {
        a.abortAssociation();
        return a.result;
    }
    if (c.bad())
        throw PacsError(retrieveFailure("C-GET", node, a.result.received, c));
    if (a.lastStatus() != 0 && a.result.received == 0)
        throw PacsError(where(node) + " refused the C-GET (" + statusText(a.lastStatus()) + ")");
    return a.result;
}

namespace {

std::string storeStatusText(Uint16 status) {
    if (status == STATUS_Success)
        return "stored";
    if ((status & 0xF000) == 0xB000)
        return "stored with a warning (" + statusText(status) + ")";
    return "refused by the PACS (" + statusText(status) + ")";
}

} // namespace

StoreResult storeFiles(const PacsNode& node, const PacsSettings& settings, const std::vector<std::string>& files,
                       const StoreMonitor& monitor) {
    StoreResult result;
    std::vector<FileKind> kinds;
    std::map<std::string, std::vector<std::string>> syntaxesOf; // SOP class -> the files' syntaxes
    for (const std::string& f : files) {
        kinds.push_back(kindOf(f));
        if (kinds.back().error.empty())
            syntaxesOf[kinds.back().sopClass].push_back(kinds.back().transferSyntax);
    }
    if (node.web)
        return webStore(node, settings, files, kinds, monitor);
    Association a(node, settings);
    for (auto& [sop, syntaxes] : syntaxesOf) {
        OFList<OFString> offered;
        for (const std::string& ts : syntaxes)
            if (std::find(offered.begin(), offered.end(), OFString(ts.c_str())) == offered.end())
                offered.push_back(ts.c_str());
        a.addPresentationContext(sop.c_str(), offered);
    }
    if (!syntaxesOf.empty())
        a.open();
    StoreProgress progress{0, 0, int(files.size())};
    for (size_t i = 0; i < files.size(); ++i) {
        StoreOutcome outcome{files[i], false, kinds[i].error};
        if (outcome.message.empty()) {
            const T_ASC_PresentationContextID id =
                a.findPresentationContextID(kinds[i].sopClass.c_str(), kinds[i].transferSyntax.c_str());
            if (id == 0) {
                outcome.message = where(node) + " does not accept this kind of image (" + kinds[i].sopClass + " in " +
                                  kinds[i].transferSyntax + ")";
            } else {
                Uint16 status = 0;
                const OFCondition c = a.sendSTORERequest(id, files[i].c_str(), nullptr, status);
                if (c.bad())
                    throw PacsError("the C-STORE to " + where(node) + " stopped after " +
                                    std::to_string(result.stored) + " of " + std::to_string(files.size()) +
                                    " file(s): " + c.text());
                outcome.stored = status == STATUS_Success || (status & 0xF000) == 0xB000;
                outcome.message = storeStatusText(status);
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

RetrieveResult moveImages(const PacsNode& node, const PacsSettings& settings,
                          const RetrieveRequest& request, uint16_t storagePort,
                          const RetrieveMonitor& monitor) {
    if (node.web) // a DICOMweb service sends nothing to a port: WADO-RS is its one retrieve
        return getImages(node, settings, request, monitor);
    DcmDataset keys = retrieveKeys(request);
    prepareOutDir(request.outDir);
    StorageReceiver receiver(settings.callingAeTitle, storagePort, request.outDir,
                             {node.host, settings.maxRetrieveBytes, settings.keepFreeBytes});
    receiver.start();
    MoveAssociation a(node, settings, receiver, monitor);
    a.propose(UID_MOVEStudyRootQueryRetrieveInformationModel);
    a.open();
    const OFCondition c =
        a.sendMOVERequest(a.context(UID_MOVEStudyRootQueryRetrieveInformationModel, "C-MOVE"),
                          settings.callingAeTitle.c_str(), &keys, nullptr);
    receiver.finish();
    RetrieveResult result{receiver.received(), receiver.failed(), a.cancelled, receiver.files()};
    if (a.cancelled)
        return result;
    if (const std::string why = receiver.refusal(); !why.empty() && result.received == 0)
        throw PacsError("Fovea refused the images of the C-MOVE from " + where(node) + ": " + why);
    const std::string refused =
        where(node) + " refused the C-MOVE to '" + settings.callingAeTitle + "' (";
    const std::string hint = "): is Fovea known to it under that AE title at this host and port " +
                             std::to_string(storagePort) + "?";
    if (c.bad() && result.received == 0)
        throw PacsError(refused + std::string(c.text()) + hint);
    if (c.bad())
        throw PacsError(retrieveFailure("C-MOVE", node, result.received, c));
    if (a.lastStatus != 0 && result.received == 0)
        throw PacsError(refused + statusText(a.lastStatus) + hint);
    result.failed = std::max(result.failed, a.peerFailed); // the peer counts what it could not send
    return result;
}

} // namespace fovea
