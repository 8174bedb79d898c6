#!/usr/bin/python3
"""Tests scripts/convert_facemesh.py on small hand-made tfjs graphs.

The ops the face mesh adds to the MoveNet reader (a convolution with PReLU
fused, PReLU on its own, 2x2 max pooling, zero channels appended before a
residual add) are checked against an independent NumPy implementation of
TensorFlow's semantics, with the ONNX file run by OpenCV 4.6's dnn, the
runtime pmf uses. Runs with Debian's /usr/bin/python3 (python3-onnx, -numpy,
-opencv).
"""

import base64
import json
import os
import struct
import sys
import tempfile
import unittest

import numpy as np

sys.path.insert(0, os.environ.get(
    "PMF_SCRIPTS_DIR", os.path.join(os.path.dirname(__file__), "..", "..", "scripts")))
import convert_facemesh  # noqa: E402
import convert_movenet  # noqa: E402

import cv2  # noqa: E402

SIDE = 16  # [px] the test graph's input


def b64(text):
    return base64.b64encode(text.encode()).decode()


# ---- NumPy reference (NHWC, TensorFlow semantics) -------------------------

def conv_same(x, w_hwio, stride=1):
    """TF SAME convolution: the extra padding row/column at the end."""
    k = w_hwio.shape[0]
    _, h, w, _ = x.shape
    out_h, out_w = -(-h // stride), -(-w // stride)
    total_h = max((out_h - 1) * stride + k - h, 0)
    total_w = max((out_w - 1) * stride + k - w, 0)
    x = np.pad(x, ((0, 0), (total_h // 2, total_h - total_h // 2),
                   (total_w // 2, total_w - total_w // 2), (0, 0)))
    out = np.zeros((1, out_h, out_w, w_hwio.shape[3]))
    for i in range(k):
        for j in range(k):
            patch = x[:, i:i + stride * out_h:stride, j:j + stride * out_w:stride, :]
            out += np.einsum("nhwc,co->nhwo", patch, w_hwio[i, j])
    return out


def prelu(x, alpha):
    return np.where(x >= 0, x, x * alpha)


def maxpool2(x):
    n, h, w, c = x.shape
    return x.reshape(n, h // 2, 2, w // 2, 2, c).max(axis=(2, 4))


# ---- the test graph --------------------------------------------------------

class Graph:
    """A tfjs graph model: nodes plus one weight file."""

    def __init__(self):
        self.nodes = [{"name": "input_1", "op": "Placeholder"}]
        self.weights = {}

    def const(self, name, array):
        self.weights[name] = np.asarray(array)
        self.nodes.append({"name": name, "op": "Const"})
        return name

    def node(self, name, op, inputs, **attr):
        self.nodes.append({"name": name, "op": op, "input": inputs, "attr": attr})
        return name

    def write(self, folder):
        manifest, blob = [], b""
        for name, array in self.weights.items():
            dtype = "int32" if array.dtype.kind == "i" else "float32"
            manifest.append({"name": name, "shape": list(array.shape), "dtype": dtype})
            blob += array.astype(np.int32 if dtype == "int32" else np.float32).tobytes()
        with open(os.path.join(folder, "w.bin"), "wb") as f:
            f.write(blob)
        graph = {"modelTopology": {"node": self.nodes},
                 "weightsManifest": [{"paths": ["w.bin"], "weights": manifest}]}
        path = os.path.join(folder, "graph.json")
        with open(path, "w") as f:
            json.dump(graph, f)
        return path


def conv_attr(fused, stride=1):
    return {"strides": {"list": {"i": ["1", str(stride), str(stride), "1"]}},
            "padding": {"s": b64("SAME")},
            "fused_ops": {"list": {"s": [b64(op) for op in fused]}}}


class ConvertFaceMeshTest(unittest.TestCase):
    def test_prelu_maxpool_channel_pad_match_tensorflow(self):
        rng = np.random.default_rng(21)
        g = Graph()
        w1, b1, a1 = rng.normal(size=(3, 3, 3, 4)), rng.normal(size=4), rng.uniform(0, 0.5, 4)
        w2, b2 = rng.normal(size=(1, 1, 4, 8)), rng.normal(size=8)
        a2 = rng.uniform(0, 0.5, (1, 1, 8))
        conv1 = g.node("conv1", "_FusedConv2D",
                       ["input_1", g.const("w1", w1), g.const("b1", b1), g.const("a1", a1)],
                       **conv_attr(["BiasAdd", "Prelu"]))
        pool = g.node("pool", "MaxPool", [conv1],
                      ksize={"list": {"i": ["1", "2", "2", "1"]}},
                      strides={"list": {"i": ["1", "2", "2", "1"]}}, padding={"s": b64("VALID")})
        pad = g.node("pad", "Pad", [pool, g.const("pads", np.array(
            [[0, 0], [0, 0], [0, 0], [0, 4]], np.int32))])
        conv2 = g.node("conv2", "_FusedConv2D", [pool, g.const("w2", w2), g.const("b2", b2)],
                       **conv_attr(["BiasAdd"]))
        add = g.node("add", "AddV2", [pad, conv2])
        out = g.node("prelu", "Prelu", [add, g.const("a2", a2)])
        with tempfile.TemporaryDirectory() as folder:
            path = g.write(folder)
            model = convert_facemesh.convert(path, {out: ("out", 8)}, input_side=SIDE)
            onnx_path = os.path.join(folder, "m.onnx")
            with open(onnx_path, "wb") as f:
                f.write(model.SerializeToString())
            net = cv2.dnn.readNetFromONNX(onnx_path)
        x = rng.uniform(0, 1, (1, SIDE, SIDE, 3))
        net.setInput(x.transpose(0, 3, 1, 2).astype(np.float32))
        got = net.forward("out").transpose(0, 2, 3, 1)
        pooled = maxpool2(prelu(conv_same(x, w1) + b1, a1))
        want = prelu(np.concatenate([pooled, np.zeros_like(pooled)], axis=3)
                     + conv_same(pooled, w2) + b2, a2.ravel())
        self.assertEqual(got.shape, want.shape)
        np.testing.assert_allclose(got, want, atol=1e-4)

    def test_flat_file_holds_the_same_layers_as_version_two(self):
        # The flat writer's records for the ops the face mesh adds (run on
        # XNNPACK and compared with OpenCV dnn on real crops by
        # tests/face/face_mesh_xnnpack_test.cc): op codes, channel counts,
        # the pool's window, the slopes as the layer's weights.
        rng = np.random.default_rng(22)
        g = Graph()
        alpha = rng.uniform(0, 0.5, 4)
        conv = g.node("conv", "_FusedConv2D",
                      ["input_1", g.const("w", rng.normal(size=(3, 3, 3, 4))),
                       g.const("b", rng.normal(size=4)), g.const("a", alpha)],
                      **conv_attr(["BiasAdd", "Prelu"]))
        pool = g.node("pool", "MaxPool", [conv],
                      ksize={"list": {"i": ["1", "2", "2", "1"]}},
                      strides={"list": {"i": ["1", "2", "2", "1"]}}, padding={"s": b64("VALID")})
        pad = g.node("pad", "Pad", [pool, g.const("pads", np.array(
            [[0, 0], [0, 0], [0, 0], [0, 2]], np.int32))])
        with tempfile.TemporaryDirectory() as folder:
            flat = convert_facemesh.convert_flat(g.write(folder), {pad: ("out", 6)})
        magic, version, in_ch, layers, outputs = struct.unpack_from("<8s4I", flat)
        self.assertEqual((magic, version, in_ch, layers, outputs),
                         (convert_movenet.FLAT_MAGIC, 2, 3, 4, 1))
        offset, records = 24, []
        for _ in range(layers):
            record = struct.unpack_from("<15I2f", flat, offset)
            offset += 68
            op, _, _, cin, cout, kh, kw = record[:7]
            count = {1: kh * kw * cin * cout, 11: cout}.get(op, 0) + (cout if record[14] else 0)
            weights = np.frombuffer(flat, "<f4", count, offset)
            offset += 4 * count
            records.append((op, cin, cout, kh, kw, record[7]))
            if op == 11:
                np.testing.assert_array_equal(weights, alpha.astype(np.float32))
        # conv (3 -> 4, 3x3 stride 1), its PReLU, the 2x2/2 max pool, 2 zero channels.
        self.assertEqual(records, [(1, 3, 4, 3, 3, 1), (11, 4, 4, 1, 1, 1), (6, 4, 4, 2, 2, 2),
                                   (10, 4, 6, 1, 1, 1)])

    def test_unsupported_padding_is_refused(self):
        g = Graph()
        pad = g.node("pad", "Pad", ["input_1", g.const("pads", np.array(
            [[0, 0], [1, 1], [0, 0], [0, 0]], np.int32))])
        with tempfile.TemporaryDirectory() as folder:
            path = g.write(folder)
            with self.assertRaises(convert_movenet.ConversionError):
                convert_facemesh.convert(path, {pad: ("out", 3)}, input_side=SIDE)


if __name__ == "__main__":
    unittest.main()
