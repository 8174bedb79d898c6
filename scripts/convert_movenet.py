#!/usr/bin/python3
"""Converts MoveNet MultiPose Lightning from its TensorFlow.js graph to ONNX
and to pmf's flat XNNPACK file.

Build-time tool of pmf (Debian's /usr/bin/python3 with python3-onnx and
python3-numpy; nothing here runs in the server). Only the network part is kept:
from the normalised image to the six head tensors. The CenterNet-style decoding
that follows the heads in the original graph (MaxPool peaks, TopK, GatherNd,
...) is C++ in modules/pose, so that the number of people is not capped at 6.

The tfjs graph is first read into layers in TensorFlow's own terms (NHWC, TF
weight layouts, SAME/VALID padding, fused activation); both writers start from
that one list, so the two files cannot describe different networks.

ONNX model (--out; run by OpenCV dnn, the reference backend):
  input  "image": float32 NCHW [1, 3, H, W], RGB already normalised to
         x / 127.5 - 1 (the graph's own pre-processing), H and W multiples of 32.
  outputs (all at stride 4, NCHW): "centre" (1 ch, sigmoid), "keypoint_heatmap"
         (17 ch, sigmoid), "keypoint_regress" (34), "keypoint_offset" (34),
         "box_scale" (2), "box_offset" (2).

OpenCV 4.6 importer constraints honoured here: Relu6 becomes Clip with min/max
*attributes* (the 4.6 importer ignores Clip's opset-11 inputs), Resize is the
opset-11 form with half_pixel coordinates, and TF "SAME" padding becomes
explicit, possibly asymmetric, ONNX pads (TF puts the extra row/column at the
end; for stride 2 on the even sizes a multiple-of-32 input guarantees, that is
the same for every input size, so the model keeps a dynamic H and W).

Flat XNNPACK file (--xnnpack-out; read by modules/nn/src/flat_model.cc, which
must change with FLAT_VERSION; also written for the face mesh by
convert_facemesh.py through write_flat). XNNPACK has no model format of its
own: its subgraph API takes each op with its weights, so the file holds the
data of those calls, in order. Little-endian, no alignment padding:
  header   8 bytes magic b"PMF-XNN\0", then uint32 version, input_channels (3),
           layer_count, output_count. The version is the oldest that has
           every op the file uses (a file without PReLU is still version 1,
           so MoveNet's file is the same bytes for builds before version 2);
           a reader takes every version up to its own.
  layers   layer_count records in topological order. Value ids: 0 is the input
           image (NHWC [1, H, W, input_channels], normalised as the ONNX
           input), layer i (from 0) produces value i + 1. A record is 15 uint32
             op (version 1: 1 conv2d, 2 depthwise conv2d, 3 add, 4 bilinear
                 resize, 5 sigmoid, 6 max pool, 10 zero pad; 7-9, average and
                 global average pool, fully connected, are only built in
                 memory, by modules/face for dlib's ResNet; version 2: 11
                 PReLU), input0, input1 (value ids; 0xFFFFFFFF = unused),
             input_channels, output_channels, kernel_height, kernel_width,
             stride_height, stride_width (resize: the upscale factor),
             pad_top, pad_right, pad_bottom, pad_left (XNNPACK's argument order;
                 TF SAME for inputs whose sides are multiples of 32),
             depth_multiplier (depthwise; else 1), has_bias (0 or 1)
           then 2 float32 output_min, output_max (the fused activation as a
           clamp: none = -inf..inf, Relu = 0..inf, Relu6 = 0..6), then the
           float32 weights in XNNPACK's layouts:
             conv2d     filter [output_channels, kernel_h, kernel_w, input_channels] (OHWI)
             depthwise  filter [1, kernel_h, kernel_w, input_channels * depth_multiplier]
                        (channel c * depth_multiplier + m: TF's [H, W, C, M] flattened)
             prelu      slopes [channels]: x >= 0 ? x : slope[c] * x; no clamp
                        (output_min/max -inf..inf: XNNPACK's PReLU has none)
           and then bias [output_channels] when has_bias. Add sums two equal
           shapes; resize is bilinear with half-pixel centres (TF's
           half_pixel_centers=True), output size = factor x input size; zero
           pad adds the pads in pixels and output_channels - input_channels
           zero channels after the input's (the face mesh pads only channels).
  outputs  output_count entries: uint32 value_id, uint32 channels, uint32
           name_length, name (UTF-8; the ONNX output names above)
  trailer  uint32 CRC-32 (zlib's) of every byte before it, so that a truncated
           or damaged copy is refused instead of giving wrong keypoints.
"""

