#include "stplace/problem/files.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <utility>

#include <fcntl.h>
#include <openssl/evp.h>
#include <sys/file.h>
#include <unistd.h>

#include "stplace/core/error.hpp"

namespace stplace {

std::string read_text_file(const std::string& path, std::size_t max_bytes) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError(path, "is a directory, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, std::string("cannot read the file: ") + std::strerror(errno));
  std::string text;
  char buffer[1 << 16];
  while (in && text.size() <= max_bytes) {
    in.read(buffer, sizeof buffer);
    text.append(buffer, static_cast<std::size_t>(in.gcount()));
  }
  if (text.size() > max_bytes)
    throw InputError(path, "file is larger than the limit of " + std::to_string(max_bytes) +
                               " bytes (raise it with --max-input-mib N)");
  return text;
}

std::string read_input_file(const std::string& path, std::size_t max_bytes) {
  std::error_code ec;
  const std::filesystem::file_status status = std::filesystem::status(path, ec);
  if (!std::filesystem::exists(status)) throw InputError(path, "no such file");
  if (!std::filesystem::is_directory(status) && !std::filesystem::is_regular_file(status))
    throw InputError(path, "is not a regular file (a device, a pipe or a socket)");
  return read_text_file(path, max_bytes);
}

void write_file_atomically(const std::string& path, const std::string& text) {
  write_file_atomically(path, [&](std::ostream& out) { out << text; });
}

void write_file_atomically(const std::string& path,
                           const std::function<void(std::ostream&)>& write) {
  // A missing folder or a directory is the user's path, not a failure of the program.
  if (path.empty()) throw InputError("--out", "the file name is empty; give a file to write");
  const std::filesystem::path target(path);
  std::error_code ec;
  if (std::filesystem::is_directory(target, ec))
    throw InputError(path, "is a directory; give a file name to write");
  const std::filesystem::path folder = target.parent_path();
  if (!folder.empty() && !std::filesystem::is_directory(folder, ec))
    throw InputError(path, "cannot write it: the folder " + folder.string() + " does not exist");
  const std::string temporary = path + ".partial";
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) {
      // A folder without write permission, a read-only mount, a path through a file: the
      // user's path (exit 2); anything else is a failure of the machine (exit 1).
      const int error = errno;
      const std::string why = "cannot write it: " + std::string(std::strerror(error));
      if (error == EACCES || error == EPERM || error == EROFS || error == ENOTDIR ||
          error == ENAMETOOLONG || error == EISDIR || error == ENOENT)
        throw InputError(path, why);
      throw std::runtime_error(path + ": " + why);
    }
    write(out);
    if (!out.flush()) {
      const int error = errno;
      out.close();
      std::remove(temporary.c_str());
      throw std::runtime_error("cannot write " + temporary + ": " +
                               (error ? std::strerror(error) : "a write error"));
    }
  }
  std::filesystem::rename(temporary, path);
}

LineJournal::LineJournal(const std::string& path, bool truncate)
    : path_(path), file_(std::fopen(path.c_str(), truncate ? "wb" : "ab")) {
  if (!file_) throw std::runtime_error("cannot open " + path + ": " + std::strerror(errno));
}
LineJournal::LineJournal(LineJournal&& o) noexcept
    : path_(std::move(o.path_)), file_(std::exchange(o.file_, nullptr)) {}
LineJournal& LineJournal::operator=(LineJournal&& o) noexcept {
  if (this != &o) {
    if (file_) std::fclose(file_);
    path_ = std::move(o.path_);
    file_ = std::exchange(o.file_, nullptr);
  }
  return *this;
}
LineJournal::~LineJournal() {
  if (file_) std::fclose(file_);
}

void LineJournal::write_line(const std::string& line) {
  errno = 0;
  const bool written = std::fwrite(line.data(), 1, line.size(), file_) == line.size() &&
                       std::fputc('\n', file_) != EOF && std::fflush(file_) == 0;
  if (!written) {
    const int error = errno;
    std::clearerr(file_);
    throw std::runtime_error("cannot write to " + path_ + ": " +
                             (error ? std::strerror(error) : "a write error") +
                             "; stopped there, every record before it is kept");
  }
}

void LineJournal::sync() {
  if (::fsync(::fileno(file_)) != 0 && errno != EINVAL)  // EINVAL: a device without sync
    throw std::runtime_error("cannot sync " + path_ + ": " + std::strerror(errno));
}

FolderLock::FolderLock(const std::string& folder) {
  const std::string path = (std::filesystem::path(folder) / ".stplace.lock").string();
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0)
    throw InputError(folder, std::string("cannot lock the folder: ") + std::strerror(errno));
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int error = errno;
    ::close(fd_);
    fd_ = -1;
    if (error == EWOULDBLOCK)
      throw InputError(folder, "another stplace run is writing into this folder (it holds " + path +
                                   "); wait for it to end, or give another --out folder");
    throw InputError(folder, std::string("cannot lock the folder: ") + std::strerror(error));
  }
}
FolderLock::~FolderLock() {
  if (fd_ >= 0) ::close(fd_);  // closing releases the lock
}

std::string sha256_hex(const std::string& bytes) {
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int length = 0;
  EVP_Digest(bytes.data(), bytes.size(), digest, &length, EVP_sha256(), nullptr);
  std::string hex;
  char two[3];
  for (unsigned int i = 0; i < length; ++i) {
    std::snprintf(two, sizeof two, "%02x", digest[i]);
    hex += two;
  }
  return hex;
}

}  // namespace stplace
