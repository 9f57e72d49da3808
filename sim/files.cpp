#include "sim/files.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "sim/error.hpp"

namespace vdwgran {
namespace {

std::string os_error(const std::string& what) { return what + ": " + std::strerror(errno); }

std::string directory_of(const std::string& path) {
  const auto slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : path.substr(0, slash);
}

// A rename is only durable once the directory entry is on the disk too.
void fsync_directory(const std::string& path) {
  int fd = ::open(directory_of(path).c_str(), O_RDONLY | O_DIRECTORY);
  if (fd < 0) return;  // some file systems refuse directory descriptors: nothing more to do
  ::fsync(fd);
  ::close(fd);
}

void write_all(int fd, const char* data, std::size_t size, const std::string& path) {
  std::size_t done = 0;
  while (done < size) {
    ssize_t w = ::write(fd, data + done, size - done);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) throw OutputError(os_error("cannot write " + path));
    done += std::size_t(w);
  }
}

}  // namespace

void fsync_path(const std::string& path) {
  int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) throw OutputError(os_error("cannot open " + path + " to flush it"));
  const int rc = ::fsync(fd);
  const int saved = errno;
  ::close(fd);
  errno = saved;
  if (rc != 0) throw OutputError(os_error("cannot write " + path + " to the disk (fsync)"));
}

void rename_durably(const std::string& from, const std::string& to) {
  fsync_path(from);
  if (std::rename(from.c_str(), to.c_str()) != 0)
    throw OutputError(os_error("cannot rename " + from + " to " + to));
  fsync_directory(to);
}

void write_file_atomic(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) throw OutputError(os_error("cannot write " + tmp));
  try {
    write_all(fd, text.data(), text.size(), tmp);
    ::close(fd);
    fd = -1;
    rename_durably(tmp, path);
  } catch (...) {
    if (fd >= 0) ::close(fd);
    std::remove(tmp.c_str());  // never a half-written file left behind
    throw;
  }
}

void copy_file_atomic(const std::string& source, const std::string& dest) {
  const std::string tmp = dest + ".tmp";
  int in = ::open(source.c_str(), O_RDONLY);
  if (in < 0) throw std::runtime_error(os_error("cannot read " + source));
  int out = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (out < 0) {
    const int saved = errno;
    ::close(in);
    errno = saved;
    throw OutputError(os_error("cannot write " + tmp));
  }
  char buf[1 << 16];
  try {
    for (;;) {
      ssize_t r = ::read(in, buf, sizeof buf);
      if (r < 0 && errno == EINTR) continue;
      if (r < 0) throw std::runtime_error(os_error("read of " + source + " failed"));
      if (r == 0) break;
      write_all(out, buf, std::size_t(r), tmp);
    }
    ::close(in), ::close(out);
    in = out = -1;
    rename_durably(tmp, dest);
  } catch (...) {
    if (in >= 0) ::close(in);
    if (out >= 0) ::close(out);
    std::remove(tmp.c_str());  // never a half-written file left behind
    throw;
  }
}

void append_line(const std::string& path, const std::string& line) {
  int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  if (fd < 0) throw OutputError(os_error("cannot append to " + path));
  const std::string l = line + "\n";
  const off_t before = ::lseek(fd, 0, SEEK_END);
  ssize_t w;
  do w = ::write(fd, l.data(), l.size());  // one write with O_APPEND: lines never interleave
  while (w < 0 && errno == EINTR);
  const int saved = errno;
  if (w >= 0 && w != ssize_t(l.size()) && before >= 0)
    (void)::ftruncate(fd, before);  // no half line
  ::fsync(fd);
  ::close(fd);
  errno = w < 0 ? saved : ENOSPC;  // a short append: the disk is full
  if (w != ssize_t(l.size())) throw OutputError(os_error("cannot append to " + path));
}

}  // namespace vdwgran
