#!/usr/bin/python3
"""Writes a tiny ONNX graph with YOLOv8-seg's interface for the segmentation tests.

Input `images` [1, 3, 64, 64] (RGB / 255). Outputs:
  output0 [1, 38, 4]: 4 anchors of (cx, cy, w, h, 2 class scores, 32 mask coefficients), constant
          (a zero-weight convolution of the input plus a constant, so the graph runs the input);
  output1 [1, 32, 16, 16]: prototype 0 = 20 * (mean of the 4x4 input cell over channels) - 10,
          the others 0; so a white input cell has logit +10, a black one -10.
Anchors (input pixels):
  0: box (24, 32, 16, 16), class 0 score 0.9, coefficient 0 = +1   -> mask = white cells
  1: box (25, 32, 16, 16), class 0 score 0.8, coefficient 0 = +1   -> removed by NMS
  2: box (40, 10, 8, 8),   class 0 score 0.1                       -> below the threshold
  3: box (48, 32, 16, 16), class 1 score 0.7, coefficient 0 = -1   -> mask = black cells
Run with Debian's python3 (python3-onnx): make_tiny_yolov8seg.py OUT.onnx
"""
import sys

import numpy as np
import onnx
from onnx import TensorProto, helper, numpy_helper

SIZE, PROTO, NC, NM, ANCHORS = 64, 16, 2, 32, 4
CHANNELS = 4 + NC + NM


def main(path):
    head = np.zeros((1, CHANNELS, 1, ANCHORS), np.float32)
    rows = [
        ((24, 32, 16, 16), 0, 0.9, 1.0),
        ((25, 32, 16, 16), 0, 0.8, 1.0),
        ((40, 10, 8, 8), 0, 0.1, 1.0),
        ((48, 32, 16, 16), 1, 0.7, -1.0),
    ]
    for n, (box, cls, score, coeff) in enumerate(rows):
        head[0, 0:4, 0, n] = box
        head[0, 4 + cls, 0, n] = score
        head[0, 4 + NC, 0, n] = coeff

    stride = SIZE // PROTO
    proto_w = np.zeros((NM, 3, stride, stride), np.float32)
    proto_w[0] = 20.0 / (3 * stride * stride)
    proto_b = np.zeros((NM,), np.float32)
    proto_b[0] = -10.0
    head_w = np.zeros((CHANNELS, 3, SIZE, SIZE // ANCHORS), np.float32)
    head_b = np.zeros((CHANNELS,), np.float32)

    inits = [
        numpy_helper.from_array(proto_w, "proto_w"),
        numpy_helper.from_array(proto_b, "proto_b"),
        numpy_helper.from_array(head_w, "head_w"),
        numpy_helper.from_array(head_b, "head_b"),
        numpy_helper.from_array(head, "head_const"),
        numpy_helper.from_array(np.array([1, CHANNELS, ANCHORS], np.int64), "head_shape"),
    ]
    nodes = [
        helper.make_node("Conv", ["images", "proto_w", "proto_b"], ["output1"],
                         kernel_shape=[stride, stride], strides=[stride, stride]),
        helper.make_node("Conv", ["images", "head_w", "head_b"], ["head_zero"],
                         kernel_shape=[SIZE, SIZE // ANCHORS], strides=[SIZE, SIZE // ANCHORS]),
        helper.make_node("Add", ["head_zero", "head_const"], ["head"]),
        helper.make_node("Reshape", ["head", "head_shape"], ["output0"]),
    ]
    graph = helper.make_graph(
        nodes, "tiny_yolov8seg",
        [helper.make_tensor_value_info("images", TensorProto.FLOAT, [1, 3, SIZE, SIZE])],
        [helper.make_tensor_value_info("output0", TensorProto.FLOAT, [1, CHANNELS, ANCHORS]),
         helper.make_tensor_value_info("output1", TensorProto.FLOAT, [1, NM, PROTO, PROTO])],
        inits)
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", 12)])
    model.ir_version = 7
    onnx.checker.check_model(model)
    onnx.save(model, path)


if __name__ == "__main__":
    main(sys.argv[1])
