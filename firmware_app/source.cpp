// SPDX-License-Identifier: Apache-2.0
// open_source: the one place a source URI becomes a Source.
#include "source.h"
#include "config.h"

namespace mn::daemon {

std::unique_ptr<Source> open_source(const SourceOptions& o, std::string* why) {
  if (o.uri.empty()) {
    *why = "no source: give --source or [source] uri";
    return nullptr;
  }
  SourceUri uri;
  if (!parse_source_uri(o.uri, &uri, why)) return nullptr;  // the config's one parser of source URIs
  switch (uri.kind) {
    case SourceUri::Kind::kReplay: return open_replay_source(uri.target, uri.fast, o, why);
    case SourceUri::Kind::kV4l2: return open_v4l2_source(uri.target, o, why);
    case SourceUri::Kind::kLibcamera: break;
  }
  // Kept out on purpose (firmware_app/README.md): a camera libcamera drives through a
  // V4L2 capture node (UVC) is used as v4l2:/dev/videoN; raw CSI sensors that need
  // libcamera's ISP pipeline are not supported.
  *why = o.uri + ": libcamera is not supported; use the camera's V4L2 node as v4l2:/dev/videoN";
  return nullptr;
}

}  // namespace mn::daemon
