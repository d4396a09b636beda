#pragma once

// The local study index: folders the user adds, indexed (headers only) into
// a small SQLite database, patient -> study -> series, with a thumbnail of
// each series' middle image. A re-scan reads only files that are new or
// changed (size or modification time) and forgets files that are gone.
// docs/DESIGN.md, "Study browser", has the schema and rules.

#include <QByteArray>
#include <QString>
#include <QStringList>
#include <atomic>
#include <functional>
#include <stdexcept>
#include <vector>

namespace fovea {

class StudyIndexError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

// One series as found under one indexed folder (the same series under two
// folders the user added is two entries: two copies on disk).
struct IndexedSeries {
    QString seriesUid, studyUid;
    QString patientName, patientId, patientBirthDate;
    QString studyDate, studyDescription;
    QString modality, seriesDescription;
    int images = 0;       // image files of the series
    QString folder;       // the deepest folder holding all of them (what opens it)
    QByteArray thumbnail; // PNG of the middle image, or empty
    // False while its folder holds IncompleteMarker: a retrieve into it was
    // cancelled, failed or is still running (the marker survives a crash).
    bool complete = true;
};

// The file a retrieve leaves in its folder until the series is whole.
inline constexpr const char* IncompleteMarker = ".fovea-incomplete";

// What to list; empty fields match everything. `patient` matches the name
// or the ID, case-insensitively, with * and ? wildcards; dates are YYYYMMDD.
struct StudyFilter {
    QString patient, dateFrom, dateTo, modality;
};

// What a user typed into a search field as a StudyFilter patient (and a
// C-FIND) pattern: a substring, whatever its case ("smith" finds
// "SMITH^JOHN"), unless it holds the * or ? wildcards, which it keeps.
QString searchPattern(const QString& typed);

struct RescanReport {
    int headersRead = 0; // new or changed files whose header was read
    int unchanged = 0;   // files known with the same size and time: not opened
    int removed = 0;     // files gone from disk, forgotten
    int skipped = 0;     // files that are no image (of those read)
    bool cancelled = false;
};

// Progress of a re-scan: files looked at of the files found; called from
// the scanning threads.
using RescanProgress = std::function<void(int done, int total)>;

// One connection to the index database; use an object from one thread only
// (Qt SQL's rule), one per thread for the same file.
class StudyIndex {
  public:
    // Opens (creating when missing) the database; throws StudyIndexError.
    explicit StudyIndex(const QString& databaseFile);
    ~StudyIndex();
    StudyIndex(const StudyIndex&) = delete;
    StudyIndex& operator=(const StudyIndex&) = delete;

    // Under the user's data folder.
    static QString defaultDatabaseFile();

    void addFolder(const QString& folder);
    void removeFolder(const QString& folder); // and everything indexed under it
    QStringList folders() const;

    RescanReport rescan(const QString& folder, const RescanProgress& progress = {},
                        const std::atomic<bool>* cancel = nullptr);

    std::vector<IndexedSeries> series(const StudyFilter& filter = {}) const;

  private:
    QString m_connection;
};

// A PNG thumbnail (`side` pixels square) of the middle image of `files`
// (one series), through a CT window or the image's own range; empty when
// the image cannot be decoded.
QByteArray seriesThumbnail(const QStringList& files, int side = 64);

} // namespace fovea
