/* SPDX-License-Identifier: Apache-2.0 */
/*
 * marionette.h: the C API of Marionette, the one public header.
 *
 * Marionette learns an articulated model of a person from video alone and tracks
 * it. This header is C99 and C++ clean. Every function returns or reports an
 * mn_status; no C++ exception, abort() or exit() crosses it.
 *
 * This version carries the library's identity and status vocabulary; the tracker
 * handle (mn_tracker) and its calls arrive with the pipeline.
 */
#ifndef MARIONETTE_MARIONETTE_H_
#define MARIONETTE_MARIONETTE_H_

#include "marionette/export.h"
#include "marionette/version.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The API version a caller compiled against; the library checks it at create. */
#define MN_API_VERSION 1

/* Every outcome of every call. Values are stable; new ones are added before MN_STATUS_COUNT. */
typedef enum mn_status {
  MN_OK = 0,
  MN_ERROR_INVALID_ARGUMENT,   /* a null pointer, a zero size, an unknown enum value */
  MN_ERROR_UNSUPPORTED_FORMAT, /* a pixel format or size this build cannot take */
  MN_ERROR_TRUNCATED_FRAME,    /* fewer bytes than the format and size need */
  MN_ERROR_SIZE_MISMATCH,      /* a frame whose size differs from the configured one */
  MN_ERROR_OUT_OF_MEMORY,      /* the fixed arena is exhausted */
  MN_ERROR_IO,                 /* a file could not be read or written */
  MN_ERROR_CORRUPT_DATA,       /* a file or message that does not parse or fails validation */
  MN_STATUS_COUNT
} mn_status;

/*
 * A short English description of `status` ("ok", "truncated frame", ...).
 * Never returns NULL: unknown values give "unknown status". The string is static:
 * do not free it. Thread-safe, never blocks.
 */
MN_EXPORT const char* mn_status_str(mn_status status);

/*
 * The library's version as "MAJOR.MINOR.PATCH" (static string, do not free), and
 * its API version in *api_version when that is not NULL. A caller can compare
 * them with MN_VERSION_STRING / MN_API_VERSION from the headers it built with.
 * Thread-safe, never blocks.
 */
MN_EXPORT const char* mn_version(int* api_version);

#ifdef __cplusplus
}
#endif

#endif /* MARIONETTE_MARIONETTE_H_ */
