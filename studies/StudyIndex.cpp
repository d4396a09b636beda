#include "StudyIndex.h"

#include "DicomHeader.h"
#include "DicomLoader.h"
#include "DicomScan.h"
#include "ParallelRows.h"
#include "SliceImage.h"

#include <QBuffer>
#include <QDateTime>
#include <QDir>
#include <QDirIterator>
#include <QFileInfo>
#include <QHash>
#include <QImage>
#include <QSqlDatabase>
#include <QSqlError>
#include <QSqlQuery>
#include <QStandardPaths>
#include <QUuid>
#include <QVariant>
#include <algorithm>
#include <optional>

namespace fovea {
namespace {

constexpr int SchemaVersion = 1;

const char* const Schema[] = {
    "CREATE TABLE IF NOT EXISTS folders(path TEXT PRIMARY KEY)",
    "CREATE TABLE IF NOT EXISTS files(path TEXT PRIMARY KEY, folder TEXT NOT NULL, size INTEGER, "
    "mtime INTEGER,"
    " series_uid TEXT, study_uid TEXT, patient_name TEXT, patient_id TEXT, birth_date TEXT, "
    "study_date TEXT,"
    " study_description TEXT, modality TEXT, series_description TEXT, instance INTEGER, reason "
    "TEXT)",
    "CREATE INDEX IF NOT EXISTS files_series ON files(series_uid)",
    "CREATE INDEX IF NOT EXISTS files_folder ON files(folder)",
    "CREATE TABLE IF NOT EXISTS thumbnails(series_uid TEXT PRIMARY KEY, images INTEGER, png BLOB)",
};

QSqlDatabase db(const QString& connection) {
    return QSqlDatabase::database(connection, false);
}

QSqlQuery run(const QString& connection, const QString& sql, const QVariantList& values = {}) {
    QSqlQuery q(db(connection));
    if (!q.prepare(sql))
        throw StudyIndexError("the study index cannot prepare a query: " +
                              q.lastError().text().toStdString());
    for (const QVariant& v : values)
        q.addBindValue(v);
    if (!q.exec())
        throw StudyIndexError("the study index failed: " + q.lastError().text().toStdString());
    return q;
}

// A write transaction begun IMMEDIATE: the write lock is taken at BEGIN,
// where the busy timeout waits for another process's commit. A deferred
// transaction that read first and then wanted to write would get
// SQLITE_BUSY at once ("database is locked") whenever another process held
// its read lock, since waiting could deadlock (tst_twoinstances).
class WriteTransaction {
  public:
    explicit WriteTransaction(const QString& connection) : m_connection(connection) {
        run(m_connection, "BEGIN IMMEDIATE");
    }
    ~WriteTransaction() {
        if (!m_done) // no throw here: a failed rollback leaves SQLite's own
            QSqlQuery(db(m_connection)).exec("ROLLBACK");
    }
    WriteTransaction(const WriteTransaction&) = delete;
    WriteTransaction& operator=(const WriteTransaction&) = delete;
    // A full disk (SQLITE_FULL) or an I/O error fails here; the transaction is then rolled back.
    void commit() {
        run(m_connection, "COMMIT");
        m_done = true;
    }

  private:
    QString m_connection;
    bool m_done = false;
};

QString cleanFolder(const QString& folder) {
    return QDir::cleanPath(QFileInfo(folder).absoluteFilePath());
}

struct KnownFile {
    qint64 size = -1, mtime = -1;
};

struct FoundFile {
    QString path;
    qint64 size = 0, mtime = 0;
    std::optional<DicomHeaderResult> header; // read: new or changed
};

// SQL LIKE pattern of a DICOM-style wildcard pattern (* and ?), '\' escaping LIKE's own.
QString likePattern(const QString& wildcard) {
    QString out;
    for (const QChar c : wildcard) {
        if (c == '%' || c == '_' || c == '\\')
            out += '\\';
        out += c == '*' ? QChar('%') : (c == '?' ? QChar('_') : c);
    }
    return out;
}

QString commonFolder(const QString& a, const QString& b) {
    const QStringList x = QFileInfo(a).absolutePath().split('/'),
                      y = QFileInfo(b).absolutePath().split('/');
    QStringList common;
    for (int i = 0; i < std::min(x.size(), y.size()) && x[i] == y[i]; ++i)
        common.append(x[i]);
    return common.join('/').isEmpty() ? QStringLiteral("/") : common.join('/');
}

// The INSERT of one file's row, prepared once per re-scan.
class FileWriter {
  public:
    explicit FileWriter(const QString& connection) : m_query(db(connection)) {
        if (!m_query.prepare(
                "INSERT OR REPLACE INTO files(path, folder, size, mtime, series_uid, study_uid,"
                " patient_name, patient_id, birth_date, study_date, study_description, modality,"
                " series_description, instance, reason) VALUES(?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, "
                "?, ?, ?)"))
            throw StudyIndexError("the study index cannot prepare a query: " +
                                  m_query.lastError().text().toStdString());
    }

