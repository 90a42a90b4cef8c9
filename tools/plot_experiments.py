"""Plots for docs/experiments.md from the results JSON that `byoc experiments` writes."""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

results = json.load(open(sys.argv[1]))
out = sys.argv[2]

t2 = results["table2"]
fig, ax = plt.subplots(figsize=(6, 3.2))
labels = [f"{r['blendshapes']}" for r in t2]
ax.bar(labels, [r["test_mae"] for r in t2], label="adapter", color="#3b7dd8")
ax.bar(labels, [r["zero_mae"] for r in t2], fill=False, edgecolor="#2a9d55", linewidth=2, label="always 0")
ax.bar(labels, [r["baseline_mae"] for r in t2], fill=False, edgecolor="#444", linestyle="--", label="constant mean")
ax.plot(labels, [r["paper_mae"] for r in t2], "o--", color="#c0392b", label="paper (its own data)")
ax.set_xlabel("blendshapes in the topology")
ax.set_ylabel("test MAE")
ax.legend(frameon=False)
ax.set_title("Test MAE per topology")
fig.tight_layout()
fig.savefig(os.path.join(out, "topologies.png"), dpi=120)

names = results["names_52"]
per = results["default_52_per_blendshape"]
order = sorted(range(len(per)), key=lambda i: per[i])
fig, ax = plt.subplots(figsize=(7, 9))
ax.barh([names[i] for i in order], [per[i] for i in order], color="#3b7dd8")
ax.set_xlabel("test MAE")
ax.set_title("ARKit-52: test MAE per blendshape")
ax.tick_params(axis="y", labelsize=7)
fig.tight_layout()
fig.savefig(os.path.join(out, "per_blendshape_52.png"), dpi=110)

# cross-face transfer: ratio to the better trivial predictor, trained on (rows) x tested on
tr = results.get("transfer", [])
if tr:
    fig, axes = plt.subplots(1, len(tr), figsize=(4.2 * len(tr), 3.8))
    for ax, m in zip(axes if len(tr) > 1 else [axes], tr):
        r = m["ratio"]
        faces = [f.replace("_arkit52", "") for f in m["faces"]]
        im = ax.imshow(r, cmap="RdYlGn_r", vmin=0.5, vmax=1.8)
        for i in range(len(r)):
            for j in range(len(r[i])):
                ax.text(j, i, f"{r[i][j]:.2f}", ha="center", va="center", fontsize=11)
        ax.set_xticks(range(len(faces)), faces)
        ax.set_yticks(range(len(faces)), faces)
        ax.set_xlabel("tested on")
        ax.set_ylabel("trained on")
        ax.set_title(m["inputs"].split(" (")[0], fontsize=10)
    fig.suptitle("Cross-face: test MAE / better trivial predictor (below 1 beats doing nothing)", fontsize=11)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "transfer.png"), dpi=110)
