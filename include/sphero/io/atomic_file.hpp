#pragma once
// Atomic replacement of a file: the new content goes to `<path>.tmp`, is flushed and fsync'ed,
// and only then renamed over `<path>`; the directory is fsync'ed so the rename itself survives a
// crash. A reader therefore sees either the old or the new file, never a mixture, and a kill at
// any moment leaves the previous good file in place.
//
// With keep_previous, the file being replaced is kept as `<path>.prev` (a hard link made before
// the rename, so `<path>` exists at every moment; where the file system has no hard links it is
// renamed instead, and for that instant only `<path>.prev` exists).
//
// Every system call is checked (fwrite, fflush, fsync, fclose, rename, link); a failure (disk
// full, quota, I/O error) throws sphero::IoError "<what> '<path>': <step> '<file>': <strerror>",
// removes the temporary file and leaves `<path>` (and `<path>.prev`) as they were.
//
// Writers that cannot use a FILE* (the HDF5 library writes its own file) write to temp_path()
// themselves and call commit_temp_file().
#include <cstddef>
#include <cstdio>
#include <string>

namespace sphero {

inline std::string temp_path(const std::string& path) {
  return path + ".tmp";
}
inline std::string previous_path(const std::string& path) {
  return path + ".prev";
}
// Directory part of a path ("." when there is none).
std::string directory_of(const std::string& path);

class AtomicFile {
 public:
  // Opens `<path>.tmp` for writing (truncating a stale one). `what` names the component in
  // error messages ("checkpoint", "configuration").
  AtomicFile(std::string path, std::string what, bool keep_previous = false);
  ~AtomicFile();  // without commit(): closes and removes the temporary file
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  void write(const void* data, std::size_t n);
  void write(const std::string& s) { write(s.data(), s.size()); }
  // Flushes, fsyncs, closes and renames into place (see above). At most once.
  void commit();

  const std::string& path() const { return path_; }

 private:
  [[noreturn]] void fail(const std::string& step, int err);

  std::string path_, tmp_, what_;
  bool keep_previous_;
  std::FILE* f_ = nullptr;
  bool committed_ = false;
};

// Writes `data` to `path` atomically (AtomicFile in one call).
void atomic_write_file(const std::string& path, const std::string& data, const std::string& what,
                       bool keep_previous = false);

// For a temporary file written by other means: fsyncs `<path>.tmp`, keeps the old `<path>` as
// `<path>.prev` when asked, renames the temporary into place, fsyncs the directory. On failure
// removes the temporary file and throws as above.
void commit_temp_file(const std::string& path, const std::string& what, bool keep_previous);

// fsync of a directory, so that renames in it are durable. File systems that cannot fsync a
// directory (EINVAL, ENOTSUP) are accepted silently; other errors throw.
void fsync_directory(const std::string& dir, const std::string& what);

}  // namespace sphero
