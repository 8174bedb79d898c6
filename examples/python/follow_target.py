#!/usr/bin/env python3
"""Follow the registered target (the stereo wheelchair).

    follow_target.py --register NAME TURN_DIR [FRAME...] [--server ADDR]
    follow_target.py --model ID FRAME... [--cycle S]

--register sends a recorded 360-degree turn of the target at ~1 m
(CreateTargetModel) and prints the new model's id; --model uses a model
registered before (`pmf target list`). TURN_DIR holds colour frames
(*.png / *.jpg, in name order), each with <stem>.depth.png: a 16-bit
one-channel PNG of the depth in millimetres (0 = none), registered pixel for
pixel to the frame. build/bin/pmf-record-turn makes one from a stereo rig's
recording ("Recording a turn" in docs/following.md also covers depth
cameras); on a machine without a recording, a demonstration turn:

    build/bin/pmf-record-turn demo /tmp/demo
    follow_target.py --register "floral shirt" /tmp/demo/turn /tmp/demo/scene/basketball1.png
Each FRAME (with its <stem>.depth.png) then goes through one Follow stream,
one frame every --cycle seconds of recorded time (the paper's 0.5 s), and
each answer is printed, as the wheelchair's base would receive it:

    t 0.0 s  FOUND      target (2.00, -0.38) m  score 1.87  v 0.00 m/s  w -0.15 rad/s
    t 5.0 s  PREDICTED  target (2.00, -0.38) m  score 0.00  v 0.25 m/s  w -0.10 rad/s
    t 9.0 s  LOST       ...                                  v 0.00 m/s  w 0.00 rad/s

Target positions are in the robot frame (x forward, y left, metres);
v (forward, m/s) and w (counter-clockwise, rad/s) are within the server's
speed and acceleration limits (config keys following.max_linear_mps ...).
On the wheelchair, FRAME is the stereo camera's left image with its depth
and (v, w) goes to the base controller. Needs python3-opencv for the depth
PNGs.
"""

import argparse
import pathlib
import sys

import grpc

import pmf_robot
from pmf_robot import common_pb2, following_pb2

try:
    import cv2
except ImportError:  # pragma: no cover - a message instead of a trace
    pmf_robot.fail("needs OpenCV's Python module for the depth PNGs (Debian: python3-opencv)")

IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg")


def depth_of(frame):
    """<stem>.depth.png next to `frame` as a DepthSource (16-bit millimetres)."""
    path = frame.with_name(frame.stem + ".depth.png")
    if not path.is_file():
        pmf_robot.fail(f"cannot read {path}: no such file (the depth of {frame.name})")
    depth = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    if depth is None or depth.dtype.name != "uint16" or depth.ndim != 2:
        pmf_robot.fail(f"cannot read {path}: not a 16-bit one-channel depth PNG "
                       f"(the depth of {frame.name})")
    height, width = depth.shape
    return following_pb2.DepthSource(depth=following_pb2.DepthImage(
        width=width, height=height, format=following_pb2.DEPTH_FORMAT_UINT16_MM,
        data=depth.astype("<u2").tobytes()))


def colour_frames(directory):
    """The colour frames of a turn directory, in name order."""
    try:
        entries = list(pathlib.Path(directory).iterdir())
    except OSError as error:
        pmf_robot.fail(f"cannot read {directory}: {error.strerror or error}")
    frames = sorted(p for p in entries
                    if p.suffix.lower() in IMAGE_SUFFIXES and not p.name.endswith(".depth.png"))
    if not frames:
        pmf_robot.fail(f"cannot read {directory}: no colour frames (*.png, *.jpg) in it")
    return frames


def image_and_depth(frame):
    """A frame's encoded image and its depth, both checked."""
    return common_pb2.ImageData(encoded=pmf_robot.read_image(frame)), depth_of(frame)


# Every file is read and checked in the main thread before a stream starts:
# sys.exit in the thread that feeds a gRPC request stream ends that thread
# only, and the call would wait for its deadline.

def turn_frames(name, turn_dir):
    """The TargetFrames of a recorded turn, every file read."""
    frames = []
    for index, frame in enumerate(colour_frames(turn_dir)):
        image, depth = image_and_depth(frame)
        frames.append(following_pb2.TargetFrame(model_name=name if index == 0 else "",
                                                image=image, depth=depth))
    return frames


def follow_frames(frames, cycle_s):
    """The FollowFrames of FRAME..., one every cycle_s of recorded time; model_id set later."""
    requests = []
    for index, frame in enumerate(frames):
        image, depth = image_and_depth(frame)
        request = following_pb2.FollowFrame(image=image, depth=depth)
        seconds = index * cycle_s
        request.timestamp.seconds = int(seconds)
        request.timestamp.nanos = int(round((seconds - int(seconds)) * 1e9))
        requests.append(request)
    return requests


def register(stub, options, frames):
    model = stub.CreateTargetModel(iter(frames), **options)
    print(f"registered {model.name}: model {model.model_id} ({model.num_model_images} model "
          f"images of {model.num_frames_received} frames, {model.num_representatives} "
          f"representatives)")
    return model.model_id


def follow(stub, options, model_id, requests, cycle_s):
    requests[0].model_id = model_id
    for index, command in enumerate(stub.Follow(iter(requests), **options)):
        state = following_pb2.TargetState.Name(command.state).replace("TARGET_STATE_", "")
        target = command.target_position
        where = (f"target ({target.x:.2f}, {target.y:+.2f}) m  score {command.score:.2f}"
                 if command.state != following_pb2.TARGET_STATE_LOST else "no target")
        print(f"t {index * cycle_s:.1f} s  {state:<9}  {where}  "
              f"v {command.command.linear:.2f} m/s  w {command.command.angular:+.2f} rad/s")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    pmf_robot.add_server_arguments(parser)
    which = parser.add_mutually_exclusive_group(required=True)
    which.add_argument("--register", nargs=2, metavar=("NAME", "TURN_DIR"),
                       help="register the target from a recorded turn first")
    which.add_argument("--model", metavar="ID", help="a target model registered before")
    parser.add_argument("--cycle", type=float, default=0.5, metavar="S",
                        help="[s] recorded time between frames (default 0.5, the paper's)")
    parser.add_argument("frames", nargs="*", help="left images, each with <stem>.depth.png")
    args = parser.parse_args()
    if args.cycle <= 0:
        pmf_robot.fail("--cycle must be > 0", code=2)
    turn = turn_frames(*args.register) if args.register else None
    requests = follow_frames([pathlib.Path(f) for f in args.frames], args.cycle)
    stub = pmf_robot.following_stub(pmf_robot.connect(args))
    # Registering sends a whole turn: give it more than one call's deadline.
    options = pmf_robot.call_options(args)
    try:
        model_id = args.model or register(stub, {**options, "timeout": 10 * args.timeout}, turn)
        if requests:
            follow(stub, {**options, "timeout": 10 * args.timeout}, model_id, requests,
                   args.cycle)
    except grpc.RpcError as error:
        pmf_robot.call_failed(error)
    return 0


if __name__ == "__main__":
    sys.exit(main())
