# Instance segmentation backends (METHOD.md B.1): built-in colour/shape, YOLOv8-seg through
# OpenCV DNN, and masks supplied with the data.
add_library(orchard_segmentation
  builtin_options.cc
  builtin_segmenter.cc
  disc_split.cc
  fruit_colour.cc
  label_masks.cc
  onnx_options.cc
  onnx_segmenter.cc
  segmenter_factory.cc
  tight_instance.cc
  yolov8_seg_decode.cc)
target_include_directories(orchard_segmentation PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_include_directories(orchard_segmentation SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(orchard_segmentation PUBLIC
  ${OpenCV_LIBS} orchard_base absl::status absl::statusor)
orchard_warnings(orchard_segmentation)
