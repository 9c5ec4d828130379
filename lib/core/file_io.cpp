// SPDX-License-Identifier: Apache-2.0
// Whole-file reads and atomic writes (see file_io.h).
#include "core/file_io.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace mn {

Status read_text_file(const std::string& path, std::string* text, std::string* error) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    if (error) *error = path + ": cannot open (" + std::strerror(errno) + ")";
    return Status::kIoError;
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  *text = ss.str();
  return Status::kOk;
}

Status read_file_bytes(const std::string& path, std::vector<std::uint8_t>* bytes, std::string* error) {
  // POSIX calls rather than a stream: a stream opens a directory and then reads
  // nothing, which would look like an empty file instead of an error.
  auto fail = [&](const char* what, int fd) {
    const int e = errno;
    if (fd >= 0) ::close(fd);
    if (error) *error = path + ": " + what + " (" + std::strerror(e) + ")";
    return Status::kIoError;
  };
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return fail("cannot open", -1);
  struct stat st {};
  if (::fstat(fd, &st) != 0) return fail("cannot stat", fd);
  if (S_ISDIR(st.st_mode)) {
    errno = EISDIR;
    return fail("read failed", fd);
  }
  std::vector<std::uint8_t> data;
  // st_size is a hint (the file may change under us); read to end of file either way.
  data.reserve(st.st_size > 0 ? static_cast<std::size_t>(st.st_size) : 0);
  std::uint8_t chunk[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd, chunk, sizeof chunk);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return fail("read failed", fd);
    if (n == 0) break;
    data.insert(data.end(), chunk, chunk + n);
  }
  ::close(fd);
  *bytes = std::move(data);
  return Status::kOk;
}

namespace {

/// What a file that is not a regular one is, in words ("" for a regular file).
const char* not_regular(mode_t mode) {
  if (S_ISREG(mode)) return "";
  if (S_ISDIR(mode)) return "is a directory";
  if (S_ISFIFO(mode)) return "is a FIFO";
  if (S_ISCHR(mode)) return "is a character device";
  if (S_ISBLK(mode)) return "is a block device";
  if (S_ISSOCK(mode)) return "is a socket";
  return "is not a regular file";
}

/// read_regular_file's body for either buffer type.
template <typename Buffer>
Status read_regular(const std::string& path, const ReadLimits& limits, Buffer* out, std::string* error) {
  auto refuse = [&](const std::string& why, int fd) {
    if (fd >= 0) ::close(fd);
    if (error) *error = path + ": " + why;
    return Status::kIoError;
  };
  auto sys = [&](const char* what) { return std::string(what) + " (" + std::strerror(errno) + ")"; };
  const int flags = O_RDONLY | O_NONBLOCK | O_CLOEXEC | (limits.follow_symlink ? 0 : O_NOFOLLOW);
  const int fd = ::open(path.c_str(), flags);
  if (fd < 0 && errno == ELOOP && !limits.follow_symlink) return refuse("is a symbolic link", -1);
  if (fd < 0) return refuse(sys("cannot open"), -1);
  struct stat st {};
  if (::fstat(fd, &st) != 0) return refuse(sys("cannot stat"), fd);
  if (const std::string what = not_regular(st.st_mode); !what.empty()) return refuse(what + ", not a regular file", fd);
  const std::string limit = "more than the limit of " + std::to_string(limits.max_bytes) + " bytes";
  if (static_cast<std::uintmax_t>(st.st_size) > limits.max_bytes)
    return refuse("is " + std::to_string(st.st_size) + " bytes, " + limit, fd);
  Buffer data;
  data.reserve(static_cast<std::size_t>(st.st_size));
  char chunk[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd, chunk, sizeof chunk);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return refuse(sys("read failed"), fd);
    if (n == 0) break;
    if (data.size() + static_cast<std::size_t>(n) > limits.max_bytes) return refuse("holds " + limit, fd);
    data.insert(data.end(), chunk, chunk + n);
  }
  ::close(fd);
  *out = std::move(data);
  return Status::kOk;
}

}  // namespace

