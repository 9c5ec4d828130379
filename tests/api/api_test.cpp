// SPDX-License-Identifier: Apache-2.0
// The public header alone: status strings and version identity.
#include <marionette/marionette.h>

#include <gtest/gtest.h>

#include <cstring>
#include <set>
#include <string>

TEST(Api, EveryStatusHasADistinctName) {
  std::set<std::string> names;
  for (int s = 0; s < MN_STATUS_COUNT; ++s) {
    const char* n = mn_status_str(static_cast<mn_status>(s));
    ASSERT_NE(n, nullptr);
    EXPECT_STRNE(n, "unknown status") << s;
    names.insert(n);
  }
  EXPECT_EQ(names.size(), static_cast<std::size_t>(MN_STATUS_COUNT));
  EXPECT_STREQ(mn_status_str(MN_OK), "ok");
  EXPECT_STREQ(mn_status_str(MN_ERROR_TRUNCATED_FRAME), "truncated frame");
}

TEST(Api, OutOfRangeStatusIsUnknownNotACrash) {
  EXPECT_STREQ(mn_status_str(MN_STATUS_COUNT), "unknown status");
  EXPECT_STREQ(mn_status_str(static_cast<mn_status>(-1)), "unknown status");
  EXPECT_STREQ(mn_status_str(static_cast<mn_status>(1000)), "unknown status");
}

TEST(Api, VersionMatchesTheHeaders) {
  int api = 0;
  EXPECT_STREQ(mn_version(&api), MN_VERSION_STRING);
  EXPECT_EQ(api, MN_API_VERSION);
  EXPECT_STREQ(mn_version(nullptr), MN_VERSION_STRING);
}
