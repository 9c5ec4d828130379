/* SPDX-License-Identifier: Apache-2.0 */
/* The public header compiles as C99 and its functions link and answer from C. */
#include <marionette/marionette.h>
#include <stdio.h>
#include <string.h>

int main(void) {
  int api = 0;
  const char* v = mn_version(&api);
  if (api != MN_API_VERSION || strcmp(v, MN_VERSION_STRING) != 0) {
    fprintf(stderr, "version mismatch: %s/%d\n", v, api);
    return 1;
  }
  if (strcmp(mn_status_str(MN_ERROR_IO), "i/o error") != 0) {
    fprintf(stderr, "unexpected status string: %s\n", mn_status_str(MN_ERROR_IO));
    return 1;
  }
  printf("C API ok: marionette %s, API %d\n", v, api);
  return 0;
}
