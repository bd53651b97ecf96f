#include "core/taskseq_core.h"

namespace taskseq {

std::string_view Version() { return "0.1.0"; }

}  // namespace taskseq
