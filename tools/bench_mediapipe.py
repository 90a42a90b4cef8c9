"""MediaPipe's own face mesh and FaceLandmarker, as the baselines for `byoc bench`.

Runs mediapipe 0.10.14's Python `face_mesh` over the same frames as our tracker:
  - the sequence in tracking mode (static_image_mode=False), timing each process() call;
  - each still photo in static mode, returning its 468 landmarks in image pixels;
and, with --task, MediaPipe's FaceLandmarker with blendshapes on (the peer of our
tracker with its blendshape stage): VIDEO mode over the same frames, timed per call,
and IMAGE mode on each still, returning its 52 blendshape scores (and the frames' too).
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
    ap.add_argument("--task", default=None, help="face_landmarker.task (FaceLandmarker with blendshapes)")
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
    if a.task:
        from mediapipe.tasks import python as mpt
        from mediapipe.tasks.python import vision

        def landmarker(mode):
            opts = vision.FaceLandmarkerOptions(base_options=mpt.BaseOptions(model_asset_path=a.task),
                                                running_mode=mode, output_face_blendshapes=True, num_faces=1)
            return vision.FaceLandmarker.create_from_options(opts)

        out["landmarker_ms"], out["landmarker_found"], out["landmarker_scores"] = [], 0, []
        with landmarker(vision.RunningMode.VIDEO) as lm:
            for i, path in enumerate(a.frames):
                img = mp.Image(image_format=mp.ImageFormat.SRGB,
                               data=np.ascontiguousarray(np.asarray(Image.open(path).convert("RGB"))))
                t = time.perf_counter()
                r = lm.detect_for_video(img, int(i * 1000 / 30))
                out["landmarker_ms"].append((time.perf_counter() - t) * 1000.0)
                out["landmarker_found"] += bool(r.face_blendshapes)
                out["landmarker_scores"].append([c.score for c in r.face_blendshapes[0]] if r.face_blendshapes else None)
        with landmarker(vision.RunningMode.IMAGE) as lm:
            for s, path in zip(out["stills"], a.stills):
                img = mp.Image(image_format=mp.ImageFormat.SRGB,
                               data=np.ascontiguousarray(np.asarray(Image.open(path).convert("RGB"))))
                r = lm.detect(img)
                s["blendshapes"] = [c.score for c in r.face_blendshapes[0]] if r.face_blendshapes else None
                w, h = img.width, img.height
                s["landmarker_landmarks"] = ([[p.x * w, p.y * h, p.z * w] for p in r.face_landmarks[0]]
                                             if r.face_landmarks else None)
    json.dump(out, sys.stdout)


if __name__ == "__main__":
    main()
