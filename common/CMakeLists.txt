add_subdirectory(base)
add_subdirectory(geometry)
add_subdirectory(assignment)
add_subdirectory(metrics)
# The 3D localization pipeline, in dependency order:
# segmentation -> fusion -> tracking -> refinement, sizing, trees -> localize.
foreach(dir segmentation fusion tracking refinement sizing trees localize)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
