// Compiled as part of vtm.cpp.
#include "atomic_file.h"

#include <cerrno>
#include <cstring>

#include <unistd.h>

#include "../../vtm.h"

namespace vtm {

AtomicFile::AtomicFile(const std::string& path)
    : path_(path), temp_(path + ".tmp" + std::to_string(long(getpid()))) {
  file_ = std::fopen(temp_.c_str(), "wb");
  if (!file_)
    throw Error(Error::Code::CannotCreate, "cannot create " + path_ + ": " + std::strerror(errno));
}

AtomicFile::~AtomicFile() {
  if (file_) std::fclose(file_);
  if (!committed_) std::remove(temp_.c_str());
}

void AtomicFile::commit() {
  const bool written = std::fflush(file_) == 0 && !std::ferror(file_);
  const bool closed = std::fclose(file_) == 0;
  file_ = nullptr;
  if (!written || !closed)
    throw Error(Error::Code::CannotCreate, "cannot write " + path_ + ": " + std::strerror(errno));
  if (std::rename(temp_.c_str(), path_.c_str()) != 0)
    throw Error(Error::Code::CannotCreate,
                "cannot rename the output to " + path_ + ": " + std::strerror(errno));
  committed_ = true;
}

}  // namespace vtm
