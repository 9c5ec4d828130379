# SPDX-License-Identifier: Apache-2.0
# marionetted, the kiosk daemon (capture backends, pose server, config, systemd).
# It is built by the daemon issue; until then this folder holds no target.