import argparse
import base64
import hashlib
import json
import os
import struct
import sys
import zlib

import numpy as np
from onnx import TensorProto, helper, numpy_helper

# The original graph's node that holds the normalised image (x / 127.5 - 1).
NORMALISED_INPUT = "StatefulPartitionedCall/sub_1"

# Head node in the tfjs graph -> (output name in our model, channels).
HEAD_OUTPUTS = {
    "StatefulPartitionedCall/Sigmoid": ("centre", 1),
    "StatefulPartitionedCall/Sigmoid_1": ("keypoint_heatmap", 17),
    "StatefulPartitionedCall/kpt_regress_0/conv2d_8/BiasAdd": ("keypoint_regress", 34),
    "StatefulPartitionedCall/kpt_offset_0/conv2d_9/BiasAdd": ("keypoint_offset", 34),
    "StatefulPartitionedCall/box_scale_0/conv2d_5/BiasAdd": ("box_scale", 2),
    "StatefulPartitionedCall/box_offset_0/conv2d_6/BiasAdd": ("box_offset", 2),
}

OPSET = 11

FLAT_MAGIC = b"PMF-XNN\0"
FLAT_VERSION = 2  # the newest; a file carries the oldest its ops allow
FLAT_OPS = {"conv": 1, "depthwise": 2, "add": 3, "resize": 4, "sigmoid": 5, "maxpool": 6,
            "pad_channels": 10, "prelu": 11}
# Ops added after version 1 -> the version that added them.
FLAT_OP_VERSIONS = {"prelu": 2}
FLAT_UNUSED = 0xFFFFFFFF
# Fused activation -> XNNPACK's output clamp.
FLAT_CLAMPS = {None: (-np.inf, np.inf), "Relu": (0.0, np.inf), "Relu6": (0.0, 6.0)}


class ConversionError(Exception):
    pass


def load_weights(graph_json, weights_dir):
    """Returns {name: float32/int32 ndarray} from the tfjs weightsManifest."""
    weights = {}
    for group in graph_json["weightsManifest"]:
        blob = b""
        for path in group["paths"]:
            with open(os.path.join(weights_dir, path), "rb") as f:
                blob += f.read()
        offset = 0
        for entry in group["weights"]:
            array, offset = _read_weight(entry, blob, offset)
            weights[entry["name"]] = array
        if offset != len(blob):
            raise ConversionError(
                f"weights use {offset} bytes but the files hold {len(blob)}")
    return weights


def _read_weight(entry, blob, offset):
    shape = [int(d) for d in entry["shape"]]
    count = int(np.prod(shape)) if shape else 1
    quantization = entry.get("quantization")
    stored_names = {"float32": np.float32, "int32": np.int32, "float16": np.float16,
                    "uint8": np.uint8, "uint16": np.uint16}
    stored_name = quantization["dtype"] if quantization else entry["dtype"]
    if stored_name not in stored_names:
        raise ConversionError(f"unsupported storage {stored_name} for {entry['name']}")
    stored = np.dtype(stored_names[stored_name])
    end = offset + count * stored.itemsize
    if end > len(blob):
        raise ConversionError(f"weight {entry['name']} runs past the end of the weight files")
    values = np.frombuffer(blob, dtype=stored, count=count, offset=offset)
    if quantization and stored_name in ("uint8", "uint16"):
        # Affine quantisation: value = q * scale + min.
        values = values.astype(np.float32) * np.float32(quantization["scale"]) + np.float32(
            quantization["min"])
    elif stored_name == "float16":
        values = values.astype(np.float32)
    return values.reshape(shape), end


