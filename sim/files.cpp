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
    if (w <= 0) throw std::runtime_error(os_error("write to " + path + " failed"));
    done += std::size_t(w);
  }
}

}  // namespace

void fsync_path(const std::string& path) {
  int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) throw std::runtime_error(os_error("cannot open " + path + " to flush it"));
  const int rc = ::fsync(fd);
  ::close(fd);
  if (rc != 0) throw std::runtime_error(os_error("fsync of " + path + " failed"));
}

void rename_durably(const std::string& from, const std::string& to) {
  fsync_path(from);
  if (std::rename(from.c_str(), to.c_str()) != 0)
    throw std::runtime_error(os_error("cannot rename " + from + " to " + to));
  fsync_directory(to);
}

void write_file_atomic(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) throw InputError("cannot write " + tmp + " (check the directory exists and is writable)");
  try {
    write_all(fd, text.data(), text.size(), tmp);
  } catch (...) {
    ::close(fd);
    throw;
  }
  ::close(fd);
  rename_durably(tmp, path);
}

void copy_file_atomic(const std::string& source, const std::string& dest) {
  const std::string tmp = dest + ".tmp";
  int in = ::open(source.c_str(), O_RDONLY);
  if (in < 0) throw std::runtime_error(os_error("cannot read " + source));
  int out = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (out < 0) {
    ::close(in);
    throw InputError(os_error("cannot write " + tmp));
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
  } catch (...) {
    ::close(in), ::close(out);
    throw;
  }
  ::close(in), ::close(out);
  rename_durably(tmp, dest);
}

void append_line(const std::string& path, const std::string& line) {
  int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  if (fd < 0) throw InputError("cannot append to " + path);
  const std::string l = line + "\n";
  ssize_t w;
  do w = ::write(fd, l.data(), l.size());  // one write with O_APPEND: lines never interleave
  while (w < 0 && errno == EINTR);
  ::fsync(fd);
  ::close(fd);
  if (w != ssize_t(l.size())) throw std::runtime_error("append to " + path + " failed");
}

}  // namespace vdwgran
