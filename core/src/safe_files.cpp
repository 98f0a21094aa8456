#include "palpate/core/safe_files.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "palpate/core/error.h"
#include "palpate/core/system_limits.h"

namespace palpate {

namespace {

namespace fs = std::filesystem;

std::string errnoText(int e) { return std::strerror(e); }

// Closes a descriptor when it goes out of scope.
struct Fd {
  int fd = -1;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

std::string typeProblem(mode_t mode) {
  if (S_ISDIR(mode)) return "is a directory";
  return "is not a regular file (a FIFO, a device or a socket)";
}

bool readAll(int fd, std::string& out, std::uint64_t n) {
  out.resize(n);
  std::uint64_t got = 0;
  while (got < n) {
    const ssize_t r = ::read(fd, out.data() + got, n - got);
    if (r < 0 && errno == EINTR) continue;
    if (r == 0) errno = 0;
    if (r <= 0) return false;
    got += static_cast<std::uint64_t>(r);
  }
  return true;
}

bool writeAll(int fd, const std::string& bytes) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t w = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) return false;
    done += static_cast<std::size_t>(w);
  }
  return true;
}

// "; N bytes free on its file system" when the folder's file system is (nearly) full.
std::string spaceNote(const std::string& dir) {
  struct statvfs s {};
  if (::statvfs(dir.c_str(), &s) != 0) return "";
  const std::uint64_t free_bytes = static_cast<std::uint64_t>(s.f_bavail) * s.f_frsize;
  if (free_bytes > (1u << 20)) return "";
  return " (the disk is full: " + bytesText(free_bytes) + " free)";
}

std::string folderOf(const std::string& path) {
  const fs::path parent = fs::path(path).parent_path();
  return parent.empty() ? std::string(".") : parent.string();
}

// ".tmp.PID.NAME" beside `path`: hidden, and with the same extension (writers choose by it).
std::string tempNameFor(const std::string& path) {
  const fs::path p(path);
  return (p.parent_path() / (".tmp." + std::to_string(::getpid()) + "." + p.filename().string()))
      .string();
}

}  // namespace

RegularFileRead readRegularFile(const std::string& path, std::uint64_t max_bytes,
                                std::uint64_t prefix) {
  RegularFileRead out;
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    out.problem = "cannot be read (" + errnoText(errno) + ")";
    return out;
  }
  if (!S_ISREG(st.st_mode)) {
    out.problem = typeProblem(st.st_mode);
    return out;
  }
  // O_NONBLOCK: should the path have become a FIFO since stat, open does not wait for a writer.
  Fd f{::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC)};
  if (f.fd < 0) {
    out.problem = "cannot be read (" + errnoText(errno) + ")";
    return out;
  }
  if (::fstat(f.fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    out.problem = typeProblem(st.st_mode);
    return out;
  }
  out.size = static_cast<std::uint64_t>(st.st_size);
  if (out.size > max_bytes) {
    out.problem = "holds " + bytesText(out.size) + ", more than the " + bytesText(max_bytes) +
                  " such a file can hold here";
    return out;
  }
  std::string bytes;
  if (!readAll(f.fd, bytes, std::min(prefix, out.size))) {
    out.problem = "cannot be read (" + std::string(errno ? errnoText(errno) : "it shrank") + ")";
    return out;
  }
  out.bytes = std::move(bytes);
  return out;
}

std::string readInputFile(const std::string& path, const std::string& what,
                          std::uint64_t max_bytes) {
  RegularFileRead r = readRegularFile(path, max_bytes);
  if (!r.bytes) throw Error("cannot open the " + what + " file '" + path + "': it " + r.problem);
  return std::move(*r.bytes);
}

std::uint64_t jsonInputBoundBytes() {
  return std::max<std::uint64_t>(availableMemoryBytes() / 20, 1u << 20);
}

void writeFileAtomically(const std::string& path,
                         const std::function<void(const std::string& tmp)>& write_to) {
  const std::string tmp = tempNameFor(path);
  const auto fail = [&](const std::string& reason) {
    std::remove(tmp.c_str());
    throw Error("cannot write '" + path + "': " + reason + spaceNote(folderOf(path)) +
                "; nothing was written: free space or choose a writable folder");
  };
  try {
    write_to(tmp);
  } catch (const Error& e) {
    fail(e.what());
  }
  Fd f{::open(tmp.c_str(), O_WRONLY | O_CLOEXEC)};
  if (f.fd < 0) fail("the temporary file '" + tmp + "' was not written (" + errnoText(errno) + ")");
  if (::fsync(f.fd) != 0) fail(errnoText(errno));
  if (::rename(tmp.c_str(), path.c_str()) != 0) fail(errnoText(errno));
  Fd dir{::open(folderOf(path).c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC)};
  if (dir.fd >= 0) ::fsync(dir.fd);  // the rename itself on disk; best effort
}

void writeTextAtomically(const std::string& path, const std::string& bytes) {
  writeFileAtomically(path, [&](const std::string& tmp) {
    Fd f{::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644)};
    if (f.fd < 0) throw Error(errnoText(errno));
    if (!writeAll(f.fd, bytes)) throw Error(errnoText(errno));
  });
}

void checkWritableFolder(const std::string& dir, const std::string& what) {
  // The folder, or the nearest folder above it that exists (where it would be created).
  fs::path at = fs::absolute(dir);
  std::error_code ec;
  while (!fs::exists(at, ec) && at.has_parent_path() && at.parent_path() != at) {
    at = at.parent_path();
  }
  if (!fs::is_directory(at, ec)) {
    throw Error("cannot create the " + what + " folder '" + dir + "': '" + at.string() +
                "' is a file, not a folder; nothing was done: choose another folder");
  }
  const std::string probe = (at / (".palpate_write_check." + std::to_string(::getpid()))).string();
  Fd f{::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644)};
  if (f.fd < 0) {
    throw Error("the " + what + " folder '" + dir + "' takes no new file (" +
                (at == fs::absolute(dir) ? std::string() : "'" + at.string() + "': ") +
                errnoText(errno) + "); nothing was done: choose a writable folder");
  }
  ::unlink(probe.c_str());
}

void createWritableFolder(const std::string& dir, const std::string& what) {
  checkWritableFolder(dir, what);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) {
    throw Error("cannot create the " + what + " folder '" + dir + "': " + ec.message() +
                "; nothing was done: choose another folder");
  }
}

std::string printableText(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (const char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    if ((c < 0x20 && c != '\t' && c != '\n') || c == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      out += buf;
    } else {
      out += ch;
    }
  }
  return out;
}

}  // namespace palpate