def _attr_string(node, key, default=None):
    value = node.get("attr", {}).get(key)
    if value is None:
        return default
    return base64.b64decode(value["s"]).decode()


def _attr_ints(node, key):
    value = node.get("attr", {}).get(key, {}).get("list", {}).get("i", [])
    return [int(v) for v in value]


def _fused_ops(node):
    items = node.get("attr", {}).get("fused_ops", {}).get("list", {}).get("s", [])
    return [base64.b64decode(s).decode() for s in items]


def _attr_bool(node, key):
    return bool(node.get("attr", {}).get(key, {}).get("b", False))


def same_pads(kernel, stride):
    """ONNX pads [top, left, bottom, right] equal to TF SAME for even inputs.

    TF: total = max((ceil(n / s) - 1) * s + k - n, 0), extra at the end. With s = 1
    that is k - 1 for any n; with s = 2 and n even it is k - 2.
    """
    total = kernel - 1 if stride == 1 else max(kernel - stride, 0)
    begin = total // 2
    return [begin, begin, total - begin, total - begin]


def symmetric_equivalent(weight_oihw, pads):
    """Same convolution with symmetric pads: the kernel grows by one row and
    column of zeros in front, and both sides pad by the larger amount.

    TF SAME with stride 2 pads (0, 1): output j reads rows 2j .. 2j+k-1. With pads
    (1, 1) and a (k+1)-tall kernel whose first row is zero, output j reads rows
    2j-1 .. 2j+k-1, the first with weight zero: the same sum, the same output
    size. OpenCV 4.6 runs an asymmetric pad as a separate Padding layer that
    copies the whole tensor; this avoids it.
    """
    top, left, bottom, right = pads
    if (bottom - top, right - left) != (1, 1):
        raise ConversionError(f"unexpected asymmetric pads {pads}")
    out_ch, in_ch, height, width = weight_oihw.shape
    grown = np.zeros((out_ch, in_ch, height + 1, width + 1), weight_oihw.dtype)
    grown[:, :, 1:, 1:] = weight_oihw
    return grown, [bottom, right, bottom, right]


class Layer:
    """One op of the network in TensorFlow's terms: NHWC, weights in TF layouts
    (conv HWIO, depthwise HWCM), padding "SAME" or "VALID", fused activation
    None, "Relu" or "Relu6". `inputs` are value ids: 0 is the image, layer i
    produces value i + 1."""

    def __init__(self, op, name, inputs, channels, weight=None, bias=None, stride=1,
                 padding="VALID", activation=None, factor=1):
        self.op = op
        self.name = name  # tfjs node name
        self.inputs = inputs
        self.channels = channels  # output channels
        self.weight = weight
        self.bias = bias
        self.stride = stride
        self.padding = padding
        self.activation = activation
        self.factor = factor  # resize only


