"""The cross-face matrices of one `byoc transfer --json` run as heatmaps, side by side:
each adapter trained on its character alone, and with the face library (when the run had
`--faces`), with and without the MediaPipe prior; and, when it had `--performance`, the
captured take played on every face and read by every adapter (its diagonal the take's own
rows), with FaceLandmarker on the same frames as the last row. Usage: plot_transfer.py
RUN.json OUT.png (RUN.json: the run's output; its last line is the JSON object)."""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

lines = [l for l in open(sys.argv[1]).read().splitlines() if l.startswith("{")]
run = json.loads(lines[-1])
panels = [("its character alone", run["matrix"])]
lib = run.get("face_library")
if lib:
    panels.append(("with the face library", lib["matrix"]))
    if lib.get("without_prior"):  # null for adapters trained through the prior
        panels.append(("with the face library, no MediaPipe prior", lib["without_prior"]))
names = run.get("characters") or [f"face {i}" for i in range(len(run["matrix"]))]
faces = [f.replace("_arkit52", "") for f in names]
take = run.get("take_matrix")
if take:
    # the diagonal: each adapter on the take played on its own character (the rows of the
    # same adapters: the library's when the run had one)
    perf = (lib or {}).get("performance") or run.get("performance") or {"rows": []}
    own = {r["frames"][3:]: r["metrics"] for r in perf["rows"] if r["reader"].split("+")[0].removesuffix(" adapter") == r["frames"][3:]}
    cells = [[c if c is not None else own.get(names[i]) for c in row] for i, row in enumerate(take["cells"])]
    panels.append(("the captured take played on each face", cells + [take["facelandmarker"]]))

fig, axes = plt.subplots(1, len(panels), figsize=(5.2 * len(panels), 4.6))
axes = axes if len(panels) > 1 else [axes]
nan = float("nan")
for ax, (title, m) in zip(axes, panels):
    r = [[c["ratio"] if c else nan for c in row] for row in m]
    ax.imshow(r, cmap="RdYlGn_r", vmin=0.4, vmax=1.4, aspect="auto")
    for i, row in enumerate(r):
        for j, v in enumerate(row):
            if v == v:
                ax.text(j, i, f"{v:.2f}", ha="center", va="center", fontsize=7, fontweight="bold" if i == j else "normal")
    n = len(faces)
    off = [v for i, row in enumerate(r[:n]) for j, v in enumerate(row) if i != j and v == v]
    own = [r[i][i] for i in range(n) if r[i][i] == r[i][i]]
    line = f"other faces {sum(off) / len(off):.2f} (worst {max(off):.2f})" + (f", own {sum(own) / len(own):.2f}" if own else "")
    if len(r) > n:  # the peer's row
        line += f"\nFaceLandmarker {sum(v for v in r[n] if v == v) / n:.2f}"
    ax.set_title(f"{title}\n{line}", fontsize=9)
    ax.set_xticks(range(n), faces, rotation=45, ha="right", fontsize=7)
    ax.set_yticks(range(len(r)), faces + ["FaceLandmarker"] * (len(r) - n), fontsize=7)
    ax.set_xlabel("tested on" if len(r) == n else "played on")
    ax.set_ylabel("trained on" if len(r) == n else "read by")
fig.suptitle("Cross-face: test MAE / better trivial predictor (below 1 beats doing nothing; diagonal: own face)", fontsize=10)
fig.tight_layout()
fig.savefig(sys.argv[2], dpi=110)
