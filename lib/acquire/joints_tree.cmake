# SPDX-License-Identifier: Apache-2.0
# Joints (Eq. 12-21) and kinematic tree sources of marionette_acquire; included by lib/acquire/CMakeLists.txt.
target_sources(marionette_acquire PRIVATE ${CMAKE_CURRENT_LIST_DIR}/joints.cpp ${CMAKE_CURRENT_LIST_DIR}/tree.cpp)
