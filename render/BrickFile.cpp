#include "BrickFile.h"

#include "ParallelRows.h"

#include <QCryptographicHash>
#include <QFile>
#include <QFileInfo>
#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <string>
#include <sys/mman.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>
#include <zlib.h>

namespace fovea {
namespace {

constexpr char Magic[8] = {'F', 'O', 'V', 'E', 'A', 'B', 'R', 'K'};
constexpr uint32_t Version = 2;
constexpr int64_t Side = BrickFileWriter::BrickSide;
constexpr int64_t Page = 4096;
// A brick is read whole to check it; a crafted header cannot ask for more.
constexpr int64_t MaxBrickBytes = int64_t(1) << 30;

// Little-endian, as x86-64 writes it; the file is a cache of this machine's.
struct Header {
    char magic[8];
    uint32_t version;
    uint32_t reserved;
    int64_t dims[3];
    int64_t brick[3]; // voxels per brick along each axis
    double spacing[3], origin[3], direction[9];
    double valueScale, valueOffset;
    char key[72];
    int64_t brickCount;
    int64_t notesBytes;    // UTF-8 lines after the bricks
    uint32_t notesCrc;     // of the notes
    uint32_t checksumsCrc; // of the checksum table
    uint32_t headerCrc;    // of every byte above
};
static_assert(sizeof(Header) < Page);

uint32_t crcOf(const void* data, size_t bytes) {
    uLong crc = crc32(0L, Z_NULL, 0);
    const auto* p = static_cast<const Bytef*>(data);
    while (bytes > 0) {
        const uInt chunk = uInt(std::min<size_t>(bytes, size_t(1) << 30));
        crc = crc32(crc, p, chunk);
        p += chunk;
        bytes -= chunk;
    }
    return uint32_t(crc);
}

// The CRC of `bytes` zero bytes appended to `crc`.
uLong crcOfZeros(uLong crc, int64_t bytes) {
    static const std::vector<Bytef> zeros(size_t(1) << 20, 0);
    for (; bytes > 0; bytes -= int64_t(zeros.size()))
        crc = crc32(crc, zeros.data(), uInt(std::min<int64_t>(bytes, int64_t(zeros.size()))));
    return crc;
}

// The CRC-32 of slab `s` of slabs of `slab` slices of `volume`, the slices
// past its end read as the zeros the file holds there.
uint32_t slabCrc(const Volume& volume, int64_t slab, int64_t s) {
    const Dims d = volume.dims();
    const int64_t sliceBytes = d.x * d.y * int64_t(sizeof(int16_t));
    const int64_t z0 = s * slab, count = std::min(slab, d.z - z0);
    uLong crc = crc32(0L, Z_NULL, 0);
    const auto* p = reinterpret_cast<const Bytef*>(volume.data()) + z0 * sliceBytes;
    for (int64_t z = 0; z < count; ++z)
        crc = crc32(crc, p + z * sliceBytes, uInt(sliceBytes));
    return uint32_t(crcOfZeros(crc, (slab - count) * sliceBytes));
}

// Slabs checked so far, told as slices to a progress callback.
class SlabCounter {
  public:
    SlabCounter(int64_t slices, int64_t slab, const SliceProgress& progress)
        : m_slices(slices), m_slab(slab), m_progress(progress) {}
    void slabDone() {
        const int64_t done = (m_done += 1) * m_slab;
        if (m_progress)
            m_progress(std::min(done, m_slices), m_slices);
    }

