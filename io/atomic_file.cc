#include "io/atomic_file.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <system_error>

#include <fcntl.h>
#include <unistd.h>

namespace rockcreep::io {

std::filesystem::path part_path(const std::filesystem::path &final_path) {
  std::filesystem::path p = final_path;
  p += ".part";
  return p;
}

void write_file_atomically(const std::filesystem::path &path, const std::string &content) {
  const std::filesystem::path tmp = part_path(path);
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error("cannot create " + tmp.string() + ": " + std::strerror(errno));
  std::size_t done = 0;
  while (done < content.size()) {
    const ssize_t n = ::write(fd, content.data() + done, content.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      ::close(fd);
      std::remove(tmp.c_str());
      throw std::runtime_error("cannot write " + tmp.string() + ": " + std::strerror(err));
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    const int err = errno;
    std::remove(tmp.c_str());
    throw std::runtime_error("cannot write " + tmp.string() + ": " + std::strerror(err));
  }
  commit_part(path);
}

void commit_part(const std::filesystem::path &path) {
  std::error_code ec;
  std::filesystem::rename(part_path(path), path, ec);
  if (ec)
    throw std::runtime_error("cannot rename " + part_path(path).string() + " to " + path.string() + ": " +
                             ec.message());
}

}  // namespace rockcreep::io
