# SPDX-License-Identifier: Apache-2.0
# find_package(OpenCV) for the arm64 cross build (toolchain/aarch64-linux-gnu.cmake), when
# only some OpenCV modules' arm64 -dev packages are installed (libopencv-core-dev:arm64 and
# the like: Multi-Arch: same, beside the host's) and not libopencv-dev:arm64, which holds
# OpenCV's own config but cannot be installed beside libopencv-dev:amd64. Imports each
# requested module found in the multiarch directories as the target opencv_<module>, as
# OpenCV's config does; a required module that is missing fails the find with its name.
include(${CMAKE_CURRENT_LIST_DIR}/OpenCVConfig-version.cmake)
set(OpenCV_VERSION ${PACKAGE_VERSION})
set(OpenCV_VERSION_MAJOR ${OpenCV_VERSION_MAJOR_FOUND})
set(OpenCV_INCLUDE_DIRS "")
foreach(dir /usr/include/opencv4 /usr/include/${CMAKE_LIBRARY_ARCHITECTURE}/opencv4)
  if(EXISTS ${dir})
    list(APPEND OpenCV_INCLUDE_DIRS ${dir})
  endif()
endforeach()

# Each module's OpenCV dependencies among those the project uses (opencv2/<module>.hpp).
set(_mn_cv_deps_imgproc core)
set(_mn_cv_deps_video imgproc core)
set(_mn_cv_deps_imgcodecs imgproc core)
set(_mn_cv_deps_videoio imgcodecs imgproc core)

set(OpenCV_LIBS "")
set(_mn_cv_missing "")
set(_mn_cv_wanted ${OpenCV_FIND_COMPONENTS})
if(NOT _mn_cv_wanted)
  set(_mn_cv_wanted core imgproc video)
endif()
foreach(m IN LISTS _mn_cv_wanted)
  if(NOT TARGET opencv_${m})
    find_library(OpenCV_${m}_LIBRARY NAMES opencv_${m} NO_CMAKE_ENVIRONMENT_PATH NO_SYSTEM_ENVIRONMENT_PATH)
    if(OpenCV_${m}_LIBRARY)
      add_library(opencv_${m} SHARED IMPORTED)
      set(_mn_cv_link "")
      foreach(d IN LISTS _mn_cv_deps_${m})
        list(APPEND _mn_cv_link opencv_${d})
      endforeach()
      set_target_properties(opencv_${m} PROPERTIES
        IMPORTED_LOCATION ${OpenCV_${m}_LIBRARY}
        INTERFACE_INCLUDE_DIRECTORIES "${OpenCV_INCLUDE_DIRS}"
        INTERFACE_LINK_LIBRARIES "${_mn_cv_link}")
    endif()
  endif()
  if(TARGET opencv_${m})
    set(OpenCV_${m}_FOUND TRUE)
    list(APPEND OpenCV_LIBS opencv_${m})
  else()
    set(OpenCV_${m}_FOUND FALSE)
    if(OpenCV_FIND_REQUIRED_${m})
      list(APPEND _mn_cv_missing ${m})
    endif()
  endif()
endforeach()
if(_mn_cv_missing)
  set(OpenCV_FOUND FALSE)
  string(REPLACE ";" " " _mn_cv_missing "${_mn_cv_missing}")
  set(OpenCV_NOT_FOUND_MESSAGE "OpenCV modules not found for ${CMAKE_LIBRARY_ARCHITECTURE}: ${_mn_cv_missing} "
                               "(libopencv-<module>-dev:arm64; imgcodecs and videoio cannot be installed beside "
                               "the host's OpenCV: configure with MARIONETTE_OPENCV_IO=OFF)")
else()
  set(OpenCV_FOUND TRUE)
  message(STATUS "OpenCV ${OpenCV_VERSION} for ${CMAKE_LIBRARY_ARCHITECTURE} (toolchain/opencv-aarch64): ${OpenCV_LIBS}")
endif()
