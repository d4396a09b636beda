#include "DicomScan.h"

#include "DicomCodecs.h"
#include "DicomFileChecks.h"
#include "ParallelRows.h"

#include <dcmtk/dcmdata/dcdeftag.h>
#include <dcmtk/dcmdata/dcfilefo.h>
#include <dcmtk/dcmdata/dcsequen.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <new>
#include <map>
#include <set>

namespace fovea {
namespace fs = std::filesystem;
namespace {

struct Found {
    std::vector<std::string> files;
    std::vector<SkippedFile> skipped;
};

// A DICOMDIR file ID may only name files at or below the DICOMDIR's folder.
std::string checkedFileId(const std::string& fileId, const fs::path& base, std::string& reason) {
    fs::path relative;
    size_t start = 0;
    while (start <= fileId.size()) {
        const size_t end = std::min(fileId.find('\\', start), fileId.size());
        const std::string part = fileId.substr(start, end - start);
        if (part.empty() || part == "." || part == ".." || part.find('/') != std::string::npos) {
            reason = "DICOMDIR file ID \"" + fileId + "\" has an empty, \".\", \"..\" or \"/\" component";
            return {};
        }
        relative /= part;
        start = end + 1;
    }
    // Error codes, not exceptions: a component the file system refuses (longer
    // than NAME_MAX, say) makes this one record unusable, not the scan.
    std::error_code ec;
    const fs::path resolved = fs::weakly_canonical(base / relative, ec);
    const fs::path root = ec ? fs::path() : fs::weakly_canonical(base, ec);
    if (ec) {
        reason = "DICOMDIR file ID \"" + fileId + "\" cannot be resolved (" + ec.message() + ")";
        return {};
    }
    const auto [rootEnd, unused] = std::mismatch(root.begin(), root.end(), resolved.begin(), resolved.end());
    if (rootEnd != root.end()) {
        reason = "DICOMDIR file ID \"" + fileId + "\" leads outside the DICOMDIR's folder";
        return {};
    }
    if (!fs::is_regular_file(resolved, ec)) {
        reason = "DICOMDIR refers to a missing file";
        return {};
    }
    return resolved.string();
}

// Reads the flat DirectoryRecordSequence rather than DcmDicomDir's record
// tree: only file IDs matter, and a flat walk cannot recurse without bound.
Found filesOfDicomDir(const std::string& path) {
    Found found;
    // A file named DICOMDIR reaches DCMTK without a header scan: check its bytes here.
    if (const std::string reason = sniffFile(path); !reason.empty()) {
        found.skipped.push_back({path, reason});
        return found;
    }
    DcmFileFormat file;
    DcmSequenceOfItems* records = nullptr;
    bool loaded = false;
    try { // DCMTK 3.6.7 throws on some damaged records (found by fuzz_dicomdir)
        loaded = file.loadFile(path.c_str()).good() &&
                 file.getDataset()->findAndGetSequence(DCM_DirectoryRecordSequence, records).good() && records;
    } catch (const std::bad_alloc&) {
        throw;
    } catch (const std::exception&) {
        loaded = false;
    }
    if (!loaded) {
        found.skipped.push_back({path, "damaged DICOMDIR (no directory records)"});
        return found;
    }
    const fs::path base = fs::path(path).parent_path().empty() ? fs::path(".") : fs::path(path).parent_path();
    std::set<std::string> seen;
    for (DcmObject* object = records->nextInContainer(nullptr); object; object = records->nextInContainer(object)) {
        auto* record = dynamic_cast<DcmItem*>(object);
        OFString fileId;
        std::string reason;
        std::string resolved;
        try { // one bad record is skipped, never the whole scan
            if (!record || record->findAndGetOFStringArray(DCM_ReferencedFileID, fileId).bad() || fileId.empty())
                continue;
            resolved = checkedFileId(fileId.c_str(), base, reason);
        } catch (const std::bad_alloc&) {
            throw;
        } catch (const std::exception& e) {
            reason = std::string("DICOMDIR record cannot be used (") + e.what() + ")";
        }
        if (resolved.empty())
            found.skipped.push_back({fileId.c_str(), reason});
        else if (seen.insert(resolved).second)
            found.files.push_back(resolved);
    }
    return found;
}

Found filesOfFolder(const std::string& path) {
    Found found;
    std::error_code ec;
    for (fs::recursive_directory_iterator it(path, fs::directory_options::skip_permission_denied, ec), end;
         !ec && it != end; it.increment(ec))
        if (it->is_regular_file(ec)) {
            if (it->path().extension() == ".part") // a writer's unfinished file: never read
                found.skipped.push_back({it->path().string(), "an unfinished download or save (.part), not read"});
            else
                found.files.push_back(it->path().string());
        }
    if (ec)
        found.skipped.push_back({path, "folder could not be read completely (" + ec.message() + ")"});
    std::sort(found.files.begin(), found.files.end());
    return found;
}

std::vector<DicomHeaderResult> readHeaders(const std::vector<std::string>& files, const std::atomic<bool>* cancel) {
    std::vector<DicomHeaderResult> results(files.size());
    runInterleavedRows(int(files.size()), 0, [&](int i) {
        try {
            results[size_t(i)] = readDicomHeader(files[size_t(i)]);
        } catch (const std::exception& e) {
            results[size_t(i)].skipReason = std::string("could not be read (") + e.what() + ")";
        }
    }, cancel);
    return results;
}

// Files that may be stacked together share this key.
std::string stackKey(const DicomFileHeader& h) {
    auto q = [](double v) { return std::to_string(std::llround(v * 1e4)); };
    std::string key = h.seriesUid + "|" + std::to_string(h.layout.rows) + "x" + std::to_string(h.layout.columns) +
                      "|" + std::to_string(h.layout.bitsAllocated) + "|" + q(h.rowSpacing) + "," + q(h.columnSpacing);
    for (Vec3 v : {h.rowDirection, h.columnDirection})
        key += "|" + q(v.x) + "," + q(v.y) + "," + q(v.z);
    return key;
}

std::string describePart(const DicomFileHeader& h) {
    char buf[200];
    std::snprintf(buf, sizeof buf, "%dx%d pixels of %.4g x %.4g mm, row (%.3g, %.3g, %.3g), column (%.3g, %.3g, %.3g)",
                  h.layout.columns, h.layout.rows, h.columnSpacing, h.rowSpacing, h.rowDirection.x, h.rowDirection.y,
                  h.rowDirection.z, h.columnDirection.x, h.columnDirection.y, h.columnDirection.z);
    return buf;
}

DicomSeries buildSeries(std::vector<DicomFileHeader> files) {
    std::stable_sort(files.begin(), files.end(), [](const DicomFileHeader& a, const DicomFileHeader& b) {
        return a.instanceNumber != b.instanceNumber ? a.instanceNumber < b.instanceNumber : a.path < b.path;
    });
    DicomSeries s;
    const DicomFileHeader& first = files.front();
    s.uid = first.seriesUid;
    s.modality = first.modality;
    s.description = first.description;
    StackInput input{{}, first.rowDirection, first.columnDirection, first.rowSpacing, first.columnSpacing,
                     first.sliceThickness, first.layout.rows, first.layout.columns};
    std::set<std::string> notes;
    for (size_t f = 0; f < files.size(); ++f) {
        for (size_t k = 0; k < files[f].frames.size(); ++k) {
            s.frames.push_back({int(f), int(k)});
            input.positions.push_back(files[f].frames[k].position);
        }
        notes.insert(files[f].notes.begin(), files[f].notes.end());
    }
    s.files = std::move(files);
    s.geometry = computeStackGeometry(input);
    s.warnings = s.geometry.warnings;
    s.warnings.insert(s.warnings.end(), notes.begin(), notes.end());
    return s;
}

void groupIntoSeries(std::vector<DicomFileHeader> images, DicomScan& scan) {
    std::map<std::string, std::map<std::string, std::vector<DicomFileHeader>>> byUid; // uid -> key -> files
    std::vector<std::string> uidOrder;
    for (DicomFileHeader& h : images) {
        if (!byUid.count(h.seriesUid))
            uidOrder.push_back(h.seriesUid);
        byUid[h.seriesUid][stackKey(h)].push_back(std::move(h));
    }
    for (const std::string& uid : uidOrder) {
        std::vector<DicomSeries> parts;
        for (auto& [key, files] : byUid[uid])
            parts.push_back(buildSeries(std::move(files)));
        std::stable_sort(parts.begin(), parts.end(),
                         [](const DicomSeries& a, const DicomSeries& b) { return a.frames.size() > b.frames.size(); });
        for (size_t p = 0; p < parts.size(); ++p) {
            if (parts.size() > 1) {
                parts[p].uid = p == 0 ? uid : uid + ":" + std::to_string(p + 1);
                parts[p].warnings.push_back("series " + uid + " holds images of different size, spacing or "
                                            "orientation; split into " + std::to_string(parts.size()) +
                                            " parts, this one " + describePart(parts[p].files.front()));
            }
            scan.series.push_back(std::move(parts[p]));
        }
    }
}

} // namespace

bool isDicomDirPath(const std::string& path) {
    const std::string name = fs::path(path).filename().string();
    std::string upper(name);
    std::transform(upper.begin(), upper.end(), upper.begin(), [](unsigned char c) { return char(std::toupper(c)); });
    std::error_code ec;
    return upper == "DICOMDIR" && fs::is_regular_file(path, ec);
}

DicomScan scanDicom(const std::string& path, const std::atomic<bool>* cancel) {
    quietDicomLogging();
    std::error_code ec;
    if (!fs::exists(path, ec))
        throw InputError(path + ": no such file or folder" + (ec ? " (" + ec.message() + ")" : ""));
    Found found;
    if (fs::is_directory(path, ec))
        found = filesOfFolder(path);
    else if (!fs::is_regular_file(path, ec))
        // A FIFO would block the header read for ever; a device would be read as DICOM.
        throw InputError(path + ": not a file or a folder (a FIFO, a device or a socket)");
    else if (isDicomDirPath(path) || readDicomHeader(path).kind == DicomFileKind::DicomDir)
        found = filesOfDicomDir(path);
    else
        found.files = {path};
    DicomScan scan;
    scan.skipped = std::move(found.skipped);
    std::vector<DicomHeaderResult> headers = readHeaders(found.files, cancel);
    std::vector<DicomFileHeader> images;
    for (size_t i = 0; i < headers.size(); ++i) {
        switch (headers[i].kind) {
        case DicomFileKind::Image: images.push_back(std::move(headers[i].header)); break;
        case DicomFileKind::DicomDir:
            scan.skipped.push_back({found.files[i], "DICOMDIR index (its images are found by the folder scan)"});
            break;
        case DicomFileKind::Skipped: scan.skipped.push_back({found.files[i], headers[i].skipReason}); break;
        }
    }
    groupIntoSeries(std::move(images), scan);
    return scan;
}

const DicomSeries* chooseSeries(const DicomScan& scan, const std::string& uid) {
    const DicomSeries* best = nullptr;
    for (const DicomSeries& s : scan.series) {
        if (!uid.empty()) {
            if (s.uid == uid)
                return &s;
            continue;
        }
        if (!best || s.geometry.dims.z > best->geometry.dims.z ||
            (s.geometry.dims.z == best->geometry.dims.z && s.voxelCount() > best->voxelCount()))
            best = &s;
    }
    return best;
}

} // namespace fovea
