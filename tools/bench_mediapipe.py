"""MediaPipe's own face mesh, as the baseline for `byoc bench`.

Runs mediapipe 0.10.14's Python `face_mesh` over the same frames as our tracker:
  - the sequence in tracking mode (static_image_mode=False), timing each process() call;
  - each still photo in static mode, returning its 468 landmarks in image pixels.
Images are decoded before the clock starts, as on our side. Prints one JSON object.
"""

import argparse
import json
import os
import sys
import time

os.environ.setdefault("TF_CPP_MIN_LOG_LEVEL", "3")
os.environ.setdefault("GLOG_minloglevel", "3")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--frames", nargs="*", default=[])
    ap.add_argument("--stills", nargs="*", default=[])
    a = ap.parse_args()

    import numpy as np
    from PIL import Image
    import mediapipe as mp

    out = {"mediapipe": mp.__version__, "frames_ms": [], "frames_found": 0, "stills": []}
    fm = mp.solutions.face_mesh
    with fm.FaceMesh(static_image_mode=False, max_num_faces=1, refine_landmarks=False,
                     min_detection_confidence=0.5, min_tracking_confidence=0.5) as mesh:
        for path in a.frames:
            img = np.ascontiguousarray(np.asarray(Image.open(path).convert("RGB")))
            t = time.perf_counter()
            r = mesh.process(img)
            out["frames_ms"].append((time.perf_counter() - t) * 1000.0)
            out["frames_found"] += r.multi_face_landmarks is not None

    with fm.FaceMesh(static_image_mode=True, max_num_faces=1, refine_landmarks=False,
                     min_detection_confidence=0.5) as mesh:
        for path in a.stills:
            img = np.ascontiguousarray(np.asarray(Image.open(path).convert("RGB")))
            h, w = img.shape[:2]
            r = mesh.process(img)
            pts = None
            if r.multi_face_landmarks:
                pts = [[p.x * w, p.y * h, p.z * w] for p in r.multi_face_landmarks[0].landmark]
            out["stills"].append({"file": path, "landmarks": pts})
    json.dump(out, sys.stdout)


if __name__ == "__main__":
    main()
