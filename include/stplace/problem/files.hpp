#pragma once
// Reading and writing whole files, the one way every command and the bench do it.
#include <cstddef>
#include <cstdio>
#include <functional>
#include <iosfwd>
#include <string>

namespace stplace {

/// The file's bytes, reading at most max_bytes (plus one, to tell it was exceeded):
/// a huge file or an endless device is refused without being read. Throws InputError
/// naming the path.
std::string read_text_file(const std::string& path, std::size_t max_bytes);

/// read_text_file for a file the problem refers to (a mesh, an OEM, an AEM): it must be
/// a regular file, since a FIFO would block and a device never end. Throws InputError
/// naming the path.
std::string read_input_file(const std::string& path, std::size_t max_bytes);

/// Writes `text` to a temporary file beside `path`, then renames it into place, so the
/// file is never seen half-written. Throws std::runtime_error when it cannot.
void write_file_atomically(const std::string& path, const std::string& text);
/// The same with the text written by `write` straight into the temporary file (a large
/// output never held in memory whole).
void write_file_atomically(const std::string& path,
                           const std::function<void(std::ostream&)>& write);

/// A journal's file, written a line at a time: each line is written and flushed at
/// once, and a write that fails (a full disk, a quota, a lost mount) throws
/// std::runtime_error naming the file and the system's reason, so a run stops at the
/// first record it cannot keep; the lines before it stay in the file.
class LineJournal {
 public:
  /// Opens `path` for appending (created when missing), or, with `truncate`, empty.
  LineJournal(const std::string& path, bool truncate);
  LineJournal(LineJournal&& other) noexcept;
  LineJournal& operator=(LineJournal&& other) noexcept;
  LineJournal(const LineJournal&) = delete;
  LineJournal& operator=(const LineJournal&) = delete;
  ~LineJournal();
  /// Writes `line` and a newline, and flushes them to the system.
  void write_line(const std::string& line);
  /// Asks the system to put what was written on the disk (fsync).
  void sync();
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::FILE* file_ = nullptr;
};

/// An advisory lock (flock) on a results folder, held while the object lives: a second
/// run into the same folder is refused, not interleaved with the first (two sweeps into
/// one folder would otherwise both finish and one study be lost). Throws InputError
/// naming the folder when another process holds it.
class FolderLock {
 public:
  explicit FolderLock(const std::string& folder);
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;
  ~FolderLock();

 private:
  int fd_ = -1;
};

/// SHA-256 of bytes, lower-case hex: the provenance of every input and resolved problem.
std::string sha256_hex(const std::string& bytes);

}  // namespace stplace
