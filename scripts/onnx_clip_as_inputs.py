#!/usr/bin/python3
"""Rewrites an opset-11 ONNX model's Clip min/max attributes as Clip inputs.

Build-time tool of pmf (Debian's /usr/bin/python3 with python3-onnx). The
converted pose model (scripts/convert_movenet.py) keeps Relu6 as Clip with
min/max *attributes*, because OpenCV 4.6's importer reads only those; from
opset 11 on, ONNX makes them inputs, and onnxruntime rejects the attribute
form. `pmf-bench --peers` runs the pose network on onnxruntime (the peer it
is measured against), so scripts/setup writes this copy next to the original:
the same nodes and weights, each Clip's bounds moved to two scalar float
initializers.

  onnx_clip_as_inputs.py --in movenet_multipose_lightning.onnx \
                         --out movenet_multipose_lightning.onnxruntime.onnx
"""
import argparse
import os
import sys

import numpy as np
import onnx
from onnx import helper, numpy_helper

# ONNX's defaults when a Clip has no bound: the float range.
_NO_BOUND = {"min": np.finfo(np.float32).min, "max": np.finfo(np.float32).max}


def _bounds_from_attributes(node):
    """The node's min and max attribute values (ONNX's defaults when absent), removed from it."""
    values = dict(_NO_BOUND)
    kept = []
    for attribute in node.attribute:
        if attribute.name in values:
            values[attribute.name] = helper.get_attribute_value(attribute)
        else:
            kept.append(attribute)
    del node.attribute[:]
    node.attribute.extend(kept)
    return values["min"], values["max"]


def clip_bounds_as_inputs(model):
    """Moves every Clip's min/max attributes to inputs; returns how many Clips changed."""
    graph = model.graph
    changed = 0
    for node in graph.node:
        if node.op_type != "Clip" or len(node.input) > 1:
            continue
        low, high = _bounds_from_attributes(node)
        names = []
        for suffix, value in (("min", low), ("max", high)):
            name = f"{node.name or node.output[0]}/{suffix}"
            graph.initializer.append(numpy_helper.from_array(np.array(value, np.float32), name))
            names.append(name)
        node.input.extend(names)
        changed += 1
    return changed


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--in", dest="source", required=True, help="ONNX model to read")
    parser.add_argument("--out", required=True, help="ONNX model to write")
    args = parser.parse_args(argv)
    try:
        model = onnx.load(args.source)
        changed = clip_bounds_as_inputs(model)
        onnx.checker.check_model(model)
    except (OSError, onnx.checker.ValidationError) as error:
        print(f"onnx_clip_as_inputs: {error}", file=sys.stderr)
        return 1
    # Never leave a half-written model behind: a reader sees the old file or the new one.
    temporary = args.out + ".tmp"
    onnx.save(model, temporary)
    os.replace(temporary, args.out)
    print(f"onnx_clip_as_inputs: wrote {args.out} ({changed} Clip nodes changed)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
