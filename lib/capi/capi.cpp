// SPDX-License-Identifier: Apache-2.0
// The C boundary: maps internal types onto the C API. Every entry point catches
// everything, so no exception crosses into C.
#include "marionette/marionette.h"

#include "core/status.h"

static_assert(static_cast<int>(mn::Status::kCount) == MN_STATUS_COUNT, "mn_status and mn::Status must match 1:1");
static_assert(static_cast<int>(mn::Status::kTruncatedFrame) == MN_ERROR_TRUNCATED_FRAME, "status order");
static_assert(static_cast<int>(mn::Status::kCorruptData) == MN_ERROR_CORRUPT_DATA, "status order");

extern "C" {

const char* mn_status_str(mn_status status) {
  if (static_cast<int>(status) < 0 || status >= MN_STATUS_COUNT) return "unknown status";
  return mn::status_str(static_cast<mn::Status>(status));
}

const char* mn_version(int* api_version) {
  if (api_version) *api_version = MN_API_VERSION;
  return MN_VERSION_STRING;
}

}  // extern "C"
