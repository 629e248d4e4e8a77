#include "satsim/runtime/files.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cstdarg>
#include <cstring>

namespace satsim::runtime {

namespace {
std::string Reason(int err) {
  std::string r = std::strerror(err);
  if (!r.empty()) r[0] = static_cast<char>(std::tolower(static_cast<unsigned char>(r[0])));
  return r;
}
}  // namespace

IoError::IoError(int err, const std::string& path) : std::runtime_error(Reason(err) + ": " + path), errno_(err) {}

OutputFile::OutputFile(const std::string& path) : path_(path) {
  f_ = std::fopen(path.c_str(), "w");
  if (!f_) throw IoError(errno, path);
}

OutputFile::OutputFile(OutputFile&& o) noexcept : f_(o.f_), path_(std::move(o.path_)) { o.f_ = nullptr; }

OutputFile& OutputFile::operator=(OutputFile&& o) noexcept {
  if (this != &o) {
    if (f_) std::fclose(f_);
    f_ = o.f_;
    path_ = std::move(o.path_);
    o.f_ = nullptr;
  }
  return *this;
}

OutputFile::~OutputFile() {
  if (f_) std::fclose(f_);
}

void OutputFile::Fail(int err) {
  // The file is left as it is on disk; the caller's run fails naming it.
  std::fclose(f_);
  f_ = nullptr;
  throw IoError(err ? err : EIO, path_);
}

void OutputFile::Printf(const char* format, ...) {
  if (!f_) throw std::logic_error("write to a closed file " + path_);
  va_list args;
  va_start(args, format);
  errno = 0;
  const int n = std::vfprintf(f_, format, args);
  va_end(args);
  if (n < 0 || std::ferror(f_)) Fail(errno);
}

void OutputFile::Write(std::string_view text) {
  if (!f_) throw std::logic_error("write to a closed file " + path_);
  errno = 0;
  if (std::fwrite(text.data(), 1, text.size(), f_) != text.size() || std::ferror(f_)) Fail(errno);
}

void OutputFile::Flush() {
  if (!f_) return;
  errno = 0;
  if (std::fflush(f_) != 0) Fail(errno);
}

void OutputFile::Close() {
  if (!f_) return;
  errno = 0;
  const bool flushed = std::fflush(f_) == 0 && !std::ferror(f_);
  const int flush_err = errno;
  const int rc = std::fclose(f_);
  const int close_err = errno;
  f_ = nullptr;
  if (!flushed) throw IoError(flush_err ? flush_err : EIO, path_);
  if (rc != 0) throw IoError(close_err ? close_err : EIO, path_);
}

void WriteFileAtomically(const std::string& path, const std::string& content, bool sync, unsigned mode) {
  const std::string tmp = path + ".tmp." + std::to_string(getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
  if (fd < 0) throw IoError(errno, path);   // (the temporary file beside it could not be made)
  // The mode is set before any byte is written (not subject to the umask): a key is never readable by others.
  if (::fchmod(fd, static_cast<mode_t>(mode)) != 0) {
    const int err = errno;
    ::close(fd);
    ::unlink(tmp.c_str());
    throw IoError(err, path);
  }
  size_t done = 0;
  while (done < content.size()) {
    const ssize_t n = ::write(fd, content.data() + done, content.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int err = n < 0 ? errno : EIO;
      ::close(fd);
      ::unlink(tmp.c_str());
      throw IoError(err, path);
    }
    done += static_cast<size_t>(n);
  }
  if ((sync && ::fsync(fd) != 0) | (::close(fd) != 0)) {
    const int err = errno;
    ::unlink(tmp.c_str());
    throw IoError(err, path);
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    throw IoError(err, path);
  }
}

}  // namespace satsim::runtime
