// Files a run writes, with every write, flush and close checked (docs/reliability.md): a full disk or a
// vanished folder is an error that names the file and the reason, never a half-written file reported as
// complete.
#pragma once

#include <cstdio>
#include <stdexcept>
#include <string>
#include <string_view>

namespace satsim::runtime {

// An I/O failure: "no space left on device: DIR/truth.csv".
class IoError : public std::runtime_error {
 public:
  IoError(int err, const std::string& path);
  int error_number() const { return errno_; }

 private:
  int errno_;
};

// A text file written in pieces (CSV rows). Throws IoError on any failed open, write, flush or close.
class OutputFile {
 public:
  OutputFile() = default;
  explicit OutputFile(const std::string& path);
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;
  OutputFile(OutputFile&& other) noexcept;
  OutputFile& operator=(OutputFile&& other) noexcept;
  // An unclosed file is closed without a check (after an error, or when a run is torn down).
  ~OutputFile();

  bool is_open() const { return f_ != nullptr; }
  const std::string& path() const { return path_; }
  void Printf(const char* format, ...) __attribute__((format(printf, 2, 3)));
  void Write(std::string_view text);
  // Pushes what the C library buffers to the kernel (a node does this when it is told to stop).
  void Flush();
  // Flushes and closes; a file is complete only when this returned.
  void Close();

 private:
  void Fail(int err);
  std::FILE* f_ = nullptr;
  std::string path_;
};

// Writes `content` to `path` whole or not at all: a temporary file beside it, written, flushed, synced
// and renamed over `path` (synced first unless `sync` is false: a file rewritten often, like progress).
// The file gets `mode` whatever the umask (0600 for a private key). Throws IoError naming the file.
void WriteFileAtomically(const std::string& path, const std::string& content, bool sync = true,
                         unsigned mode = 0644);

}  // namespace satsim::runtime
