"""The cross-face matrices of one `byoc transfer --json` run as heatmaps, side by side:
each adapter trained on its character alone, and with the face library (when the run had
`--faces`), with and without the MediaPipe prior. Usage: plot_transfer.py RUN.json OUT.png
(RUN.json: the run's output; its last line is the JSON object)."""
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
faces = run.get("characters") or [f"face {i}" for i in range(len(run["matrix"]))]
faces = [f.replace("_arkit52", "") for f in faces]

fig, axes = plt.subplots(1, len(panels), figsize=(4.6 * len(panels), 4.4))
axes = axes if len(panels) > 1 else [axes]
for ax, (title, m) in zip(axes, panels):
    r = [[c["ratio"] for c in row] for row in m]
    ax.imshow(r, cmap="RdYlGn_r", vmin=0.4, vmax=1.4)
    for i, row in enumerate(r):
        for j, v in enumerate(row):
            ax.text(j, i, f"{v:.2f}", ha="center", va="center", fontsize=8, fontweight="bold" if i == j else "normal")
    off = [v for i, row in enumerate(r) for j, v in enumerate(row) if i != j]
    own = [r[i][i] for i in range(len(r))]
    ax.set_title(f"{title}\nother faces {sum(off) / len(off):.2f} (worst {max(off):.2f}), own {sum(own) / len(own):.2f}", fontsize=9)
    ax.set_xticks(range(len(faces)), faces, rotation=45, ha="right", fontsize=7)
    ax.set_yticks(range(len(faces)), faces, fontsize=7)
    ax.set_xlabel("tested on")
    ax.set_ylabel("trained on")
fig.suptitle("Cross-face: test MAE / better trivial predictor (below 1 beats doing nothing; diagonal: own face)", fontsize=10)
fig.tight_layout()
fig.savefig(sys.argv[2], dpi=110)
