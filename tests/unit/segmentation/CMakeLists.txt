# A tiny YOLOv8-seg-shaped ONNX graph with predictable outputs, generated at build time.
set(TINY_YOLOV8SEG_ONNX ${CMAKE_CURRENT_BINARY_DIR}/tiny_yolov8seg.onnx)
add_custom_command(
  OUTPUT ${TINY_YOLOV8SEG_ONNX}
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/make_tiny_yolov8seg.py ${TINY_YOLOV8SEG_ONNX}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/make_tiny_yolov8seg.py
  COMMENT "Generating tiny_yolov8seg.onnx")
add_custom_target(tiny_yolov8seg_onnx DEPENDS ${TINY_YOLOV8SEG_ONNX})

add_executable(segmentation_test
  builtin_segmenter_test.cc
  label_masks_test.cc
  onnx_segmenter_test.cc
  segmenter_factory_test.cc
  yolov8_seg_decode_test.cc)
target_include_directories(segmentation_test PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(segmentation_test PRIVATE orchard_segmentation GTest::gtest GTest::gtest_main)
target_compile_definitions(segmentation_test PRIVATE TINY_YOLOV8SEG_ONNX="${TINY_YOLOV8SEG_ONNX}")
add_dependencies(segmentation_test tiny_yolov8seg_onnx)
orchard_warnings(segmentation_test)
gtest_discover_tests(segmentation_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS segmentation)
