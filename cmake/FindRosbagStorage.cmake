# rosbag_storage's own CMake config is broken on Debian 12 (ament/pluginlib
# mismatch, runs Python). Find the libraries directly and expose one
# INTERFACE imported target: Rosbag::storage.
set(_rosbag_libs rosbag_storage roscpp_serialization rostime cpp_common
    console_bridge roslz4)
set(_rosbag_found_libs)
foreach(_lib IN LISTS _rosbag_libs)
  find_library(RosbagStorage_${_lib}_LIBRARY NAMES ${_lib})
  mark_as_advanced(RosbagStorage_${_lib}_LIBRARY)
  if(RosbagStorage_${_lib}_LIBRARY)
    list(APPEND _rosbag_found_libs ${RosbagStorage_${_lib}_LIBRARY})
  else()
    set(RosbagStorage_MISSING "${RosbagStorage_MISSING} ${_lib}")
  endif()
endforeach()
find_path(RosbagStorage_INCLUDE_DIR NAMES rosbag/bag.h)
mark_as_advanced(RosbagStorage_INCLUDE_DIR)

include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(RosbagStorage
  REQUIRED_VARS RosbagStorage_INCLUDE_DIR _rosbag_found_libs
  REASON_FAILURE_MESSAGE "missing libraries:${RosbagStorage_MISSING}")

if(RosbagStorage_FOUND AND NOT TARGET Rosbag::storage)
  add_library(Rosbag::storage INTERFACE IMPORTED)
  set_target_properties(Rosbag::storage PROPERTIES
    # rosbag/bag.h pulls in class_loader, which includes rcpputils and rcutils.
    INTERFACE_INCLUDE_DIRECTORIES
      "${RosbagStorage_INCLUDE_DIR};/usr/include/pluginlib;/usr/include/class_loader;/usr/include/ament_index_cpp;/usr/include/rcpputils;/usr/include/rcutils"
    INTERFACE_LINK_LIBRARIES "${_rosbag_found_libs}")
endif()
