#!/usr/bin/python3
"""Fits the canonical face that social/head_pose.h solves the face mesh against.

Dev-time tool of pmf (Debian's /usr/bin/python3 with python3-numpy; nothing
here runs in the server). Its input is what
tests/pipeline/head_orientation_photos_test.cc writes when
PMF_HEAD_ORIENTATION_MESH_DUMP names a file: for every labelled person the
face mesh answered for, a line `face <photo> <half> <yes|no>` and the mesh's
468 points as the solver sees them (x, y along the line of sight, z, in
pixels: social::AlongLineOfSight of the second pass's mesh), one `x y z` a
line. Only the faces of half A labelled "yes" (pointing at the camera) are
used: half B stays held out.

The fit:
  1. Generalised Procrustes: each face scaled to unit size about its centroid
     and turned onto the running mean (Kabsch), ten rounds.
  2. The mean turned into the faces' own average orientation (the chordal
     mean of their rotations): "pointing at the camera" is then what those
     faces do on average.
  3. Made mirror-symmetric: each point paired with the point nearest to its
     mirror image (greedy, nearest pairs first; points on the midline pair
     with themselves), the mirrored mean turned onto the mean and the two
     averaged, and the symmetry plane turned onto x = 0. This sets yaw and
     roll of the canonical face to zero exactly; its pitch stays the faces'
     average.
  4. Scaled so the outer eye corners (33, 263) are 90 mm apart (Farkas' adult
     ex-ex norm), origin at the nose tip (1).

Writes modules/social/src/canonical_mesh_face.inc (--out): 468 `{x, y, z},`
rows [mm], after a `// clang-format off` (head_pose.cc turns it back on).

  PMF_HEAD_ORIENTATION_MESH_DUMP=/tmp/mesh.txt \\
      build/tests/pipeline_head_orientation_test
  scripts/fit_canonical_mesh_face.py /tmp/mesh.txt
"""

import argparse
import os
import sys

import numpy as np

POINTS = 468
NOSE_TIP, RIGHT_EYE_OUTER, LEFT_EYE_OUTER = 1, 33, 263
EYE_CORNERS_MM = 90.0  # Farkas: adult outer eye corners (ex-ex)


def read_faces(path):
    faces, current = [], None
    with open(path, encoding="utf-8") as dump:
        for line in dump:
            words = line.split()
            if not words:
                continue
            if words[0] == "face":
                current = {"photo": words[1], "half": words[2], "yes": words[3] == "yes",
                           "points": []}
                faces.append(current)
            else:
                current["points"].append([float(w) for w in words])
    for face in faces:
        if len(face["points"]) != POINTS:
            sys.exit(f"{face['photo']}: {len(face['points'])} points, not {POINTS}")
        face["points"] = np.array(face["points"])
    return faces


def unit(shape):
    centred = shape - shape.mean(axis=0)
    return centred / np.sqrt((centred ** 2).sum(axis=1).mean())


def rotation_onto(model, seen):
    """R with seen ~ s R model + t (Kabsch, no reflection)."""
    a = model - model.mean(axis=0)
    b = seen - seen.mean(axis=0)
    u, _, vt = np.linalg.svd(a.T @ b)
    d = np.diag([1.0, 1.0, np.sign(np.linalg.det(vt.T @ u.T))])
    return vt.T @ d @ u.T


def procrustes_mean(shapes, rounds=10):
    mean = unit(shapes[0])
    rotations = []
    for _ in range(rounds):
        aligned, rotations = [], []
        for shape in shapes:
            shape = unit(shape)
            rotation = rotation_onto(shape, mean)
            aligned.append(shape @ rotation.T)
            rotations.append(rotation)
        mean = unit(np.mean(aligned, axis=0))
    # Each face is rotations[i].T applied to the mean: their average turn.
    u, _, vt = np.linalg.svd(np.mean([r.T for r in rotations], axis=0))
    return mean @ (u @ vt).T


def mirror_pairs(shape):
    mirrored = shape * [-1.0, 1.0, 1.0]
    distance = ((mirrored[:, None, :] - shape[None, :, :]) ** 2).sum(axis=-1)
    pair = -np.ones(len(shape), dtype=int)
    for flat in np.argsort(distance, axis=None):
        a, b = np.unravel_index(flat, distance.shape)
        if pair[a] < 0 and pair[b] < 0:
            pair[a], pair[b] = b, a
            if (pair >= 0).all():
                break
    return pair


def symmetric(shape, pair, rounds=5):
    for _ in range(rounds):
        mirrored = (shape * [-1.0, 1.0, 1.0])[pair]
        rotation = rotation_onto(mirrored, shape)
        mirrored = (mirrored - mirrored.mean(axis=0)) @ rotation.T + shape.mean(axis=0)
        shape = (shape + mirrored) / 2.0
        # The direction pairs differ in is the symmetry plane's normal: turn it onto x.
        _, _, vt = np.linalg.svd(shape - shape[pair], full_matrices=False)
        normal = vt[0] if vt[0][0] >= 0 else -vt[0]
        axis = np.cross(normal, [1.0, 0.0, 0.0])
        sine, cosine = np.linalg.norm(axis), normal[0]
        if sine > 1e-12:
            k = axis / sine
            skew = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
            angle = np.arctan2(sine, cosine)
            turn = np.eye(3) + np.sin(angle) * skew + (1 - np.cos(angle)) * skew @ skew
            shape = shape @ turn.T
        shape = shape - shape.mean(axis=0)
    return shape


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("dump", help="the test's PMF_HEAD_ORIENTATION_MESH_DUMP file")
    here = os.path.dirname(os.path.abspath(__file__))
    parser.add_argument("--out", default=os.path.join(
        here, "..", "modules", "social", "src", "canonical_mesh_face.inc"))
    args = parser.parse_args()
    faces = [f for f in read_faces(args.dump) if f["half"] == "A" and f["yes"]]
    if len(faces) < 3:
        sys.exit(f"{args.dump}: {len(faces)} half-A faces pointing at the camera; need 3")
    mean = procrustes_mean([f["points"] for f in faces])
    canonical = symmetric(mean, mirror_pairs(mean))
    scale = EYE_CORNERS_MM / np.linalg.norm(canonical[LEFT_EYE_OUTER] - canonical[RIGHT_EYE_OUTER])
    canonical = (canonical - canonical[NOSE_TIP]) * scale
    photos = sorted({f["photo"] for f in faces})
    with open(args.out, "w", encoding="utf-8") as out:
        out.write("// clang-format off\n"
                  "// Written by scripts/fit_canonical_mesh_face.py: do not edit. The mean\n"
                  f"// face mesh of the {len(faces)} half-A faces of labels/head_orientation.txt\n"
                  "// pointing at the camera, mirror-symmetric, [mm] with the outer eye corners\n"
                  "// 90 mm apart, origin at the nose tip; MediaPipe's point numbering.\n"
                  "// Photos:\n")
        for photo in photos:
            out.write(f"//   {photo}\n")
        for x, y, z in np.round(canonical, 2) + 0.0:  # + 0.0: no "-0.00"
            out.write(f"{{{x:.2f}f, {y:.2f}f, {z:.2f}f}},\n")
    print(f"{args.out}: {len(faces)} faces of {len(photos)} photos")


if __name__ == "__main__":
    main()
