# SPDX-License-Identifier: Apache-2.0
# Feature tracks and track clustering (paper Sect. 3.2); included from lib/acquire/CMakeLists.txt.
target_sources(marionette_acquire PRIVATE ${CMAKE_CURRENT_LIST_DIR}/features.cpp ${CMAKE_CURRENT_LIST_DIR}/track_cluster.cpp)
