#include "sphero/io/atomic_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <utility>

#include "sphero/core/error.hpp"

namespace sphero {
namespace {

std::string message(const std::string& what, const std::string& path, const std::string& step,
                    const std::string& file, int err) {
  return what + " '" + path + "': " + step + " '" + file + "': " + std::strerror(err);
}

// Cleanup on a failure path: the error being reported matters more than this one.
void remove_quietly(const std::string& file) {
  ::unlink(file.c_str());
}

// Moves the fsync'ed temporary file into place (see the header for the order of the steps and
// why each intermediate state still holds a good file).
void install(const std::string& path, const std::string& what, bool keep_previous) {
  const std::string tmp = temp_path(path), prev = previous_path(path);
  bool moved_to_prev = false;
  if (keep_previous) {
    struct stat st;
    if (::stat(path.c_str(), &st) == 0) {
      if (::unlink(prev.c_str()) != 0 && errno != ENOENT) {
        const int e = errno;
        remove_quietly(tmp);
        throw IoError(message(what, path, "cannot remove the old", prev, e));
      }
      if (::link(path.c_str(), prev.c_str()) != 0) {
        // No hard links on this file system (some network and FUSE mounts): rename instead;
        // until the next rename only <path>.prev exists, which readers fall back to.
        if (::rename(path.c_str(), prev.c_str()) != 0) {
          const int e = errno;
          remove_quietly(tmp);
          throw IoError(message(what, path, "cannot keep the previous file as", prev, e));
        }
        moved_to_prev = true;
      }
    } else if (errno != ENOENT) {
      const int e = errno;
      remove_quietly(tmp);
      throw IoError(message(what, path, "cannot inspect", path, e));
    }
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int e = errno;
    if (moved_to_prev) ::rename(prev.c_str(), path.c_str());  // best effort: put it back
    remove_quietly(tmp);
    throw IoError(message(what, path, "cannot rename into place", tmp, e));
  }
  fsync_directory(directory_of(path), what);
}

}  // namespace

std::string directory_of(const std::string& path) {
  const auto k = path.find_last_of('/');
  if (k == std::string::npos) return ".";
  if (k == 0) return "/";
  return path.substr(0, k);
}

void fsync_directory(const std::string& dir, const std::string& what) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) {
    const int e = errno;
    throw IoError(what + ": cannot open directory '" + dir + "' to fsync it: " + std::strerror(e));
  }
  if (::fsync(fd) != 0 && errno != EINVAL && errno != ENOTSUP) {
    const int e = errno;
    ::close(fd);
    throw IoError(what + ": cannot fsync directory '" + dir + "': " + std::strerror(e));
  }
  ::close(fd);
}

AtomicFile::AtomicFile(std::string path, std::string what, bool keep_previous)
    : path_(std::move(path)),
      tmp_(temp_path(path_)),
      what_(std::move(what)),
      keep_previous_(keep_previous) {
  f_ = std::fopen(tmp_.c_str(), "wb");
  if (!f_) fail("cannot create", errno);
}

AtomicFile::~AtomicFile() {
  if (committed_) return;
  if (f_) std::fclose(f_);
  remove_quietly(tmp_);
}

void AtomicFile::fail(const std::string& step, int err) {
  if (f_) std::fclose(f_);
  f_ = nullptr;
  remove_quietly(tmp_);
  committed_ = true;  // nothing left for the destructor
  throw IoError(message(what_, path_, step, tmp_, err));
}

void AtomicFile::write(const void* data, std::size_t n) {
  if (!f_) throw Error(what_ + " '" + path_ + "': write after commit");
  if (n == 0) return;
  if (std::fwrite(data, 1, n, f_) != n) fail("cannot write", errno);
}

void AtomicFile::commit() {
  if (!f_) throw Error(what_ + " '" + path_ + "': committed twice");
  if (std::fflush(f_) != 0) fail("cannot write", errno);
  if (::fsync(::fileno(f_)) != 0) fail("cannot fsync", errno);
  std::FILE* f = f_;
  f_ = nullptr;
  committed_ = true;
  if (std::fclose(f) != 0) {
    const int e = errno;
    remove_quietly(tmp_);
    throw IoError(message(what_, path_, "cannot close", tmp_, e));
  }
  install(path_, what_, keep_previous_);
}

void atomic_write_file(const std::string& path, const std::string& data, const std::string& what,
                       bool keep_previous) {
  AtomicFile f(path, what, keep_previous);
  f.write(data);
  f.commit();
}

void commit_temp_file(const std::string& path, const std::string& what, bool keep_previous) {
  const std::string tmp = temp_path(path);
  const int fd = ::open(tmp.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    const int e = errno;
    throw IoError(message(what, path, "cannot open", tmp, e));
  }
  if (::fsync(fd) != 0) {
    const int e = errno;
    ::close(fd);
    remove_quietly(tmp);
    throw IoError(message(what, path, "cannot fsync", tmp, e));
  }
  if (::close(fd) != 0) {
    const int e = errno;
    remove_quietly(tmp);
    throw IoError(message(what, path, "cannot close", tmp, e));
  }
  install(path, what, keep_previous);
}

}  // namespace sphero