Status read_regular_file(const std::string& path, const ReadLimits& limits, std::vector<std::uint8_t>* bytes,
                         std::string* error) {
  return read_regular(path, limits, bytes, error);
}

Status read_regular_file(const std::string& path, const ReadLimits& limits, std::string* text, std::string* error) {
  return read_regular(path, limits, text, error);
}

Status write_new_file(const std::string& path, const void* data, std::size_t size, std::string* error) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  auto fail = [&](const char* what) {
    if (error) *error = path + ": " + what + " (" + std::strerror(errno) + ")";
    if (fd >= 0) ::unlink(path.c_str());
    return Status::kIoError;
  };
  if (fd < 0) return fail("cannot create");
  const auto* bytes = static_cast<const char*>(data);
  for (std::size_t off = 0; off < size;) {
    const ssize_t n = ::write(fd, bytes + off, size - off);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      if (n == 0) errno = ENOSPC;
      const int e = errno;
      ::close(fd);
      errno = e;
      return fail("write failed");
    }
    off += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) {
    const int e = errno;
    ::close(fd);
    errno = e;
    return fail("fsync failed");
  }
  if (::close(fd) != 0) return fail("close failed");
  return Status::kOk;
}

Status write_file_atomic(const std::string& path, const std::string& text, std::string* error) {
  return write_file_atomic(path, text.data(), text.size(), error);
}

Status write_file_atomic(const std::string& path, const void* data, std::size_t size, std::string* error) {
  // A temporary name of its own (mkstemp), so that two saves of one file at once each
  // rename a whole file of theirs, never one the other is still writing.
  std::string tmp = path + ".tmp.XXXXXX";
  const int fd = ::mkostemp(tmp.data(), O_CLOEXEC);
  auto fail = [&](const char* what) {
    if (error) *error = path + ": " + what + " (" + std::strerror(errno) + ")";
    if (fd >= 0) ::unlink(tmp.c_str());
    return Status::kIoError;
  };
  if (fd < 0) return fail("cannot create temporary file");
  ::fchmod(fd, 0644);  // mkstemp makes it 0600; a model is for others to read too
  const auto* bytes = static_cast<const char*>(data);
  std::size_t off = 0;
  while (off < size) {
    const ssize_t n = ::write(fd, bytes + off, size - off);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      ::close(fd);
      return fail("write failed");
    }
    off += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) {
    ::close(fd);
    return fail("fsync failed");
  }
  if (::close(fd) != 0) return fail("close failed");  // (fail() unlinks tmp: fd is only a flag there)
  if (::rename(tmp.c_str(), path.c_str()) != 0) return fail("rename failed");
  return Status::kOk;
}

Status sync_directory(const std::string& dir, std::string* error) {
  const std::string d = dir.empty() ? "." : dir;
  const int fd = ::open(d.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) {
    if (error) *error = d + ": cannot open directory (" + std::strerror(errno) + ")";
    return Status::kIoError;
  }
  const int rc = ::fsync(fd);
  const int e = errno;
  ::close(fd);
  if (rc != 0 && e != EINVAL) {
    if (error) *error = d + ": fsync of the directory failed (" + std::strerror(e) + ")";
    return Status::kIoError;
  }
  return Status::kOk;
}

std::vector<std::string> list_frame_files(const std::string& dir) {
  namespace fs = std::filesystem;
  std::vector<std::string> files;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    if (!it->is_regular_file(ec)) continue;
    std::string ext = it->path().extension().string();
    for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (ext == ".png" || ext == ".jpg" || ext == ".jpeg") files.push_back(it->path().string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

std::string frames_directory(const std::string& path) {
  const std::string sub = (std::filesystem::path(path) / "frames").string();
  return list_frame_files(sub).empty() ? path : sub;
}

}  // namespace mn