class GraphReader:
    """Walks the tfjs graph from the heads back to the input and lists the
    layers in topological (post-)order, checking every op on the way."""

    def __init__(self, graph_json, weights, input_node, input_channels=3):
        self.nodes = {n["name"]: n for n in graph_json["modelTopology"]["node"]}
        self.input_node = input_node
        self.weights = weights
        self.layers = []
        self.channels = [input_channels]  # per value id
        self.value_of = {input_node: 0}  # tfjs node name -> value id

    def read(self, outputs):
        """(layers, [(output name, value id, channels)]) for
        outputs = {tfjs node: (output name, channels)}."""
        heads = []
        for tf_name, (out_name, channels) in outputs.items():
            value = self._value(tf_name)
            if self.channels[value] != channels:
                raise ConversionError(f"head {tf_name} has {self.channels[value]} channels, "
                                      f"expected {channels}")
            heads.append((out_name, value, channels))
        return self.layers, heads

    def _value(self, tf_name):
        """Value id of a tfjs node, reading its inputs first."""
        if tf_name in self.value_of:
            return self.value_of[tf_name]
        node = self.nodes.get(tf_name)
        if node is None:
            raise ConversionError(f"graph has no node {tf_name}")
        handler = {
            "_FusedConv2D": self._conv,
            "FusedDepthwiseConv2dNative": self._depthwise,
            "DepthwiseConv2dNative": self._depthwise,
            "AddV2": self._add,
            "ResizeBilinear": self._resize,
            "Sigmoid": self._sigmoid,
        }.get(node["op"])
        if handler is None:
            raise ConversionError(f"unsupported op {node['op']} at {tf_name}")
        layer = handler(node)
        self.layers.append(layer)
        self.channels.append(layer.channels)
        self.value_of[tf_name] = len(self.layers)
        return self.value_of[tf_name]

    def _weight(self, name):
        if name not in self.weights:
            raise ConversionError(f"missing weight {name}")
        return self.weights[name]

    def _conv_layer(self, node, op, weight, bias, channels):
        data = self._value(node["input"][0])
        name = "tf:" + node["name"]
        if _attr_ints(node, "dilations") not in ([], [1, 1, 1, 1]):
            raise ConversionError(f"dilated convolution at {name}")
        in_channels = weight.shape[2]
        if self.channels[data] != in_channels:
            raise ConversionError(f"{name} takes {in_channels} channels, its input has "
                                  f"{self.channels[data]}")
        return Layer(op, node["name"], [data], channels, weight=weight.astype(np.float32),
                     bias=None if bias is None else bias.astype(np.float32),
                     stride=_attr_ints(node, "strides")[1], padding=_attr_string(node, "padding"),
                     activation=self._activation(node))

    def _activation(self, node):
        ops = _fused_ops(node)
        extra = [op for op in ops if op != "BiasAdd"]
        if not extra:
            return None
        if extra in (["Relu"], ["Relu6"]):
            return extra[0]
        raise ConversionError(f"unsupported fused ops {ops} at {node['name']}")

    def _conv(self, node):
        weight_hwio = self._weight(node["input"][1])
        ops = _fused_ops(node)
        bias = self._weight(node["input"][2]) if "BiasAdd" in ops else None
        return self._conv_layer(node, "conv", weight_hwio, bias, weight_hwio.shape[3])

    def _depthwise(self, node):
        weight_hwcm = self._weight(node["input"][1])
        _, _, channels, multiplier = weight_hwcm.shape
        bias = None
        if node["op"] == "FusedDepthwiseConv2dNative":
            bias = self._weight(node["input"][2]) if "BiasAdd" in _fused_ops(node) else None
        return self._conv_layer(node, "depthwise", weight_hwcm, bias, channels * multiplier)

    def _add(self, node):
        a, b = (self._value(i) for i in node["input"][:2])
        if self.channels[a] != self.channels[b]:
            raise ConversionError(f"add {node['name']} of {self.channels[a]} and "
                                  f"{self.channels[b]} channels")
        return Layer("add", node["name"], [a, b], self.channels[a])

    def _resize(self, node):
        if _attr_bool(node, "align_corners") or not _attr_bool(node, "half_pixel_centers"):
            raise ConversionError(f"only half-pixel bilinear resize is supported ({node['name']})")
        # The tfjs graph computes the target size as 2 * input size (the node's
        # second input is shape * 2); the x2 factor is checked on the const.
        data = self._value(node["input"][0])
        self._check_upsample_factor(node)
        return Layer("resize", node["name"], [data], self.channels[data], factor=2)

    def _check_upsample_factor(self, node):
        size_node = self.nodes.get(node["input"][1])
        if size_node is None or size_node["op"] != "Mul":
            raise ConversionError(f"unexpected size input for {node['name']}")
        for operand in size_node["input"]:
            if operand in self.weights:
                factor = self.weights[operand]
                if not np.all(factor == 2):
                    raise ConversionError(f"resize factor {factor} at {node['name']}, expected 2")
                return
        raise ConversionError(f"cannot find the resize factor of {node['name']}")

    def _sigmoid(self, node):
        data = self._value(node["input"][0])
        return Layer("sigmoid", node["name"], [data], self.channels[data])


