#include "AtomicFile.h"

#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <fcntl.h>
#include <unistd.h>

namespace fovea {
namespace {

QString failure(const QString& path, int error) {
    return QStringLiteral("cannot write %1: %2")
        .arg(path, QString::fromLocal8Bit(std::strerror(error)));
}

bool writeAll(int fd, const char* data, qsizetype size) {
    while (size > 0) {
        const ssize_t n = ::write(fd, data, size_t(size));
        if (n < 0 && errno == EINTR)
            continue;
        if (n <= 0)
            return false;
        data += n;
        size -= n;
    }
    return true;
}

} // namespace

QString writeFileAtomically(const QString& path, const QByteArray& bytes) {
    removeStalePartFiles(path); // a writer killed before: its part was never the file
    const QByteArray target = QFile::encodeName(path);
    const QByteArray part = target + '.' + QByteArray::number(qint64(::getpid())) + ".part";
    const int fd =
        ::open(part.constData(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC | O_NOFOLLOW, 0644);
    if (fd < 0)
        return failure(path, errno);
    const bool written = writeAll(fd, bytes.constData(), bytes.size()) && ::fsync(fd) == 0;
    const int writeError = errno;
    const bool closed = ::close(fd) == 0;
    if (!written || !closed) {
        const int error = !written ? writeError : errno;
        ::unlink(part.constData());
        return failure(path, error);
    }
    if (::rename(part.constData(), target.constData()) != 0) {
        const int error = errno;
        ::unlink(part.constData());
        return failure(path, error);
    }
    // The rename itself lasts only once the folder's entry is on disk.
    const QByteArray folder = QFile::encodeName(QFileInfo(path).absolutePath());
    if (const int dir = ::open(folder.constData(), O_RDONLY | O_DIRECTORY | O_CLOEXEC); dir >= 0) {
        ::fsync(dir);
        ::close(dir);
    }
    return {};
}

int removeStalePartFiles(const QString& path) {
    const QFileInfo target(path);
    return removeStalePartFilesIn(target.absolutePath(), target.fileName() + QStringLiteral(".*.part"));
}

int removeStalePartFilesIn(const QString& folder, const QString& pattern) {
    int removed = 0;
    for (const QFileInfo& part : QDir(folder).entryInfoList({pattern}, QDir::Files | QDir::Hidden)) {
        const QStringList fields = part.fileName().split('.'); // ….<pid>.part
        bool ok = false;
        const long pid = fields.size() >= 3 ? fields[fields.size() - 2].toLong(&ok) : 0;
        const bool dead = !ok || pid <= 0 || (::kill(pid_t(pid), 0) != 0 && errno == ESRCH);
        if (dead && QFile::remove(part.filePath()))
            ++removed;
    }
    return removed;
}

} // namespace fovea