    void write(const QString& folder, const FoundFile& f) {
        const DicomHeaderResult& r = *f.header;
        const bool image = r.kind == DicomFileKind::Image;
        const DicomFileHeader& h = r.header;
        auto text = [image](const std::string& s) {
            return image ? QVariant(QString::fromStdString(s)) : QVariant();
        };
        const QVariant reason = image ? QVariant()
                                      : QVariant(r.kind == DicomFileKind::DicomDir
                                                     ? QStringLiteral("DICOMDIR")
                                                     : QString::fromStdString(r.skipReason));
        const QVariantList values{f.path,
                                  folder,
                                  f.size,
                                  f.mtime,
                                  text(h.seriesUid),
                                  text(h.study.studyUid),
                                  text(h.study.patientName),
                                  text(h.study.patientId),
                                  text(h.study.patientBirthDate),
                                  text(h.study.studyDate),
                                  text(h.study.studyDescription),
                                  text(h.modality),
                                  text(h.description),
                                  image ? h.instanceNumber : 0,
                                  reason};
        for (int i = 0; i < values.size(); ++i)
            m_query.bindValue(i, values[i]);
        if (!m_query.exec())
            throw StudyIndexError("the study index failed: " +
                                  m_query.lastError().text().toStdString());
    }

  private:
    QSqlQuery m_query;
};

// Thumbnails for series whose image count changed (or that have none).
void refreshThumbnails(const QString& connection) {
    QSqlQuery q = run(connection,
                      "SELECT f.series_uid, COUNT(*), t.images FROM files f LEFT JOIN thumbnails t"
                      " ON t.series_uid = f.series_uid WHERE f.series_uid IS NOT NULL"
                      " GROUP BY f.series_uid");
    std::vector<std::pair<QString, int>> stale;
    while (q.next())
        if (q.value(2).isNull() || q.value(1).toInt() != q.value(2).toInt())
            stale.emplace_back(q.value(0).toString(), q.value(1).toInt());
    for (const auto& [uid, images] : stale) {
        QSqlQuery files =
            run(connection, "SELECT path FROM files WHERE series_uid = ? ORDER BY instance, path",
                {uid});
        QStringList paths;
        while (files.next())
            paths.append(files.value(0).toString());
        run(connection,
            "INSERT OR REPLACE INTO thumbnails(series_uid, images, png) VALUES(?, ?, ?)",
            {uid, images, seriesThumbnail(paths)});
    }
    run(connection, "DELETE FROM thumbnails WHERE series_uid NOT IN (SELECT series_uid FROM files "
                    "WHERE series_uid IS NOT NULL)");
}

WindowLevel thumbnailWindow(const Volume& v, int64_t slice, bool ct) {
    if (ct)
        return {40, 400};
    const int16_t* p = v.data() + slice * v.dims().x * v.dims().y;
    const auto [lo, hi] = std::minmax_element(p, p + v.dims().x * v.dims().y);
    const double a = v.valueMap.toValue(*lo), b = v.valueMap.toValue(*hi);
    return {0.5 * (a + b), std::max(std::abs(b - a), 1.0)};
}

} // namespace

StudyIndex::StudyIndex(const QString& databaseFile)
    : m_connection("fovea-studies-" + QUuid::createUuid().toString(QUuid::WithoutBraces)) {
    if (!QSqlDatabase::isDriverAvailable("QSQLITE"))
        throw StudyIndexError("Qt's SQLite driver is missing (Debian: libqt6sql6-sqlite)");
    QDir().mkpath(QFileInfo(databaseFile).absolutePath());
    QSqlDatabase d = QSqlDatabase::addDatabase("QSQLITE", m_connection);
    d.setDatabaseName(databaseFile);
    d.setConnectOptions("QSQLITE_BUSY_TIMEOUT=10000");
    if (!d.open())
        throw StudyIndexError("cannot open the study index " + databaseFile.toStdString() + ": " +
                              d.lastError().text().toStdString());
    // The rollback journal, not write-ahead logging: a WAL database must
    // make its shared-memory file to be read at all, so on a full disk the
    // browser could not even list what it held (tst_diskfull). A second
    // Fovea waits for the other's commit through the busy timeout instead.
    const int found = [this] {
        // Finished before any write: a statement left open holds a read lock,
        // and a write after it would get "database is locked" at once
        // whenever another process waits to commit (tst_twoinstances).
        QSqlQuery version = run(m_connection, "PRAGMA user_version");
        const int value = version.next() ? version.value(0).toInt() : 0;
        version.finish();
        return value;
    }();
    if (found > SchemaVersion)
        throw StudyIndexError("the study index " + databaseFile.toStdString() +
                              " was written by a newer Fovea; remove it to index afresh");
    for (const char* sql : Schema)
        run(m_connection, sql);
    if (found != SchemaVersion) // written only when it changes: a full disk still opens an index to read
        run(m_connection, QString("PRAGMA user_version = %1").arg(SchemaVersion));
}

StudyIndex::~StudyIndex() {
    {
        QSqlDatabase d = db(m_connection);
        d.close();
    }
    QSqlDatabase::removeDatabase(m_connection);
}

QString StudyIndex::defaultDatabaseFile() {
    return QDir(QStandardPaths::writableLocation(QStandardPaths::AppDataLocation))
        .filePath("studies.sqlite");
}

void StudyIndex::addFolder(const QString& folder) {
    if (!QFileInfo(folder).isDir())
        throw StudyIndexError(folder.toStdString() + " is no folder");
    run(m_connection, "INSERT OR IGNORE INTO folders(path) VALUES(?)", {cleanFolder(folder)});
}

void StudyIndex::removeFolder(const QString& folder) {
    const QString path = cleanFolder(folder);
    WriteTransaction transaction(m_connection);
    run(m_connection, "DELETE FROM folders WHERE path = ?", {path});
    run(m_connection, "DELETE FROM files WHERE folder = ?", {path});
    refreshThumbnails(m_connection);
    transaction.commit();
}

QStringList StudyIndex::folders() const {
    QSqlQuery q = run(m_connection, "SELECT path FROM folders ORDER BY path");
    QStringList out;
    while (q.next())
        out.append(q.value(0).toString());
    return out;
}

RescanReport StudyIndex::rescan(const QString& folderPath, const RescanProgress& progress,
                                const std::atomic<bool>* cancel) {
    const QString folder = cleanFolder(folderPath);
    RescanReport report;
    QHash<QString, KnownFile> known;
    for (QSqlQuery q =
             run(m_connection, "SELECT path, size, mtime FROM files WHERE folder = ?", {folder});
         q.next();)
        known.insert(q.value(0).toString(), {q.value(1).toLongLong(), q.value(2).toLongLong()});

    std::vector<FoundFile> found;
    for (QDirIterator it(folder, QDir::Files | QDir::Hidden, QDirIterator::Subdirectories);
         it.hasNext();) {
        const QFileInfo info(it.next());
        if (info.fileName() == QLatin1String(IncompleteMarker) || info.suffix() == QLatin1String("part"))
            continue; // the marker, and a writer's unfinished files (a killed retrieve's)
        found.push_back(
            {info.absoluteFilePath(), info.size(), info.lastModified().toMSecsSinceEpoch(), {}});
    }
    std::vector<size_t> toRead;
    for (size_t i = 0; i < found.size(); ++i) {
        const auto k = known.constFind(found[i].path);
        if (k != known.cend() && k->size == found[i].size && k->mtime == found[i].mtime)
            ++report.unchanged;
        else
            toRead.push_back(i);
    }
    // Headers on all cores, as the loader's scan reads them.
    std::atomic<int> done{report.unchanged};
    const int total = int(found.size());
    runInterleavedRows(
        int(toRead.size()), 0,
        [&](int row) {
            FoundFile& f = found[toRead[size_t(row)]];
            try {
                f.header = readDicomHeader(f.path.toStdString());
            } catch (const std::exception& e) { // unreadable: listed as skipped, never a stop
                f.header = DicomHeaderResult{DicomFileKind::Skipped, {}, e.what()};
            }
            const int n = ++done;
            if (progress)
                progress(n, total);
        },
        cancel, 8);
    report.cancelled = cancel && cancel->load();

    try {
        WriteTransaction transaction(m_connection);
        FileWriter writer(m_connection);
        for (size_t i : toRead) {
            if (!found[i].header)
                continue; // not reached before a cancel
            writer.write(folder, found[i]);
            ++report.headersRead;
            if (found[i].header->kind != DicomFileKind::Image)
                ++report.skipped;
        }
        if (!report.cancelled) { // a cancelled scan has not looked at everything: forget nothing
            QHash<QString, bool> seen;
            for (const FoundFile& f : found)
                seen.insert(f.path, true);
            for (auto k = known.cbegin(); k != known.cend(); ++k)
                if (!seen.contains(k.key())) {
                    run(m_connection, "DELETE FROM files WHERE path = ?", {k.key()});
                    ++report.removed;
                }
        }
        refreshThumbnails(m_connection);
        transaction.commit();
    } catch (const StudyIndexError& e) {
        throw StudyIndexError("the re-scan of " + folder.toStdString() +
                              " was not saved; the index keeps what it held before (" + e.what() + ")");
    }
    return report;
}

QString searchPattern(const QString& typed) {
    const QString t = typed.trimmed();
    if (t.isEmpty() || t.contains('*') || t.contains('?'))
        return t;
    return '*' + t + '*';
}

std::vector<IndexedSeries> StudyIndex::series(const StudyFilter& filter) const {
    QString where = "f.series_uid IS NOT NULL";
    QVariantList values;
    if (!filter.patient.isEmpty()) {
        where += " AND (f.patient_name LIKE ? ESCAPE '\\' OR f.patient_id LIKE ? ESCAPE '\\')";
        values << likePattern(filter.patient) << likePattern(filter.patient);
    }
    if (!filter.dateFrom.isEmpty()) {
        where += " AND f.study_date >= ?";
        values << filter.dateFrom;
    }
    if (!filter.dateTo.isEmpty()) {
        where += " AND f.study_date <= ?";
        values << filter.dateTo;
    }
    if (!filter.modality.isEmpty()) {
        where += " AND f.modality = ?";
        values << filter.modality;
    }
    QSqlQuery q = run(
        m_connection,
        "SELECT f.series_uid, f.study_uid, f.patient_name, f.patient_id, f.birth_date, "
        "f.study_date,"
        " f.study_description, f.modality, f.series_description, COUNT(*), MIN(f.path), "
        "MAX(f.path),"
        " t.png FROM files f LEFT JOIN thumbnails t ON t.series_uid = f.series_uid WHERE " +
            where +
            " GROUP BY f.series_uid, f.folder ORDER BY f.patient_name, f.patient_id, f.study_date, "
            "f.study_uid,"
            " f.series_description",
        values);
    std::vector<IndexedSeries> out;
    while (q.next()) {
        IndexedSeries s;
        s.seriesUid = q.value(0).toString();
        s.studyUid = q.value(1).toString();
        s.patientName = q.value(2).toString();
        s.patientId = q.value(3).toString();
        s.patientBirthDate = q.value(4).toString();
        s.studyDate = q.value(5).toString();
        s.studyDescription = q.value(6).toString();
        s.modality = q.value(7).toString();
        s.seriesDescription = q.value(8).toString();
        s.images = q.value(9).toInt();
        s.folder = commonFolder(q.value(10).toString(), q.value(11).toString());
        s.thumbnail = q.value(12).toByteArray();
        s.complete = !QFileInfo::exists(QDir(s.folder).filePath(IncompleteMarker));
        out.push_back(s);
    }
    return out;
}

QByteArray seriesThumbnail(const QStringList& files, int side) {
    if (files.isEmpty() || side < 1)
        return {};
    try {
        const DicomScan scan = scanDicom(files[files.size() / 2].toStdString());
        if (scan.series.empty())
            return {};
        const DicomVolume loaded = loadDicomSeries(scan.series.front());
        const Volume& v = loaded.volume;
        const int64_t slice = v.dims().z / 2;
        const SliceAxes axes; // the image's own rows and columns
        QImage image(side, side, QImage::Format_Grayscale8);
        renderSlice(v, axes, slice, fitSlice(v.geometry(), axes, side, side),
                    thumbnailWindow(v, slice, loaded.modality == "CT"), SliceInterpolation::Linear,
                    image.bits(), image.bytesPerLine(), side, side);
        QByteArray png;
        QBuffer buffer(&png);
        buffer.open(QIODevice::WriteOnly);
        image.save(&buffer, "PNG");
        return png;
    } catch (const std::exception&) { // no thumbnail is no reason to refuse the series
        return {};
    }
}

} // namespace fovea
