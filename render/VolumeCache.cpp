#include "VolumeCache.h"

#include "AtomicFile.h"

#include "BrickFile.h"

#include <QDateTime>
#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <algorithm>
#include <cerrno>
#include <fcntl.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <csignal>
#include <unistd.h>

namespace fovea {
namespace {

// Part of every identity: raise it when a loader's voxels for the same
// source change, so caches of the old code are not reused.
constexpr const char* CacheGeneration = "fovea volume cache 1";

QString cacheFolder() {
    return QString::fromStdString(voxelStoragePolicy().cacheFolder);
}

// Least recently used files go until `needed` fits with a tenth of the disk free.
void makeRoom(const QDir& dir, int64_t needed) {
    struct statvfs fs {};
    if (::statvfs(QFile::encodeName(dir.path()).constData(), &fs) != 0)
        return; // the build's own check names the folder
    std::vector<CacheFile> files;
    for (const QFileInfo& f : dir.entryInfoList({QStringLiteral("*.fvb")}, QDir::Files))
        files.push_back({f.filePath().toStdString(), f.size(), f.lastModified().toMSecsSinceEpoch()});
    const int64_t block = int64_t(fs.f_frsize);
    for (const std::string& path :
         filesToEvict(std::move(files), needed, int64_t(fs.f_bavail) * block, int64_t(fs.f_blocks) * block))
        QFile::remove(QString::fromStdString(path));
}

} // namespace

std::vector<std::string> filesToEvict(std::vector<CacheFile> files, int64_t needed, int64_t freeBytes,
                                      int64_t diskBytes) {
    std::sort(files.begin(), files.end(),
              [](const CacheFile& a, const CacheFile& b) { return a.lastUsedMs < b.lastUsedMs; });
    std::vector<std::string> evicted;
    for (const CacheFile& f : files) {
        if (freeBytes - needed >= diskBytes / 10)
            break;
        evicted.push_back(f.path);
        freeBytes += f.bytes;
    }
    return evicted;
}

std::string fileIdentity(const std::string& path) {
    const QFileInfo info(QString::fromStdString(path));
    return info.absoluteFilePath().toStdString() + " " + std::to_string(info.size()) + " " +
           std::to_string(info.lastModified().toMSecsSinceEpoch()) + ";";
}

const char* cacheUseName(CacheUse use) {
    switch (use) {
    case CacheUse::Built:
        return "built";
    case CacheUse::Reused:
        return "reused";
    case CacheUse::None:
        break;
    }
    return "none";
}

CachedVolume::CachedVolume(const std::string& identity, const VolumeGeometry& geometry,
                           const std::atomic<bool>* cancel, SliceProgress progress)
    : m_cancel(cancel), m_progress(std::move(progress)) {
    const VoxelGrid grid(geometry.dims);
    const QString folder = cacheFolder();
    if (folder.isEmpty() || !voxelsGoToDisk(grid.voxelCount())) {
        m_volume = Volume(geometry.dims);
        m_volume.spacing = geometry.spacing;
        m_volume.origin = geometry.origin;
        m_volume.direction = geometry.direction;
        m_volume.valueMap = geometry.valueMap;
        return;
    }
    // The value map is the loader's finding, not part of what is asked for.
    VolumeGeometry placed = geometry;
    placed.valueMap = {};
    const QString key =
        brickCacheKey(QString::fromStdString(CacheGeneration + ("|" + identity)), placed);
    const QDir dir(folder);
    const QString path = dir.filePath(key + QStringLiteral(".fvb"));
    removeStalePartFilesIn(dir.path(), key + QStringLiteral(".fvb.*.part")); // builds killed before
    if (QFile::exists(path) && tryReuse(path.toStdString(), placed, key.toStdString()))
        return;
    if (m_cancel && m_cancel->load())
        throw InputError("loading was cancelled");
    makeRoom(dir, grid.voxelCount() * int64_t(sizeof(int16_t)));
    const QString part = path + QStringLiteral(".%1.part").arg(::getpid());
    m_builder = std::make_unique<SlabFileBuilder>(path, part, geometry, key);
    m_use = CacheUse::Built;
}

CachedVolume::~CachedVolume() = default;

Volume& CachedVolume::volume() {
    return m_builder ? m_builder->volume() : m_volume;
}

bool CachedVolume::tryReuse(const std::string& path, const VolumeGeometry& placed,
                            const std::string& key) {
    const QString file = QString::fromStdString(path);
    try {
        const auto cache = BrickFile::open(file, QString::fromStdString(key));
        VolumeGeometry found = cache->geometry();
        found.valueMap = {};
        const VolumeGeometry& g = placed;
        if (!(found.dims == g.dims && found.spacing == g.spacing && found.origin == g.origin &&
              found.direction == g.direction))
            throw InputError("it holds another geometry");
        Volume volume = cache->mapVolume(m_cancel, m_progress);
        if (volume.isEmpty())
            throw InputError("loading was cancelled");
        m_volume = std::move(volume);
        m_notes = cache->notes();
        m_use = CacheUse::Reused;
        ::utimensat(AT_FDCWD, path.c_str(), nullptr, 0); // used now: the last to make room
        return true;
    } catch (const BrickFileMapError& e) {
        // Not the file's fault: it stays until the new build replaces it.
        m_notes.push_back(std::string("the cached copy of this volume could not be used and is built again: ") +
                          e.what());
        return false;
    } catch (const InputError& e) {
        if (m_cancel && m_cancel->load())
            throw InputError("loading was cancelled");
        QFile::remove(file);
        m_notes.push_back(
            std::string("the cached copy of this volume was discarded and is rebuilt: ") +
            e.what());
        return false;
    }
}

Volume CachedVolume::finish(const std::vector<std::string>& warnings) {
    if (m_builder) {
        if (!m_builder->finish(warnings, m_cancel, m_progress)) {
            m_builder.reset(); // and its part file
            throw InputError("loading was cancelled");
        }
        m_volume = m_builder->takeVolume();
        m_builder.reset();
    }
    return std::move(m_volume);
}

CacheFolderUse volumeCacheUse() {
    CacheFolderUse use;
    const QString folder = cacheFolder();
    if (folder.isEmpty())
        return use;
    for (const QFileInfo& f : QDir(folder).entryInfoList({QStringLiteral("*.fvb")}, QDir::Files)) {
        ++use.files;
        use.bytes += f.size();
    }
    return use;
}

CacheFolderUse removeCachedVolumes() {
    CacheFolderUse removed;
    const QString folder = cacheFolder();
    if (folder.isEmpty())
        return removed;
    const QDir dir(folder);
    for (const QFileInfo& f : dir.entryInfoList({QStringLiteral("*.fvb")}, QDir::Files)) {
        const int64_t bytes = f.size();
        if (QFile::remove(f.filePath())) {
            ++removed.files;
            removed.bytes += bytes;
        }
    }
    removeStalePartFilesIn(dir.path(), QStringLiteral("*.fvb.*.part"));
    return removed;
}

} // namespace fovea
