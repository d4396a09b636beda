#pragma once

#include <string>

namespace fovea {

// A read-only descriptor of a regular file, or nothing. A FIFO, a device or
// a socket named as a file would block open() or read() for ever (a FIFO
// with no writer never answers), so the file is opened with O_NONBLOCK,
// checked with fstat, and only then switched back to blocking reads. Every
// reader of a user-given path opens through this.
class RegularFile {
  public:
    explicit RegularFile(const std::string& path);
    ~RegularFile();
    RegularFile(const RegularFile&) = delete;
    RegularFile& operator=(const RegularFile&) = delete;

    bool ok() const { return m_fd >= 0; }
    int fd() const { return m_fd; }
    long long size() const { return m_size; }
    // Why it is not open, in plain words ("is not a regular file (a FIFO, a
    // device or a socket)", "cannot be opened: No such file or directory").
    const std::string& error() const { return m_error; }

  private:
    int m_fd = -1;
    long long m_size = 0;
    std::string m_error;
};

} // namespace fovea
