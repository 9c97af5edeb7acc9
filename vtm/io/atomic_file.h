// Writing output files atomically: to a temporary file beside the
// destination, renamed over it only when complete.
#pragma once

#include <cstdio>
#include <string>

namespace vtm {

class AtomicFile {
 public:
  // Opens "<path>.tmp<pid>" for writing; throws Error(CannotCreate).
  explicit AtomicFile(const std::string& path);
  // Removes the temporary file unless commit() succeeded.
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  FILE* stream() const { return file_; }
  // Flushes, closes and renames over the destination; throws
  // Error(CannotCreate) when any step fails (disk full, permissions).
  void commit();

 private:
  std::string path_, temp_;
  FILE* file_ = nullptr;
  bool committed_ = false;
};

}  // namespace vtm