  private:
    int64_t m_slices, m_slab;
    const SliceProgress& m_progress;
    std::atomic<int64_t> m_done{0};
};

int64_t bricksAlong(int64_t n, int64_t side) {
    return (n + side - 1) / side;
}
int64_t roundUp(int64_t bytes) {
    return (bytes + Page - 1) / Page * Page;
}
int64_t dataOffsetFor(int64_t brickCount) {
    return Page + roundUp(brickCount * int64_t(sizeof(uint32_t)));
}

std::string errnoText() {
    return std::strerror(errno);
}

// Every byte through pread or pwrite, across interruptions and short transfers.
template <typename Bytes, typename Transfer>
bool transferAll(Bytes* data, int64_t bytes, int64_t offset, Transfer transfer) {
    while (bytes > 0) {
        const ssize_t n = transfer(data, size_t(bytes), off_t(offset));
        if (n < 0 && errno == EINTR)
            continue;
        if (n <= 0)
            return false;
        data += n, bytes -= n, offset += n;
    }
    return true;
}
bool writeAll(int fd, const void* data, int64_t bytes, int64_t offset) {
    return transferAll(static_cast<const char*>(data), bytes, offset,
                       [fd](const char* p, size_t n, off_t at) { return ::pwrite(fd, p, n, at); });
}
bool readAll(int fd, void* data, int64_t bytes, int64_t offset) {
    return transferAll(static_cast<char*>(data), bytes, offset,
                       [fd](char* p, size_t n, off_t at) { return ::pread(fd, p, n, at); });
}

QString partPath(const QString& path) {
    return path + QStringLiteral(".part");
}

std::string nameOf(const QString& path) {
    return QFile::encodeName(path).toStdString();
}

int64_t brickBytesOf(const int64_t brick[3]) {
    return brick[0] * brick[1] * brick[2] * int64_t(sizeof(int16_t));
}

// The notes as stored: each line ended by a newline.
QByteArray notesBlob(const std::vector<std::string>& notes) {
    QByteArray blob;
    for (const std::string& n : notes)
        blob += QByteArray::fromStdString(n) + '\n';
    return blob;
}

Header makeHeader(const VolumeGeometry& g, const int64_t brick[3], const QString& key) {
    Header h{};
    std::memcpy(h.magic, Magic, sizeof Magic);
    h.version = Version;
    h.dims[0] = g.dims.x, h.dims[1] = g.dims.y, h.dims[2] = g.dims.z;
    for (int a = 0; a < 3; ++a) {
        h.brick[a] = brick[a];
        h.spacing[a] = g.spacing[a];
        h.origin[a] = g.origin[a];
    }
    std::memcpy(h.direction, g.direction.m, sizeof h.direction);
    h.valueScale = g.valueMap.scale;
    h.valueOffset = g.valueMap.offset;
    const QByteArray k = key.toLatin1();
    std::memcpy(h.key, k.constData(), std::min(size_t(k.size()), sizeof h.key - 1));
    return h;
}

// The checksum table, the notes at `notesOffset` and the header, synced, and
// the part file renamed into place: until then `path` does not exist.
void commitFile(int fd, const QString& part, const QString& path, Header h,
                const std::vector<uint32_t>& checksums, const QByteArray& notes, int64_t notesOffset) {
    h.brickCount = int64_t(checksums.size());
    h.notesBytes = notes.size();
    h.notesCrc = crcOf(notes.constData(), size_t(notes.size()));
    const int64_t tableBytes = h.brickCount * int64_t(sizeof(uint32_t));
    h.checksumsCrc = crcOf(checksums.data(), size_t(tableBytes));
    h.headerCrc = crcOf(&h, offsetof(Header, headerCrc));
    if (!writeAll(fd, checksums.data(), tableBytes, Page) ||
        !writeAll(fd, notes.constData(), notes.size(), notesOffset) ||
        ::ftruncate(fd, off_t(notesOffset + notes.size())) != 0 || !writeAll(fd, &h, sizeof h, 0) ||
        ::fsync(fd) != 0)
        throw InputError("cannot write the brick cache " + nameOf(part) + ": " + errnoText());
    if (::rename(QFile::encodeName(part).constData(), QFile::encodeName(path).constData()) != 0)
        throw InputError("cannot move the brick cache " + nameOf(path) + " into place: " + errnoText());
}

} // namespace

QString brickCacheKey(const QString& identity, const VolumeGeometry& g) {
    QCryptographicHash hash(QCryptographicHash::Sha256);
    hash.addData(identity.toUtf8());
    auto add = [&](const void* p, size_t n) {
        hash.addData(QByteArrayView(static_cast<const char*>(p), qsizetype(n)));
    };
    const int64_t dims[3] = {g.dims.x, g.dims.y, g.dims.z};
    add(dims, sizeof dims);
    for (int a = 0; a < 3; ++a) {
        const double values[2] = {g.spacing[a], g.origin[a]};
        add(values, sizeof values);
    }
    add(g.direction.m, sizeof g.direction.m);
    add(&g.valueMap.scale, sizeof(double));
    add(&g.valueMap.offset, sizeof(double));
    return QString::fromLatin1(hash.result().toHex().left(64));
}

struct BrickFileWriter::File {
    int fd = -1;
    ~File() {
        if (fd >= 0)
            ::close(fd);
    }
};

BrickFileWriter::BrickFileWriter(const QString& path, const VolumeGeometry& geometry,
                                 const QString& key)
    : m_file(std::make_unique<File>()), m_geometry(geometry), m_path(path), m_key(key) {
    const Dims d = geometry.dims;
    if (d.x < 1 || d.y < 1 || d.z < 1)
        throw InputError("a brick file needs a volume of at least one voxel");
    if (key.toLatin1().size() >= qsizetype(sizeof(Header::key)))
        throw InputError("brick cache key too long");
    m_file->fd = ::open(QFile::encodeName(partPath(path)).constData(),
                        O_CREAT | O_TRUNC | O_WRONLY | O_CLOEXEC, 0644);
    if (m_file->fd < 0)
        throw InputError("cannot create the brick cache " + nameOf(partPath(path)) + ": " +
                         errnoText());
    const int64_t bricks = bricksAlong(d.x, Side) * bricksAlong(d.y, Side) * bricksAlong(d.z, Side);
    m_checksums.assign(size_t(bricks), 0);
    m_slab.assign(size_t(d.x * d.y * Side), 0);
}

BrickFileWriter::~BrickFileWriter() {
    if (!m_finished) {
        m_file.reset();
        ::unlink(QFile::encodeName(partPath(m_path)).constData());
    }
}

void BrickFileWriter::addSlices(int64_t z0, int64_t count, const int16_t* voxels) {
    const Dims d = m_geometry.dims;
    if (z0 != m_nextSlice || count < 0 || z0 + count > d.z)
        throw InputError("brick file slices out of order");
    const int64_t sliceVoxels = d.x * d.y;
    for (int64_t s = 0; s < count; ++s) {
        std::copy_n(voxels + s * sliceVoxels, sliceVoxels,
                    m_slab.data() + m_slabSlices * sliceVoxels);
        ++m_slabSlices;
        ++m_nextSlice;
        if (m_slabSlices == Side || m_nextSlice == d.z)
            writeSlab();
    }
}

// The bricks of one z-row of bricks, zero beyond the volume's edges.
void BrickFileWriter::writeSlab() {
    const Dims d = m_geometry.dims;
    const int64_t bx = bricksAlong(d.x, Side), by = bricksAlong(d.y, Side);
    const int64_t dataOffset = dataOffsetFor(int64_t(m_checksums.size()));
    constexpr int64_t BrickBytes = Side * Side * Side * int64_t(sizeof(int16_t));
    std::vector<int16_t> brick(static_cast<size_t>(Side * Side * Side));
    for (int64_t j = 0; j < by; ++j)
        for (int64_t i = 0; i < bx; ++i) {
            std::fill(brick.begin(), brick.end(), int16_t(0));
            const int64_t x0 = i * Side, y0 = j * Side;
            const int64_t w = std::min(Side, d.x - x0), h = std::min(Side, d.y - y0);
            for (int64_t z = 0; z < m_slabSlices; ++z)
                for (int64_t y = 0; y < h; ++y)
                    std::copy_n(m_slab.data() + (z * d.y + y0 + y) * d.x + x0, w,
                                brick.data() + (z * Side + y) * Side);
            const int64_t index = i + bx * (j + by * m_slabIndex);
            m_checksums[size_t(index)] = crcOf(brick.data(), size_t(BrickBytes));
            if (!writeAll(m_file->fd, brick.data(), BrickBytes, dataOffset + index * BrickBytes))
                throw InputError("cannot write the brick cache " + nameOf(partPath(m_path)) + ": " +
                                 errnoText());
        }
    m_slabSlices = 0;
    ++m_slabIndex;
}

void BrickFileWriter::finish() {
    const Dims d = m_geometry.dims;
    if (m_nextSlice != d.z)
        throw InputError("brick file is missing slices " + std::to_string(m_nextSlice) + " to " +
                         std::to_string(d.z - 1));
    const int64_t brick[3] = {Side, Side, Side};
    const int64_t bricks = int64_t(m_checksums.size());
    commitFile(m_file->fd, partPath(m_path), m_path, makeHeader(m_geometry, brick, m_key),
               m_checksums, {}, dataOffsetFor(bricks) + bricks * brickBytesOf(brick));
    m_file.reset();
    m_finished = true;
}

bool writeBrickFile(const QString& path, const Volume& volume, const QString& key,
                    const std::atomic<bool>* cancel) {
    BrickFileWriter writer(path, volume.geometry(), key);
    const Dims d = volume.dims();
    for (int64_t z = 0; z < d.z; z += Side) {
        if (cancel && cancel->load())
            return false; // the writer removes its part file
        const int64_t count = std::min(Side, d.z - z);
        writer.addSlices(z, count, volume.data() + z * d.x * d.y);
    }
    writer.finish();
    return true;
}

int64_t SlabFileBuilder::slabSlices(int64_t sliceBytes) {
    constexpr int64_t SlabBytes = int64_t(256) << 20;
    return std::clamp<int64_t>(SlabBytes / std::max<int64_t>(sliceBytes, 1), 1, Side);
}

SlabFileBuilder::SlabFileBuilder(const QString& path, const QString& part, const VolumeGeometry& g,
                                 const QString& key)
    : m_path(path), m_part(part), m_key(key) {
    const VoxelGrid grid(g.dims);
    const int64_t sliceBytes = g.dims.x * g.dims.y * int64_t(sizeof(int16_t));
    if (sliceBytes > MaxBrickBytes)
        throw InputError("slices of " + formatBytes(sliceBytes) + " are too large for the volume cache");
    if (key.toLatin1().size() >= qsizetype(sizeof(Header::key)))
        throw InputError("brick cache key too long");
    m_slab = slabSlices(sliceBytes);
    const int64_t slabs = bricksAlong(g.dims.z, m_slab);
    m_dataOffset = dataOffsetFor(slabs);
    const int64_t fileBytes = m_dataOffset + slabs * m_slab * sliceBytes;
    const std::string folder = QFile::encodeName(QFileInfo(path).absolutePath()).toStdString();
    struct statvfs fs {};
    if (::statvfs(folder.c_str(), &fs) != 0)
        throw InputError("the volume cache folder " + folder + " cannot be used: " + errnoText());
    const int64_t free = int64_t(fs.f_bavail) * int64_t(fs.f_frsize);
    if (fileBytes > free)
        throw InputError("volume of " + formatBytes(grid.voxelCount() * 2) +
                         " exceeds the memory budget and needs " + formatBytes(fileBytes) +
                         " of disk in " + folder + ", which has " + formatBytes(free) + " free");
    m_fd = ::open(QFile::encodeName(part).constData(), O_CREAT | O_TRUNC | O_RDWR | O_CLOEXEC, 0644);
    if (m_fd < 0)
        throw InputError("cannot create the volume cache file " + nameOf(part) + ": " + errnoText());
    // Blocks reserved up front: a full disk is this error, not a SIGBUS later.
    const int reserved = ::posix_fallocate(m_fd, 0, off_t(fileBytes));
    const size_t voxelBytes = size_t(grid.voxelCount()) * sizeof(int16_t);
    void* memory = reserved == 0 ? ::mmap(nullptr, voxelBytes, PROT_READ | PROT_WRITE, MAP_SHARED,
                                          m_fd, off_t(m_dataOffset))
                                 : MAP_FAILED;
    if (memory == MAP_FAILED) {
        const int error = reserved != 0 ? reserved : errno;
        ::close(m_fd);
        ::unlink(QFile::encodeName(part).constData());
        throw InputError("cannot reserve " + formatBytes(fileBytes) + " in " + folder +
                         " for the volume cache: " + std::strerror(error));
    }
    m_volume = Volume::adoptMapping(g.dims, static_cast<int16_t*>(memory), voxelBytes);
    m_volume.spacing = g.spacing;
    m_volume.origin = g.origin;
    m_volume.direction = g.direction;
    m_volume.valueMap = g.valueMap;
}

SlabFileBuilder::~SlabFileBuilder() {
    if (m_fd >= 0)
        ::close(m_fd);
    if (!m_finished)
        ::unlink(QFile::encodeName(m_part).constData());
}

bool SlabFileBuilder::finish(const std::vector<std::string>& notes, const std::atomic<bool>* cancel,
                             const SliceProgress& progress) {
    const Dims d = m_volume.dims();
    const int64_t slabs = bricksAlong(d.z, m_slab);
    std::vector<uint32_t> checksums(size_t(slabs), 0);
    SlabCounter counted(d.z, m_slab, progress);
    runInterleavedRows(
        int(slabs), 0,
        [&](int s) {
            checksums[size_t(s)] = slabCrc(m_volume, m_slab, s);
            m_volume.releaseResidentPages(int64_t(s) * m_slab, int64_t(s + 1) * m_slab);
            counted.slabDone();
        },
        cancel);
    if (cancel && cancel->load())
        return false;
    const int64_t brick[3] = {d.x, d.y, m_slab};
    if (::msync(m_volume.data(), size_t(m_volume.byteCount()), MS_SYNC) != 0)
        throw InputError("cannot write the volume cache file " + nameOf(m_part) + ": " + errnoText());
    commitFile(m_fd, m_part, m_path, makeHeader(m_volume.geometry(), brick, m_key), checksums,
               notesBlob(notes), m_dataOffset + slabs * brickBytesOf(brick));
    m_finished = true;
    return true;
}

std::shared_ptr<const BrickFile> BrickFile::open(const QString& path, const QString& expectedKey) {
    const std::string name = nameOf(path);
    std::shared_ptr<BrickFile> file(new BrickFile);
    file->m_path = path;
    file->m_fd = ::open(name.c_str(), O_RDONLY | O_CLOEXEC);
    if (file->m_fd < 0)
        throw InputError("cannot open the brick cache " + name + ": " + errnoText());
    Header h{};
    struct stat st {};
    if (::fstat(file->m_fd, &st) != 0 || !readAll(file->m_fd, &h, sizeof h, 0))
        throw InputError("brick cache " + name + " is truncated (no header)");
    if (std::memcmp(h.magic, Magic, sizeof Magic) != 0)
        throw InputError(name + " is not a Fovea brick cache");
    if (h.headerCrc != crcOf(&h, offsetof(Header, headerCrc)))
        throw InputError("brick cache " + name + " has a corrupted header");
    if (h.version != Version)
        throw InputError("brick cache " + name + " is of another version (" +
                         std::to_string(h.version) + ")");
    h.key[sizeof h.key - 1] = 0;
    file->m_key = QString::fromLatin1(h.key);
    if (!expectedKey.isEmpty() && file->m_key != expectedKey)
        throw InputError("brick cache " + name + " belongs to another volume");
    const Dims d{h.dims[0], h.dims[1], h.dims[2]};
    constexpr int64_t MaxSide = int64_t(1) << 24;
    for (int a = 0; a < 3; ++a)
        if (d[a] < 1 || d[a] > MaxSide || h.brick[a] < 1 || h.brick[a] > MaxSide)
            throw InputError("brick cache " + name + " has impossible dimensions");
    if (h.brick[0] > MaxBrickBytes / h.brick[1] / h.brick[2] / int64_t(sizeof(int16_t)))
        throw InputError("brick cache " + name + " has impossible bricks");
    for (int a = 0; a < 3; ++a) {
        file->m_brick[a] = h.brick[a];
        file->m_bricks[a] = bricksAlong(d[a], h.brick[a]);
    }
    const int64_t brickBytes = brickBytesOf(file->m_brick);
    const int64_t bricks = file->m_bricks[0] * file->m_bricks[1] * file->m_bricks[2];
    if (h.brickCount != bricks || h.notesBytes < 0 || h.notesBytes > (int64_t(1) << 20))
        throw InputError("brick cache " + name + " has a corrupted header");
    if (bricks > int64_t(st.st_size) / brickBytes) // before any size below can overflow
        throw InputError("brick cache " + name + " is truncated (" + std::to_string(st.st_size) +
                         " bytes for " + std::to_string(bricks) + " bricks)");
    file->m_dataOffset = dataOffsetFor(bricks);
    const int64_t notesOffset = file->m_dataOffset + bricks * brickBytes;
    const int64_t expected = notesOffset + h.notesBytes;
    if (int64_t(st.st_size) != expected)
        throw InputError("brick cache " + name + " is " +
                         (int64_t(st.st_size) < expected ? "truncated" : "too long") + " (" +
                         std::to_string(st.st_size) + " bytes, " + std::to_string(expected) +
                         " expected)");
    file->m_checksums.assign(size_t(bricks), 0);
    if (!readAll(file->m_fd, file->m_checksums.data(), bricks * int64_t(sizeof(uint32_t)), Page) ||
        crcOf(file->m_checksums.data(), file->m_checksums.size() * sizeof(uint32_t)) !=
            h.checksumsCrc)
        throw InputError("brick cache " + name + " has a corrupted checksum table");
    QByteArray notes(qsizetype(h.notesBytes), '\0');
    if (!readAll(file->m_fd, notes.data(), notes.size(), notesOffset) ||
        crcOf(notes.constData(), size_t(notes.size())) != h.notesCrc)
        throw InputError("brick cache " + name + " has corrupted notes");
    for (const QByteArray& line : notes.split('\n'))
        if (!line.isEmpty())
            file->m_notes.push_back(line.toStdString());
    VolumeGeometry& g = file->m_geometry;
    g.dims = d;
    for (int a = 0; a < 3; ++a) {
        g.spacing[a] = h.spacing[a];
        g.origin[a] = h.origin[a];
    }
    std::memcpy(g.direction.m, h.direction, sizeof h.direction);
    g.valueMap = {h.valueScale, h.valueOffset};
    return file;
}

BrickFile::~BrickFile() {
    if (m_fd >= 0)
        ::close(m_fd);
}

bool BrickFile::isSlabFile() const {
    const Dims d = m_geometry.dims;
    return m_brick[0] == d.x && m_brick[1] == d.y;
}

Volume BrickFile::mapVolume(const std::atomic<bool>* cancel, const SliceProgress& progress) const {
    if (!isSlabFile())
        throw InputError("brick cache " + nameOf(m_path) + " is not a slab file");
    const Dims d = m_geometry.dims;
    const size_t voxelBytes = size_t(VoxelGrid(d).voxelCount()) * sizeof(int16_t);
    // Read-only: a writable private mapping would be charged against the
    // commit limit in full, and 32 GiB on a 24 GiB machine is refused.
    void* memory = ::mmap(nullptr, voxelBytes, PROT_READ, MAP_SHARED, m_fd, off_t(m_dataOffset));
    if (memory == MAP_FAILED)
        throw BrickFileMapError("cannot map the volume cache " + nameOf(m_path) + ": " + errnoText());
    Volume volume = Volume::adoptMapping(d, static_cast<int16_t*>(memory), voxelBytes);
    volume.spacing = m_geometry.spacing;
    volume.origin = m_geometry.origin;
    volume.direction = m_geometry.direction;
    volume.valueMap = m_geometry.valueMap;
    const int64_t slab = m_brick[2];
    std::atomic<int64_t> corrupted{-1};
    SlabCounter counted(d.z, slab, progress);
    runInterleavedRows(
        int(m_bricks[2]), 0,
        [&](int s) {
            if (slabCrc(volume, slab, s) != m_checksums[size_t(s)])
                corrupted = s;
            volume.releaseResidentPages(int64_t(s) * slab, int64_t(s + 1) * slab);
            counted.slabDone();
        },
        cancel);
    if (corrupted >= 0)
        throw InputError("slab " + std::to_string(corrupted.load()) + " of the volume cache " +
                         nameOf(m_path) + " is corrupted");
    if (cancel && cancel->load())
        return {};
    return volume;
}

void BrickFile::read(const IndexBox& box, int16_t* out) const {
    if (box.empty())
        return;
    const Dims d = m_geometry.dims;
    for (int a = 0; a < 3; ++a)
        if (box.lo[a] < 0 || box.hi[a] >= d[a])
            throw InputError("brick cache read outside the volume");
    const int64_t wx = box.extent(0), wy = box.extent(1);
    const int64_t bx = m_brick[0], by = m_brick[1], bz = m_brick[2];
    const int64_t brickBytes = brickBytesOf(m_brick);
    std::vector<int16_t> brick(size_t(bx * by * bz));
    for (int64_t k = box.lo[2] / bz; k <= box.hi[2] / bz; ++k)
        for (int64_t j = box.lo[1] / by; j <= box.hi[1] / by; ++j)
            for (int64_t i = box.lo[0] / bx; i <= box.hi[0] / bx; ++i) {
                const int64_t index = i + m_bricks[0] * (j + m_bricks[1] * k);
                if (!readAll(m_fd, brick.data(), brickBytes, m_dataOffset + index * brickBytes))
                    throw InputError("cannot read brick " + std::to_string(index) +
                                     " of the brick cache " + nameOf(m_path) + ": " + errnoText());
                if (crcOf(brick.data(), size_t(brickBytes)) != m_checksums[size_t(index)])
                    throw InputError("brick " + std::to_string(index) + " of the brick cache " +
                                     nameOf(m_path) + " is corrupted");
                const int64_t x0 = std::max(box.lo[0], i * bx), x1 = std::min(box.hi[0], i * bx + bx - 1);
                const int64_t y0 = std::max(box.lo[1], j * by), y1 = std::min(box.hi[1], j * by + by - 1);
                const int64_t z0 = std::max(box.lo[2], k * bz), z1 = std::min(box.hi[2], k * bz + bz - 1);
                for (int64_t z = z0; z <= z1; ++z)
                    for (int64_t y = y0; y <= y1; ++y)
                        std::copy_n(brick.data() + ((z - k * bz) * by + (y - j * by)) * bx + (x0 - i * bx),
                                    x1 - x0 + 1,
                                    out + ((z - box.lo[2]) * wy + (y - box.lo[1])) * wx + (x0 - box.lo[0]));
            }
}

} // namespace fovea
