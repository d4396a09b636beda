#include "BrickFile.h"

#include <QCryptographicHash>
#include <QFile>
#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <string>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

namespace fovea {
namespace {

constexpr char Magic[8] = {'F', 'O', 'V', 'E', 'A', 'B', 'R', 'K'};
constexpr uint32_t Version = 1;
constexpr int64_t Side = BrickFileWriter::BrickSide;
constexpr int64_t BrickVoxels = Side * Side * Side;
constexpr int64_t BrickBytes = BrickVoxels * int64_t(sizeof(int16_t));
constexpr int64_t Page = 4096;

// Little-endian, as x86-64 writes it; the file is a cache of this machine's.
struct Header {
    char magic[8];
    uint32_t version;
    uint32_t brickSide;
    int64_t dims[3];
    double spacing[3], origin[3], direction[9];
    double valueScale, valueOffset;
    char key[72];
    int64_t brickCount;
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

int64_t bricksAlong(int64_t n) {
    return (n + Side - 1) / Side;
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
        throw InputError("cannot create the brick cache " + partPath(path).toStdString() + ": " +
                         errnoText());
    const int64_t bricks = bricksAlong(d.x) * bricksAlong(d.y) * bricksAlong(d.z);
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
    const int64_t bx = bricksAlong(d.x), by = bricksAlong(d.y);
    const int64_t dataOffset = dataOffsetFor(int64_t(m_checksums.size()));
    std::vector<int16_t> brick(static_cast<size_t>(BrickVoxels));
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
                throw InputError("cannot write the brick cache " + partPath(m_path).toStdString() +
                                 ": " + errnoText());
        }
    m_slabSlices = 0;
    ++m_slabIndex;
}

void BrickFileWriter::finish() {
    const Dims d = m_geometry.dims;
    if (m_nextSlice != d.z)
        throw InputError("brick file is missing slices " + std::to_string(m_nextSlice) + " to " +
                         std::to_string(d.z - 1));
    Header h{};
    std::memcpy(h.magic, Magic, sizeof Magic);
    h.version = Version;
    h.brickSide = uint32_t(Side);
    h.dims[0] = d.x, h.dims[1] = d.y, h.dims[2] = d.z;
    for (int a = 0; a < 3; ++a) {
        h.spacing[a] = m_geometry.spacing[a];
        h.origin[a] = m_geometry.origin[a];
    }
    std::memcpy(h.direction, m_geometry.direction.m, sizeof h.direction);
    h.valueScale = m_geometry.valueMap.scale;
    h.valueOffset = m_geometry.valueMap.offset;
    const QByteArray key = m_key.toLatin1();
    std::memcpy(h.key, key.constData(), size_t(key.size()));
    h.brickCount = int64_t(m_checksums.size());
    const int64_t tableBytes = h.brickCount * int64_t(sizeof(uint32_t));
    h.checksumsCrc = crcOf(m_checksums.data(), size_t(tableBytes));
    h.headerCrc = crcOf(&h, offsetof(Header, headerCrc));
    const std::string part = QFile::encodeName(partPath(m_path)).toStdString();
    if (!writeAll(m_file->fd, m_checksums.data(), tableBytes, Page) ||
        !writeAll(m_file->fd, &h, sizeof h, 0) || ::fsync(m_file->fd) != 0)
        throw InputError("cannot write the brick cache " + part + ": " + errnoText());
    m_file.reset();
    if (::rename(part.c_str(), QFile::encodeName(m_path).constData()) != 0)
        throw InputError("cannot move the brick cache into place: " + errnoText());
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

std::shared_ptr<const BrickFile> BrickFile::open(const QString& path, const QString& expectedKey) {
    const std::string name = QFile::encodeName(path).toStdString();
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
    if (h.version != Version || h.brickSide != uint32_t(Side))
        throw InputError("brick cache " + name + " is of another version (" +
                         std::to_string(h.version) + ")");
    h.key[sizeof h.key - 1] = 0;
    file->m_key = QString::fromLatin1(h.key);
    if (!expectedKey.isEmpty() && file->m_key != expectedKey)
        throw InputError("brick cache " + name + " belongs to another volume");
    const Dims d{h.dims[0], h.dims[1], h.dims[2]};
    if (d.x < 1 || d.y < 1 || d.z < 1 || d.x > (int64_t(1) << 24) || d.y > (int64_t(1) << 24) ||
        d.z > (int64_t(1) << 24))
        throw InputError("brick cache " + name + " has impossible dimensions");
    for (int a = 0; a < 3; ++a)
        file->m_bricks[a] = bricksAlong(d[a]);
    const int64_t bricks = file->m_bricks[0] * file->m_bricks[1] * file->m_bricks[2];
    if (h.brickCount != bricks)
        throw InputError("brick cache " + name + " has a corrupted header");
    if (bricks > int64_t(st.st_size) / BrickBytes) // before any size below can overflow
        throw InputError("brick cache " + name + " is truncated (" + std::to_string(st.st_size) +
                         " bytes for " + std::to_string(bricks) + " bricks)");
    file->m_dataOffset = dataOffsetFor(bricks);
    const int64_t expected = file->m_dataOffset + bricks * BrickBytes;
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

void BrickFile::read(const IndexBox& box, int16_t* out) const {
    if (box.empty())
        return;
    const Dims d = m_geometry.dims;
    for (int a = 0; a < 3; ++a)
        if (box.lo[a] < 0 || box.hi[a] >= d[a])
            throw InputError("brick cache read outside the volume");
    const int64_t wx = box.extent(0), wy = box.extent(1);
    std::vector<int16_t> brick(static_cast<size_t>(BrickVoxels));
    for (int64_t k = box.lo[2] / Side; k <= box.hi[2] / Side; ++k)
        for (int64_t j = box.lo[1] / Side; j <= box.hi[1] / Side; ++j)
            for (int64_t i = box.lo[0] / Side; i <= box.hi[0] / Side; ++i) {
                const int64_t index = i + m_bricks[0] * (j + m_bricks[1] * k);
                if (!readAll(m_fd, brick.data(), BrickBytes, m_dataOffset + index * BrickBytes))
                    throw InputError("cannot read brick " + std::to_string(index) +
                                     " of the brick cache " +
                                     QFile::encodeName(m_path).toStdString() + ": " + errnoText());
                if (crcOf(brick.data(), size_t(BrickBytes)) != m_checksums[size_t(index)])
                    throw InputError("brick " + std::to_string(index) + " of the brick cache " +
                                     QFile::encodeName(m_path).toStdString() + " is corrupted");
                const int64_t x0 = std::max(box.lo[0], i * Side),
                              x1 = std::min(box.hi[0], i * Side + Side - 1);
                const int64_t y0 = std::max(box.lo[1], j * Side),
                              y1 = std::min(box.hi[1], j * Side + Side - 1);
                const int64_t z0 = std::max(box.lo[2], k * Side),
                              z1 = std::min(box.hi[2], k * Side + Side - 1);
                for (int64_t z = z0; z <= z1; ++z)
                    for (int64_t y = y0; y <= y1; ++y)
                        std::copy_n(brick.data() + ((z - k * Side) * Side + (y - j * Side)) * Side +
                                        (x0 - i * Side),
                                    x1 - x0 + 1,
                                    out + ((z - box.lo[2]) * wy + (y - box.lo[1])) * wx +
                                        (x0 - box.lo[0]));
            }
}

} // namespace fovea
