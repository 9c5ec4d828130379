// SPDX-License-Identifier: Apache-2.0
// Raw client sockets for the daemon's tests: a connected stream socket to the pose
// server's Unix path or loopback TCP port, or -1.
#pragma once

#include <string>

namespace mn::testing {

int ConnectUnix(const std::string& path);
int ConnectTcp(int port);  // 127.0.0.1:port

}  // namespace mn::testing
