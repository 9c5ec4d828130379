// SPDX-License-Identifier: Apache-2.0
// The one status type inside the library; lib/capi maps it 1:1 onto mn_status.
#pragma once

namespace mn {

enum class Status {
  kOk = 0,
  kInvalidArgument,    // a null pointer, a size of zero, an unknown enum value
  kUnsupportedFormat,  // a pixel format or size this build cannot take
  kTruncatedFrame,     // fewer bytes than the format and size need
  kSizeMismatch,       // a frame whose size differs from the configured one
  kOutOfMemory,        // the fixed arena is exhausted
  kIoError,            // a file could not be read or written
  kCorruptData,        // a file or message that does not parse or fails validation
  kVersionMismatch,    // a struct_size or api_version this library does not know
  kNoData,             // nothing to read yet
  kBufferTooSmall,     // the caller's buffer cannot hold the answer
  kInternal,           // a bug: something the library did not expect
  kCount
};

/// A short English name for a status ("ok", "truncated frame", ...); never null.
const char* status_str(Status s);

}  // namespace mn
