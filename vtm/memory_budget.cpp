// Compiled as part of vtm.cpp.
#include "memory_budget.h"

#include <unistd.h>

#include <limits>

#include "util/format.h"

namespace vtm {

size_t default_max_memory() {
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGESIZE);
  if (pages <= 0 || page <= 0) return std::numeric_limits<size_t>::max();  // unknown: no cap
  return size_t(0.8 * double(pages) * double(page));
}

void check_memory(const MemoryEstimate& estimate, const Options& options, const char* what) {
  const double need = estimate.bytes();
  if (need <= double(options.max_memory_bytes)) return;
  throw Error(Error::Code::Usage,
              format("%s would need about %.3g GB of memory (%.0f bytes per vertex, %.3g GB "
                     "for the sizing grid), more than the limit of %.3g GB "
                     "(Options::max_memory_bytes, vtm mesh --max-memory): ask for fewer "
                     "vertices or raise the limit",
                     what, need * 1e-9, MemoryEstimate::kBytesPerVertex,
                     estimate.grid_nodes * MemoryEstimate::kBytesPerGridNode * 1e-9,
                     double(options.max_memory_bytes) * 1e-9));
}

}  // namespace vtm
