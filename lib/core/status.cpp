// SPDX-License-Identifier: Apache-2.0
// Names for Status values.
#include "core/status.h"

namespace mn {

const char* status_str(Status s) {
  switch (s) {
    case Status::kOk: return "ok";
    case Status::kInvalidArgument: return "invalid argument";
    case Status::kUnsupportedFormat: return "unsupported format";
    case Status::kTruncatedFrame: return "truncated frame";
    case Status::kSizeMismatch: return "size mismatch";
    case Status::kOutOfMemory: return "out of memory";
    case Status::kIoError: return "i/o error";
    case Status::kCorruptData: return "corrupt data";
    case Status::kVersionMismatch: return "version mismatch";
    case Status::kNoData: return "no data";
    case Status::kBufferTooSmall: return "buffer too small";
    case Status::kInternal: return "internal error";
    case Status::kCount: break;
  }
  return "unknown status";
}

}  // namespace mn
