/* SPDX-License-Identifier: Apache-2.0 */
/* The public header compiles as C99 and its functions link and answer from C: the
 * version, the status strings, and a tracker's whole life in the caller's own arena. */
#include <marionette/marionette.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define W 64
#define H 48

static int fail(const char* what, mn_status s) {
  fprintf(stderr, "%s: %s\n", what, mn_status_str(s));
  return 1;
}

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

  mn_config config;
  mn_config_init(&config);
  config.width = W;
  config.height = H;
  config.window_frames = 12;
  config.ring_frames = 4;
  config.message_queue_bytes = 16384;
  size_t bytes = 0;
  mn_status s = mn_memory_required(&config, &bytes);
  if (s != MN_OK) return fail("mn_memory_required", s);
  void* arena = malloc(bytes);
  mn_tracker* tracker = NULL;
  s = mn_tracker_create(&config, arena, bytes, &tracker);
  if (s != MN_OK) return fail("mn_tracker_create", s);

  static unsigned char pixels[W * H];
  memset(pixels, 90, sizeof pixels);
  mn_frame frame;
  memset(&frame, 0, sizeof frame);
  frame.struct_size = sizeof frame;
  frame.format = MN_PIXEL_GREY;
  frame.data = pixels;
  frame.size_bytes = sizeof pixels;
  frame.width = W;
  frame.height = H;
  frame.stride_bytes = W;
  for (int i = 0; i < 5; ++i) {
    frame.sequence = i;
    frame.timestamp_us = i * 33333;
    s = mn_tracker_push_frame(tracker, &frame);
    if (s != MN_OK) return fail("mn_tracker_push_frame", s);
  }
  frame.size_bytes = 10;
  if (mn_tracker_push_frame(tracker, &frame) != MN_ERROR_TRUNCATED_FRAME) return fail("a truncated frame", s);

  mn_status_info info;
  memset(&info, 0, sizeof info);
  info.struct_size = sizeof info;
  s = mn_tracker_status(tracker, &info);
  if (s != MN_OK) return fail("mn_tracker_status", s);
  if (info.state != MN_STATE_CALIBRATING || info.frames_pushed != 5 || info.frames_rejected != 1) {
    fprintf(stderr, "unexpected status: %s, %lld pushed, %lld rejected\n", mn_state_str(info.state),
            (long long)info.frames_pushed, (long long)info.frames_rejected);
    return 1;
  }
  char line[1024];
  size_t length = 0;
  s = mn_tracker_next_message(tracker, line, sizeof line, &length);
  if (s != MN_OK) return fail("mn_tracker_next_message", s);
  if (strncmp(line, "{\"type\":\"hello\"", 15) != 0 || line[length - 1] != '\n' || line[length] != '\0') {
    fprintf(stderr, "unexpected first message: %s\n", line);
    return 1;
  }
  mn_tracker_destroy(tracker);
  free(arena);
  printf("C API ok: marionette %s, API %d, a %zu-byte arena\n", v, api, bytes);
  return 0;
}
