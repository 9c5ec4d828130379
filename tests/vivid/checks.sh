# SPDX-License-Identifier: Apache-2.0
# The checks each guest payload reports (sourced by run.sh): the host fails the test
# when any of them has no "VIVID-TEST: PASS <name>" line in the guest's serial output.
# shellcheck disable=SC2034
V4L2CTL_CHECKS=(ctl-info ctl-formats ctl-controls ctl-stream-YUYV ctl-stream-NV12 ctl-seq-wrap ctl-error-flag ctl-drop ctl-disconnect ctl-after-disconnect)
DAEMON_CHECKS=(d-open-YUYV d-stream-YUYV d-error-flag d-drop d-fatal-error d-disconnect d-stop-yuyv d-open-NV12 d-stream-NV12 d-seq-wrap d-stop-nv12 d-open-GREY d-stream-GREY d-ts-wrap d-stop-grey d-refuse-MJPEG)
