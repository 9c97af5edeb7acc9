// printf into a std::string, for the engine's messages and reports.
#pragma once

#include <cstdarg>
#include <cstdio>
#include <string>

namespace vtm {

// The text printf would print for fmt and the arguments, cut at 511
// characters.
inline std::string format(const char* fmt, ...) __attribute__((format(printf, 1, 2)));
inline std::string format(const char* fmt, ...) {
  char buf[512];
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(buf, sizeof buf, fmt, args);
  va_end(args);
  return buf;
}

}  // namespace vtm
