"""Summary of the A/B scripts' runs (tools/mirror_ab.sh, tools/prior_loss_ab.sh).

usage: ab_summary.py W NAME...  where W/NAME is either a folder of seven-face runs
(d_<adapter>_<face>.json, p_<adapter>.json from `byoc eval --json`) or W/NAME.json, a
`byoc transfer --faces --json` summary. Ratios are to the better trivial predictor.
"""
import glob, json, os, statistics as st, sys


def take(rows):
    """Mean ratio and r of the adapters on the captured take, on each character and on its
    head, and how many beat FaceLandmarker on the head on both figures."""
    out, beat = {}, 0
    fl = {r["frames"]: r["metrics"] for r in rows if r["reader"] == "MediaPipe FaceLandmarker"}
    for row in rows:
        if row["reader"].endswith("adapter") and "2nd" not in row["frames"]:
            m = row["metrics"]
            where = "head" if "head" in row["frames"] else "character"
            out.setdefault(where, []).append((m["ratio"], m["mean_r"]))
            f = fl[row["frames"]]
            beat += where == "head" and m["ratio"] < f["ratio"] and m["mean_r"] > f["mean_r"]
    parts = [f"take on {k} {st.mean(a for a, _ in v):.3f} r {st.mean(b for _, b in v):.3f} (min r {min(b for _, b in v):.2f})" for k, v in sorted(out.items())]
    return "  ".join(parts) + f"  beat FaceLandmarker on the head {beat}"


def line(name, own, oth, kr, rows):
    return f"{name:22} own {st.mean(own):.3f} other {st.mean(oth):.3f} (worst {max(oth):.2f}) key r {st.mean(kr):.3f}  {take(rows)}"


w = sys.argv[1]
for name in sys.argv[2:]:
    if os.path.isdir(f"{w}/{name}"):
        faces = sorted(os.path.basename(p)[2:-5] for p in glob.glob(f"{w}/{name}/p_*.json"))
        cell = lambda a, d: json.load(open(f"{w}/{name}/d_{a}_{d}.json"))["mediapipe_prior"][0]["metrics"]
        pairs = [(a, d) for a in faces for d in faces if a != d]
        rows = [r for a in faces for r in json.load(open(f"{w}/{name}/p_{a}.json"))["mediapipe_prior"][0]["performance"]["rows"]]
        print(line(name, [cell(a, a)["ratio"] for a in faces], [cell(a, d)["ratio"] for a, d in pairs], [cell(a, d)["key_r"] for a, d in pairs], rows))
    else:
        lib = json.load(open(f"{w}/{name}.json"))["face_library"]
        m = lib["matrix"]
        pairs = [(i, j) for i in range(len(m)) for j in range(len(m)) if i != j]
        print(line(name, [m[i][i]["ratio"] for i in range(len(m))], [m[i][j]["ratio"] for i, j in pairs], [m[i][j]["key_r"] for i, j in pairs], lib["performance"]["rows"]))