def tf_same_pads(layer):
    """[top, left, bottom, right] of a conv layer (TF SAME or VALID)."""
    if layer.padding == "SAME":
        height, width = layer.weight.shape[:2]
        vertical, horizontal = same_pads(height, layer.stride), same_pads(width, layer.stride)
        return [vertical[0], horizontal[1], vertical[2], horizontal[3]]
    if layer.padding == "VALID":
        return [0, 0, 0, 0]
    raise ConversionError(f"unsupported padding {layer.padding} at {layer.name}")


class OnnxWriter:
    """Layers -> ONNX graph for OpenCV 4.6 (see the module docstring)."""

    def __init__(self):
        self.onnx_nodes = []
        self.initializers = []
        # ONNX tensor name per value id. Internal tensors carry a "tf:" prefix
        # so that no graph node can clash with an output name.
        self.names = ["image"]

    def write(self, layers, heads):
        for layer in layers:
            emit = {"conv": self._conv, "depthwise": self._depthwise, "add": self._add,
                    "resize": self._resize, "sigmoid": self._sigmoid}[layer.op]
            self.names.append(emit(layer, "tf:" + layer.name))
        for out_name, value, _ in heads:
            self.onnx_nodes.append(
                helper.make_node("Identity", [self.names[value]], [out_name], name=out_name))
        image = helper.make_tensor_value_info("image", TensorProto.FLOAT, [1, 3, "height", "width"])
        # OpenCV's importer wants a shape on every graph output.
        outs = [
            helper.make_tensor_value_info(out_name, TensorProto.FLOAT,
                                          [1, channels, "grid_height", "grid_width"])
            for out_name, _, channels in heads
        ]
        graph = helper.make_graph(self.onnx_nodes, "movenet_multipose_lightning", [image], outs,
                                  initializer=self.initializers)
        model = helper.make_model(graph, producer_name="pmf convert_movenet",
                                  opset_imports=[helper.make_opsetid("", OPSET)])
        model.ir_version = 6
        return model

    def _initializer(self, name, array):
        self.initializers.append(numpy_helper.from_array(np.ascontiguousarray(array), name))
        return name

    def _conv(self, layer, name):
        return self._conv_node(layer, name, layer.weight.transpose(3, 2, 0, 1), group=1)

    def _depthwise(self, layer, name):
        # TF depthwise weights are [H, W, C, multiplier]; ONNX grouped conv wants
        # [C * multiplier, 1, H, W] with group = C.
        height, width, channels, multiplier = layer.weight.shape
        oihw = layer.weight.transpose(2, 3, 0, 1).reshape(channels * multiplier, 1, height, width)
        return self._conv_node(layer, name, oihw, group=channels)

    def _conv_node(self, layer, name, weight_oihw, group):
        data = self.names[layer.inputs[0]]
        kernel = weight_oihw.shape[2]
        top, left, bottom, right = tf_same_pads(layer)
        pads = [top, left, bottom, right]
        # Only for full convolutions: a 4x4 depthwise kernel leaves OpenCV's fast
        # 3x3 depthwise path and costs more than the Padding layer it saves.
        if pads[0] != pads[2] and group == 1:
            weight_oihw, pads = symmetric_equivalent(weight_oihw, pads)
            kernel = weight_oihw.shape[2]
        inputs = [data, self._initializer(name + "/W", weight_oihw.astype(np.float32))]
        if layer.bias is not None:
            inputs.append(self._initializer(name + "/B", layer.bias))
        conv_out = name + "/conv"
        self.onnx_nodes.append(
            helper.make_node("Conv", inputs, [conv_out], name=name + "/Conv",
                             kernel_shape=[kernel, kernel], strides=[layer.stride, layer.stride],
                             pads=pads, group=group))
        return self._activation(layer, name, conv_out)

    def _activation(self, layer, name, tensor):
        if layer.activation == "Relu":
            out = name + "/relu"
            self.onnx_nodes.append(helper.make_node("Relu", [tensor], [out], name=out))
            return out
        if layer.activation == "Relu6":
            out = name + "/relu6"
            self.onnx_nodes.append(
                helper.make_node("Clip", [tensor], [out], name=out, min=0.0, max=6.0))
            return out
        return tensor

    def _add(self, layer, name):
        a, b = (self.names[i] for i in layer.inputs)
        self.onnx_nodes.append(helper.make_node("Add", [a, b], [name], name=name))
        return name

    def _resize(self, layer, name):
        data = self.names[layer.inputs[0]]
        roi = self._initializer(name + "/roi", np.zeros(0, np.float32))
        factor = float(layer.factor)
        scales = self._initializer(name + "/scales", np.array([1, 1, factor, factor], np.float32))
        self.onnx_nodes.append(
            helper.make_node("Resize", [data, roi, scales], [name], name=name, mode="linear",
                             coordinate_transformation_mode="half_pixel"))
        return name

    def _sigmoid(self, layer, name):
        data = self.names[layer.inputs[0]]
        self.onnx_nodes.append(helper.make_node("Sigmoid", [data], [name], name=name))
        return name


def flat_layer_record(layer, input_channels):
    """The 15 uint32 + 2 float32 record of one layer and its float32 weights in
    XNNPACK's layouts (see the module docstring)."""
    inputs = layer.inputs + [FLAT_UNUSED] * (2 - len(layer.inputs))
    kernel_h = kernel_w = stride = multiplier = 1
    pads = [0, 0, 0, 0]  # top, left, bottom, right
    weights = []
    if layer.op == "prelu":
        weights.append(layer.weight)  # one slope per channel
    elif layer.op == "maxpool":
        kernel_h = kernel_w = layer.stride  # non-overlapping windows (the face mesh's 2x2/2)
    if layer.op == "conv":
        kernel_h, kernel_w = layer.weight.shape[:2]
        weights.append(layer.weight.transpose(3, 0, 1, 2))  # HWIO -> OHWI
    elif layer.op == "depthwise":
        kernel_h, kernel_w, _, multiplier = layer.weight.shape
        weights.append(layer.weight.reshape(1, kernel_h, kernel_w, -1))  # HWCM -> 1HW(C*M)
    if layer.op in ("conv", "depthwise"):
        stride = layer.stride
        pads = tf_same_pads(layer)
        if layer.bias is not None:
            weights.append(layer.bias)
    elif layer.op in ("resize", "maxpool"):
        stride = layer.factor if layer.op == "resize" else layer.stride
    top, left, bottom, right = pads
    output_min, output_max = FLAT_CLAMPS[layer.activation]
    record = struct.pack("<15I2f", FLAT_OPS[layer.op], inputs[0], inputs[1], input_channels,
                         layer.channels, kernel_h, kernel_w, stride, stride, top, right, bottom,
                         left, multiplier, int(layer.bias is not None), output_min, output_max)
    return record + b"".join(np.ascontiguousarray(w, "<f4").tobytes() for w in weights)


def write_flat(layers, heads, input_channels=3):
    """The flat XNNPACK file (bytes) of the layers and their heads."""
    channels = [input_channels] + [layer.channels for layer in layers]
    version = max([1] + [FLAT_OP_VERSIONS.get(layer.op, 1) for layer in layers])
    parts = [FLAT_MAGIC, struct.pack("<4I", version, input_channels, len(layers), len(heads))]
    for layer in layers:
        parts.append(flat_layer_record(layer, channels[layer.inputs[0]]))
    for out_name, value, out_channels in heads:
        name = out_name.encode()
        parts.append(struct.pack("<3I", value, out_channels, len(name)) + name)
    body = b"".join(parts)
    return body + struct.pack("<I", zlib.crc32(body))


def check_normalisation(weights):
    """The converted model expects x / 127.5 - 1; fail if the graph says otherwise."""
    mean = weights.get("StatefulPartitionedCall/Reshape")
    inv_std = weights.get("StatefulPartitionedCall/truediv")
    shift = weights.get("StatefulPartitionedCall/sub_1/y")
    if mean is None or inv_std is None or shift is None:
        raise ConversionError("cannot find the graph's input normalisation constants")
    # (x - mean) * inv_std - shift == x / 127.5 - 1  <=>  mean = 0, inv_std = 1/127.5, shift = 1
    # or an equivalent affine form; compare the affine maps on 0 and 255.
    for x in (0.0, 255.0):
        got = (x - mean.ravel()) * inv_std.ravel() - shift.ravel()
        want = x / 127.5 - 1.0
        if not np.allclose(got, want, atol=1e-3):
            raise ConversionError(f"input normalisation maps {x} to {got}, expected {want}")


def read_layers(graph_path, input_node=NORMALISED_INPUT, outputs=None):
    """(layers, heads) of the graph from `input_node` (fed as "image") to
    `outputs` ({tfjs node: (output name, channels)}; default: MoveNet's six heads)."""
    with open(graph_path) as f:
        graph_json = json.load(f)
    weights = load_weights(graph_json, os.path.dirname(os.path.abspath(graph_path)))
    if input_node == NORMALISED_INPUT:
        check_normalisation(weights)
    return GraphReader(graph_json, weights, input_node).read(outputs or HEAD_OUTPUTS)


def convert(graph_path, input_node=NORMALISED_INPUT, outputs=None):
    """ONNX model of the graph (arguments as read_layers)."""
    return OnnxWriter().write(*read_layers(graph_path, input_node, outputs))


def convert_flat(graph_path, input_node=NORMALISED_INPUT, outputs=None):
    """Flat XNNPACK file (bytes) of the graph (arguments as read_layers)."""
    return write_flat(*read_layers(graph_path, input_node, outputs))


def _write_atomically(path, data):
    """Never leave a half-written model behind: a reader sees the old file or the new one."""
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    temporary = path + ".tmp"
    with open(temporary, "wb") as f:
        f.write(data)
    os.replace(temporary, path)
    return hashlib.sha256(data).hexdigest()


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--graph", required=True, help="movenet-multipose.json (tfjs graph model)")
    parser.add_argument("--out", required=True, help="ONNX file to write")
    parser.add_argument("--xnnpack-out", help="flat XNNPACK file to write as well")
    args = parser.parse_args(argv)
    try:
        layers, heads = read_layers(args.graph)
        model = OnnxWriter().write(layers, heads)
        flat = write_flat(layers, heads) if args.xnnpack_out else None
    except (ConversionError, OSError, KeyError, ValueError) as error:
        print(f"convert_movenet: {error}", file=sys.stderr)
        return 1
    digest = _write_atomically(args.out, model.SerializeToString())
    print(f"convert_movenet: wrote {args.out} ({len(model.graph.node)} nodes, sha256 {digest[:16]})")
    if flat is not None:
        digest = _write_atomically(args.xnnpack_out, flat)
        print(f"convert_movenet: wrote {args.xnnpack_out} ({len(layers)} layers, "
              f"sha256 {digest[:16]})")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
