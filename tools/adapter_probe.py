"""Fast what-if runs of the adapter's training on kept datasets, in seconds instead of a
`make transfer` run: how far the adapter's own-face and cross-face figures move with the
number of renders, the training length, the depth of the network or the PCA size.

It re-implements the adapter as `byoc train` builds it (landmark offsets through PCA with
one shared scale, the head pose / 20 degrees as three more inputs, Linear -> LeakyReLU ->
Linear, the clamp to [0, 1] passed straight through, L1 loss, Adam with decoupled weight
decay, cosine decay to 5%, the best validation epoch kept), without the mirror images;
`--prior W` mixes MediaPipe's scores in when scoring as the adapter does (`(1 - W) *
network + W * score` on the channels of the scores' names; default 0). Use it to decide what is
worth a run of the real trainer, never as a result in itself: `byoc transfer` and `byoc
eval` measure the product.

  python tools/adapter_probe.py base   [--data out/transfer]
  python tools/adapter_probe.py curve  [--data out/transfer]
  python tools/adapter_probe.py epochs [--data out/transfer]
  python tools/adapter_probe.py depth  [--data out/transfer]
  python tools/adapter_probe.py pca    [--data out/transfer]
  python tools/adapter_probe.py loss   [--data out/transfer]
  python tools/adapter_probe.py forward [--data out/transfer]
  python tools/adapter_probe.py regions [--data out/transfer]
  python tools/adapter_probe.py mix    [--data out/transfer]
  python tools/adapter_probe.py align  [--data out/transfer]
  python tools/adapter_probe.py turns  [--data out/transfer]
  python tools/adapter_probe.py library [--data out/transfer]
  python tools/adapter_probe.py autoturns [--data out/transfer] [--raw out/transfer_raw]
  python tools/adapter_probe.py canonical [--data out/transfer] [--models .cache/byoc/models]

Needs the datasets `make transfer` keeps (out/transfer/<face>_arkit52_10000_*). Every figure
is the MAE over the better trivial predictor of that test set (predicting 0 on these) and
the mean per-channel Pearson r; "other faces" are obama, obama2 and biden (the first 3,000
renders of each, faces neither arm trains on). Where `make transfer` also kept the captured
take as the base model read it (out/transfer/playbacks, `byoc transfer --save-playbacks`),
every line ends with the adapter on the take played on the astronaut, on the take's own
head and on the other faces, scored as `byoc transfer` scores it.
"""

import argparse
import json
import os
import sys

import numpy as np

import jax
import jax.numpy as jnp

POSE_DEGREES = 20.0
# MediaPipe's blendshape names after `_neutral`, in the order of the features' score block
MEDIAPIPE_NAMES = """browDownLeft browDownRight browInnerUp browOuterUpLeft browOuterUpRight cheekPuff cheekSquintLeft
cheekSquintRight eyeBlinkLeft eyeBlinkRight eyeLookDownLeft eyeLookDownRight eyeLookInLeft eyeLookInRight eyeLookOutLeft
eyeLookOutRight eyeLookUpLeft eyeLookUpRight eyeSquintLeft eyeSquintRight eyeWideLeft eyeWideRight jawForward jawLeft
jawOpen jawRight mouthClose mouthDimpleLeft mouthDimpleRight mouthFrownLeft mouthFrownRight mouthFunnel mouthLeft
mouthLowerDownLeft mouthLowerDownRight mouthPressLeft mouthPressRight mouthPucker mouthRight mouthRollLower mouthRollUpper
mouthShrugLower mouthShrugUpper mouthSmileLeft mouthSmileRight mouthStretchLeft mouthStretchRight mouthUpperUpLeft
mouthUpperUpRight noseSneerLeft noseSneerRight""".split()
PRIOR = 0.0
OTHER_FACES = ["obama", "obama2", "biden"]
LIBRARY = ["group_man", "group_woman_left", "group_woman_right"]


def score_block(x, topology, shape_len):
    """MediaPipe's score of each output's name, relative to the rest pose (the prior's
    input), NaN where no score has that name."""
    names = ["_neutral"] + MEDIAPIPE_NAMES
    scores = np.full((len(x), len(topology)), np.nan, np.float32)
    for j, t in enumerate(topology):
        if t in names:
            scores[:, j] = np.clip(x[:, shape_len + names.index(t)], 0, 1)
    return scores


def load(data, face):
    """One kept dataset: features, labels, poses and its train/val/test rows with a face."""
    dirs = sorted(d for d in os.listdir(data) if d.startswith(face + "_arkit52_"))
    if not dirs:
        sys.exit(f"no dataset of {face} in {data}: run `make transfer` first")
    p = os.path.join(data, dirs[0])
    m = json.load(open(os.path.join(p, "manifest.json")))
    n = m["spec"]["n"]
    x = np.fromfile(os.path.join(p, "features.f32"), np.float32).reshape(n, -1)
    y = np.fromfile(os.path.join(p, "coefficients.f32"), np.float32).reshape(n, -1)
    pose = np.fromfile(os.path.join(p, "pose.f32"), np.float32).reshape(n, 3)
    found = np.fromfile(os.path.join(p, "found.u8"), np.uint8).astype(bool)
    a, b, c = m["spec"]["split"]
    split = {"train": np.arange(0, a), "val": np.arange(a, a + b), "test": np.arange(a + b, a + b + c)}
    split = {k: v[found[v]] for k, v in split.items()}
    shape_len = 468 * 3
    inputs = np.concatenate([x[:, :shape_len], pose / POSE_DEGREES], 1)
    scores = score_block(x, m["topology"], shape_len)
    return {"x": inputs, "y": y, "split": split, "shape_len": shape_len, "topology": m["topology"], "scores": scores}


def load_take(data, face, topology):
    """The captured take as the base model read it on one face (`byoc transfer
    --save-playbacks`), its weights under `topology`'s names; None if it was not saved."""
    p = os.path.join(data, "playbacks", face)
    if not os.path.exists(os.path.join(p, "playback.json")):
        return None
    m = json.load(open(os.path.join(p, "playback.json")))
    n, flen = m["frames"], m["feature_len"]
    x = np.fromfile(os.path.join(p, "features.f32"), np.float32).reshape(n, flen)
    pose = np.fromfile(os.path.join(p, "pose.f32"), np.float32).reshape(n, 3)
    found = np.fromfile(os.path.join(p, "found.u8"), np.uint8).astype(bool)
    w = np.fromfile(os.path.join(p, "weights.f32"), np.float32).reshape(n, len(m["channels"]))
    cols = [(j, m["channels"].index(t)) for j, t in enumerate(topology) if t in m["recorded"]]
    shape_len = 468 * 3
    scores = score_block(x, topology, shape_len)
    return {"x": np.concatenate([x[:, :shape_len], pose / POSE_DEGREES], 1), "y": w[:, [c for _, c in cols]], "cols": [j for j, _ in cols], "found": found, "scores": scores, "calibrated": m.get("head_turn_calibrated", False)}


def take_figures(layers, pca, t):
    """An adapter on a take as `byoc transfer` scores it: frames without a face predict 0,
    the better trivial predictor is 0 or the take's own mean."""
    p = np.zeros((len(t["y"]), len(t["cols"])), np.float32)
    f = t["found"]
    p[f] = predict(layers, pca(t["x"][f]), t["scores"][f])[:, t["cols"]]
    return ratio_and_r(p, t["y"])


def ratio_and_r(p, y):
    """The MAE over the better trivial predictor (0 or the labels' mean) and the mean
    per-channel Pearson r of predictions `p` against labels `y`."""
    trivial = min(np.abs(y).mean(), np.abs(y - y.mean(0)).mean())
    rs = [np.corrcoef(p[:, j], y[:, j])[0, 1] for j in range(y.shape[1]) if p[:, j].std() > 1e-6 and y[:, j].std() > 1e-6]
    return np.abs(p - y).mean() / trivial, float(np.mean(rs))


class Pca:
    """PCA of the offsets with one shared scale (the first component's spread)."""

    def __init__(self, x, k, shape_len):
        self.s = shape_len
        self.mean = x[:, :shape_len].mean(0)
        xc = x[:, :shape_len] - self.mean
        sub = xc[np.random.RandomState(0).permutation(len(xc))[:6000]]
        _, _, vt = np.linalg.svd(sub, full_matrices=False)
        v = vt[:k].T
        self.proj = (v / (xc @ v)[:, 0].std()).astype(np.float32)

    def __call__(self, x):
        return np.concatenate([(x[:, : self.s] - self.mean) @ self.proj, x[:, self.s :]], 1).astype(np.float32)


def init(key, sizes):
    layers = []
    for i, (a, b) in enumerate(zip(sizes[:-1], sizes[1:])):
        key, k = jax.random.split(key)
        last = i == len(sizes) - 2
        w = jax.random.normal(k, (a, b)) * np.sqrt((1.0 if last else 2.0) / a)
        layers.append((w, jnp.full(b, 0.1 if last else 0.0)))
    return layers


def raw_output(layers, x):
    for w, b in layers[:-1]:
        x = jax.nn.leaky_relu(x @ w + b, 0.01)
    w, b = layers[-1]
    return x @ w + b


def surrogate_loss(layers, x, y):
    # L1 on the clamped output with the clamp passed straight through, as the trainer does
    out = raw_output(layers, x)
    return (jax.lax.stop_gradient(jnp.sign(jnp.clip(out, 0, 1) - y)) * out).mean()


def adam(params, m, v, g, t, rate, wd=0.0):
    """One Adam step (0.9, 0.999) with decoupled weight decay, on any tree of arrays."""
    m = jax.tree_util.tree_map(lambda a, b: 0.9 * a + 0.1 * b, m, g)
    v = jax.tree_util.tree_map(lambda a, b: 0.999 * a + 0.001 * b * b, v, g)
    c1, c2 = 1 - 0.9**t, 1 - 0.999**t
    step = lambda p, a, b: p - rate * ((a / c1) / (jnp.sqrt(b / c2) + 1e-8) + wd * p)
    return jax.tree_util.tree_map(step, params, m, v), m, v


def quantile_loss(q):
    """Pinball loss at quantile q (0.5: L1), the clamp passed straight through: q > 0.5 biases
    every output upwards."""

    def loss(layers, x, y):
        out = raw_output(layers, x)
        g = jnp.where(jnp.clip(out, 0, 1) > y, 1 - q, -q)
        return (jax.lax.stop_gradient(g) * out).mean()

    return loss


def mse_through_clamp(layers, x, y):
    out = raw_output(layers, x)
    return (jax.lax.stop_gradient(2 * (jnp.clip(out, 0, 1) - y)) * out).mean()


def train(x, y, xv, yv, hidden=(256,), epochs=120, lr=2e-3, wd=1e-4, batch=128, seed=1, on_epoch=None, loss=surrogate_loss):
    layers = init(jax.random.PRNGKey(seed), [x.shape[1], *hidden, y.shape[1]])
    zeros = lambda: jax.tree_util.tree_map(jnp.zeros_like, layers)
    m, v = zeros(), zeros()

    @jax.jit
    def step(layers, m, v, xb, yb, t, rate):
        return adam(layers, m, v, jax.grad(loss)(layers, xb, yb), t, rate, wd)

    val = jax.jit(lambda l, a, b: jnp.abs(jnp.clip(raw_output(l, a), 0, 1) - b).mean())
    rng = np.random.RandomState(seed)
    t, best = 0, (np.inf, layers)
    for e in range(epochs):
        rate = lr * (0.05 + 0.95 * 0.5 * (1 + np.cos(np.pi * e / epochs)))
        order = rng.permutation(len(x))
        for i in range(0, len(order) - batch + 1, batch):
            t += 1
            rows = order[i : i + batch]
            layers, m, v = step(layers, m, v, x[rows], y[rows], t, rate)
        score = float(val(layers, xv, yv))
        if on_epoch:
            on_epoch(e, layers)
        if score < best[0]:
            best = (score, layers)
    return best[1]


# how the adapter's output a and MediaPipe's score s are combined (`regions`, `mix`); None:
# the product's (1 - PRIOR) a + PRIOR s
MIX = None


def region(name):
    return "brows" if name.startswith("brow") else "gaze" if name.startswith("eyeLook") else "lids" if name.startswith("eye") else "mouth"


def predict(layers, x, scores=None):
    p = np.clip(np.asarray(raw_output(layers, x)), 0, 1)
    if scores is not None:
        s = np.nan_to_num(scores)
        mix = (1 - PRIOR) * p + PRIOR * s if MIX is None else MIX(p, s)
        p = np.where(np.isnan(scores), p, mix)
    return p


def figures(layers, x, y, scores=None):
    return ratio_and_r(predict(layers, x, scores), y)


def fit_forward(inputs, targets, epochs=60, seed=0):
    """The forward map, a face's blendshape weights and head pose -> its PCA coordinates:
    an MLP (two hidden layers of 512) on MSE. Returns its layers."""
    layers = init(jax.random.PRNGKey(seed), [inputs.shape[1], 512, 512, targets.shape[1]])
    zeros = lambda: jax.tree_util.tree_map(jnp.zeros_like, layers)
    m, v = zeros(), zeros()

    @jax.jit
    def step(layers, m, v, xb, yb, t, rate):
        return adam(layers, m, v, jax.grad(lambda l: ((raw_output(l, xb) - yb) ** 2).mean())(layers), t, rate)

    rng = np.random.RandomState(seed)
    t = 0
    for e in range(epochs):
        rate = 1e-3 * (0.05 + 0.95 * 0.5 * (1 + np.cos(np.pi * e / epochs)))
        order = rng.permutation(len(inputs))
        for i in range(0, len(order) - 127, 128):
            t += 1
            rows = order[i : i + 128]
            layers, m, v = step(layers, m, v, inputs[rows], targets[rows], t, rate)
    return layers


def invert(models, weights, z, pose, l1=0.0, iters=300):
    """Analysis by synthesis: per frame the weights in [0, 1] whose rendering through the
    forward maps (mixed by `weights`) comes nearest `z`, plus l1 times their sum (projected
    Adam from 0.05 everywhere)."""

    def loss(c):
        pred = sum(w * raw_output(m, jnp.concatenate([c, pose], 1)) for w, m in zip(weights, models))
        return ((pred - z) ** 2).sum(1).mean() + l1 * jnp.abs(c).sum(1).mean()

    grad = jax.jit(jax.grad(loss))
    c = jnp.full((len(z), 52), 0.05)
    m, v = jnp.zeros_like(c), jnp.zeros_like(c)
    for t in range(1, iters + 1):
        c, m, v = adam(c, m, v, grad(c), t, 0.05)
        c = jnp.clip(c, 0, 1)
    return np.asarray(c)


class Setup:
    """The astronaut's renders (and with `library`, the library faces'), the other faces to test on."""

    def __init__(self, data, library, k=160, rows=None, library_rows=None):
        faces = ["astronaut"] + (LIBRARY if library else [])
        self.sets = {f: load(data, f) for f in faces + OTHER_FACES}
        own = self.sets["astronaut"]
        take = lambda f: self.sets[f]["split"]["train"][:rows] if f == "astronaut" else self.sets[f]["split"]["train"][:library_rows]
        x = np.concatenate([self.sets[f]["x"][take(f)] for f in faces])
        self.pca = Pca(x, k, own["shape_len"])
        self.x = self.pca(x)
        self.y = np.concatenate([self.sets[f]["y"][take(f)] for f in faces])
        self.xv, self.yv, _ = self.read("astronaut", "val")
        self.tests = {"own": self.read("astronaut", "test")}
        for f in OTHER_FACES:
            self.tests[f] = self.read(f, "train", 3000)
        # the captured take played on the astronaut, on its own head and on the other faces
        top = own["topology"]
        self.takes = {k: load_take(data, f, top) for k, f in [("own", "astronaut_arkit52"), ("head", "facecap_head")] + [(f, f + "_arkit52") for f in OTHER_FACES]}
        self.takes = {k: v for k, v in self.takes.items() if v is not None}

    def read(self, face, split, cap=None):
        d = self.sets[face]
        rows = d["split"][split][:cap]
        return self.pca(d["x"][rows]), d["y"][rows], d["scores"][rows]

    def gaze(self, layers):
        """The gaze channels' MAE over predicting 0 on them, on the other faces together."""
        err = zero = 0.0
        for f in OTHER_FACES:
            x, y, scores = self.tests[f]
            cols = [j for j, n in enumerate(self.sets[f]["topology"]) if n.startswith("eyeLook")]
            p = predict(layers, x, scores)
            err += np.abs(p - y)[:, cols].sum()
            zero += np.abs(y)[:, cols].sum()
        return err / zero

    def line(self, layers):
        out = {name: figures(layers, *xys) for name, xys in self.tests.items()}
        other = [out[f] for f in OTHER_FACES]
        text = f"own {out['own'][0]:.2f} r {out['own'][1]:.2f} | other faces {np.mean([o[0] for o in other]):.2f} (" + ", ".join(f"{o[0]:.2f}" for o in other) + f") r {np.mean([o[1] for o in other]):.2f}"
        if self.takes:
            t = {k: take_figures(layers, self.pca, v) for k, v in self.takes.items()}
            parts = [f"{k} {t[k][0]:.2f} r {t[k][1]:.2f}" for k in ("own", "head") if k in t]
            others = [t[f] for f in OTHER_FACES if f in t]
            if others:
                parts.append(f"other faces {np.mean([o[0] for o in others]):.2f} r {np.mean([o[1] for o in others]):.2f}")
            text += " || take: " + ", ".join(parts)
        return text


def forward_experiment(data):
    """Forward maps (weights and pose -> landmarks) of the astronaut and the library faces:
    how well they explain a face's renders, whether renders made up through them (new
    weights, pose and landmark residual drawn apart) teach the adapter more, and whether
    inverting them (analysis by synthesis, a 3DMM fit's way) reads a face at all."""
    s = Setup(data, library=True)
    k = s.pca.proj.shape[1]
    faces = ["astronaut"] + LIBRARY
    maps = {}
    for f in faces:
        d = s.sets[f]
        rows = d["split"]["train"]
        z, y = s.pca(d["x"][rows]), d["y"][rows]
        inputs = np.concatenate([y, z[:, k:]], 1).astype(np.float32)
        layers = fit_forward(inputs, z[:, :k])
        made = np.asarray(raw_output(layers, inputs))
        maps[f] = {"layers": layers, "residual": z[:, :k] - made, "y": y, "pose": z[:, k:]}
        if f == "astronaut":
            x, yt, _ = s.tests["own"]
            pred = np.asarray(raw_output(layers, np.concatenate([yt, x[:, k:]], 1)))
            lin, *_ = np.linalg.lstsq(np.concatenate([y, z[:, k:], np.ones((len(y), 1))], 1), z[:, :k], rcond=None)
            r2 = lambda p: 1 - ((p - x[:, :k]) ** 2).sum() / ((x[:, :k] - x[:, :k].mean(0)) ** 2).sum()
            print(f"the astronaut's landmarks (PCA) from its weights and pose, on its test renders: R^2 {r2(pred):.3f} (a linear map: {r2(np.concatenate([yt, x[:, k:], np.ones((len(yt), 1))], 1) @ lin):.3f})", flush=True)
    rng = np.random.RandomState(3)

    def made_up(n, blend):
        xs, ys = [], []
        for _ in range(n // 2000):
            face = maps[faces[rng.randint(len(faces))]]
            c = face["y"][rng.randint(0, len(face["y"]), 2000)]
            pose = face["pose"][rng.randint(0, len(face["y"]), 2000)]
            inputs = np.concatenate([c, pose], 1).astype(np.float32)
            mix = rng.dirichlet(np.ones(len(faces))) if blend else [1.0 if g is face else 0.0 for g in maps.values()]
            z = sum(w * np.asarray(raw_output(g["layers"], inputs)) for w, g in zip(mix, maps.values()) if w > 0)
            xs.append(np.concatenate([z + face["residual"][rng.randint(0, len(c), 2000)], pose], 1))
            ys.append(c)
        return np.concatenate(xs).astype(np.float32), np.concatenate(ys).astype(np.float32)

    print(f"{'with the library':40}: {s.line(train(s.x, s.y, s.xv, s.yv, epochs=40))}", flush=True)
    for blend in [False, True]:
        xs, ys = made_up(32000, blend)
        name = "+ 32,000 made up, " + ("faces blended" if blend else "each one face")
        print(f"{name:40}: {s.line(train(np.concatenate([s.x, xs]), np.concatenate([s.y, ys]), s.xv, s.yv, epochs=20))}", flush=True)
    x, y, _ = s.tests["own"]
    for l1 in [0.0, 0.02]:
        c = invert([maps["astronaut"]["layers"]], [1.0], x[:, :k], x[:, k:], l1=l1)
        print(f"inverting the astronaut's own map on its test renders, l1 {l1}: {np.abs(c - y).mean() / np.abs(y).mean():.2f} of predicting 0", flush=True)
    x, y, _ = s.tests["obama"]
    c = invert([maps[f]["layers"] for f in faces], [1 / len(faces)] * len(faces), x[:1000, :k], x[:1000, k:], l1=0.02)
    print(f"inverting the four faces' mean map on obama's renders, l1 0.02: {np.abs(c - y[:1000]).mean() / np.abs(y[:1000]).mean():.2f} of predicting 0", flush=True)


class Aligned:
    """The PCA, then each test set's components scaled to the training set's spread over that
    set's own frames (clamped to x0.5-2): unsupervised adaptation to a new face, as a
    performer's session would allow. `per` is "component" (every component its own gain)
    or "global" (one gain)."""

    def __init__(self, pca, train_rms, per):
        self.pca, self.train_rms, self.per, self.proj = pca, train_rms, per, pca.proj

    def scaled(self, z):
        k = len(self.train_rms)
        rms = np.sqrt((z[:, :k] ** 2).mean(0))
        ratio = self.train_rms / np.maximum(rms, 1e-6) if self.per == "component" else np.sqrt((self.train_rms**2).sum() / (rms**2).sum())
        out = z.copy()
        out[:, :k] *= np.clip(ratio, 0.5, 2.0)
        return out

    def __call__(self, x):
        return self.scaled(self.pca(x))


def align_experiment(data):
    s = Setup(data, library=True)
    k = s.pca.proj.shape[1]
    layers = train(s.x, s.y, s.xv, s.yv, epochs=40)
    projected = dict(s.tests)
    print(f"{'as trained':22}: {s.line(layers)}", flush=True)
    for per in ["global", "component"]:
        aligned = Aligned(s.pca, np.sqrt((s.x[:, :k] ** 2).mean(0)), per)
        s.tests = {name: (aligned.scaled(x), y, sc) for name, (x, y, sc) in projected.items()}
        pca, s.pca = s.pca, aligned
        print(f"{'aligned, ' + per:22}: {s.line(layers)}", flush=True)
        s.pca = pca
    s.tests = projected


def rest_turns(d):
    """What a turn alone shows of one face: its rest samples (every label 0, at their random
    poses) fitted per offset with an intercept and a slope per angle (least squares)."""
    rows = np.concatenate(list(d["split"].values()))
    rest = rows[d["y"][rows].max(1) < 1e-6]
    w, *_ = np.linalg.lstsq(turn_design(d["x"][rest], d["shape_len"]), d["x"][rest, : d["shape_len"]], rcond=None)
    return w


def turn_design(x, shape_len):
    return np.concatenate([x[:, shape_len : shape_len + 3], np.ones((len(x), 1), np.float32)], 1)


def turns_experiment(data):
    """Each face's head turns at rest taken out of its renders (`face::pose_calibration` in
    the product, fitted here on the datasets' own rest samples): of every face (a performer
    who gave head turns; the takes played on the sample faces with that face's fit unless
    `byoc transfer` took their own out already, the take's head, which has no renders, as
    it is), or of the training faces only (a
    performer who gave none). On datasets made before the product took them out (reader
    version 3) this is the what-if; on this build's, which have them out already, it says
    how much is left."""
    global load, load_take
    plain_load, plain_take = load, load_take
    fits = {}

    def fit(face):
        if face not in fits:
            fits[face] = rest_turns(plain_load(data, face))
        return fits[face]

    for face in ["astronaut"] + LIBRARY + OTHER_FACES:
        d = plain_load(data, face)
        rows = np.concatenate(list(d["split"].values()))
        rest, busy = rows[d["y"][rows].max(1) < 1e-6], rows[d["y"][rows].max(1) > 0.3]
        size = lambda r: np.sqrt((d["x"][r, : d["shape_len"]] ** 2).sum(1))
        turn = np.abs(d["x"][rest, d["shape_len"] : d["shape_len"] + 3] * POSE_DEGREES).sum(1)
        print(f"{face:18}: {len(rest)} rest samples, their offsets' size {np.sqrt((size(rest) ** 2).mean()):.2f} (of their mean {np.linalg.norm(d['x'][rest, : d['shape_len']].mean(0)):.2f}), correlation with the turn {np.corrcoef(size(rest), turn)[0, 1]:.2f}; samples with an expression {np.sqrt((size(busy) ** 2).mean()):.2f}", flush=True)
    for arm in ["as read", "every face's turns out", "the training faces' only"]:
        def turned_load(d_, face):
            d = plain_load(d_, face)
            if arm != "as read" and (arm == "every face's turns out" or face in ["astronaut"] + LIBRARY):
                d["x"] = d["x"].copy()
                d["x"][:, : d["shape_len"]] -= turn_design(d["x"], d["shape_len"]) @ fit(face)
            return d

        def turned_take(d_, face, topology):
            t = plain_take(d_, face, topology)
            name = face.replace("_arkit52", "")
            if t is not None and arm == "every face's turns out" and name in ["astronaut"] + LIBRARY + OTHER_FACES and not t["calibrated"]:
                t["x"] = t["x"].copy()
                t["x"][:, : 468 * 3] -= turn_design(t["x"], 468 * 3) @ fit(name)
            return t

        load, load_take = turned_load, turned_take
        try:
            s = Setup(data, library=True)
        finally:
            load, load_take = plain_load, plain_take
        layers = train(s.x, s.y, s.xv, s.yv, epochs=40)
        print(f"{arm:26}: {s.line(layers)}", flush=True)
        # false activation (the mean output where the label is 0) on the faces' rest samples
        # and on those with an expression
        top = s.sets["astronaut"]["topology"]
        for f in ["own"] + OTHER_FACES:
            x, y, sc = s.tests[f]
            pr = predict(layers, x, sc)
            rest = y.max(1) < 1e-6
            worst = np.argmax(pr[rest].mean(0))
            print(f"    {f:8} false activation at rest {pr[rest][y[rest] == 0].mean():.3f} ({rest.sum()} samples; most {top[worst]} {pr[rest][:, worst].mean():.2f}), with an expression {pr[~rest][y[~rest] == 0].mean():.3f}", flush=True)


# the blendshape model's landmarks (crates/byoc-core/src/face/blendshapes.rs: SUBSET) and
# the eye contours whose centre stands in for each iris, which the features do not hold
BLENDSHAPE_SUBSET = [0, 1, 4, 5, 6, 7, 8, 10, 13, 14, 17, 21, 33, 37, 39, 40, 46, 52, 53, 54, 55, 58, 61, 63, 65, 66, 67, 70,
    78, 80, 81, 82, 84, 87, 88, 91, 93, 95, 103, 105, 107, 109, 127, 132, 133, 136, 144, 145, 146, 148, 149, 150, 152, 153, 154,
    155, 157, 158, 159, 160, 161, 162, 163, 168, 172, 173, 176, 178, 181, 185, 191, 195, 197, 234, 246, 249, 251, 263, 267, 269,
    270, 276, 282, 283, 284, 285, 288, 291, 293, 295, 296, 297, 300, 308, 310, 311, 312, 314, 317, 318, 321, 323, 324, 332, 334,
    336, 338, 356, 361, 362, 365, 373, 374, 375, 377, 378, 379, 380, 381, 382, 384, 385, 386, 387, 388, 389, 390, 397, 398, 400,
    402, 405, 409, 415, 454, 466, 468, 469, 470, 471, 472, 473, 474, 475, 476, 477]
EYE_CONTOURS = ([33, 7, 163, 144, 145, 153, 154, 155, 133, 173, 157, 158, 159, 160, 161, 246],
                [263, 249, 390, 373, 374, 380, 381, 382, 362, 398, 384, 385, 386, 387, 388, 466])


def canonical_experiment(data, models):
    """MediaPipe's scores of the generic reference face moved by a face's offsets (minus the
    reference's own) in place of the face's own scores, as the prior and alone: would scores
    read on one shared identity transfer better? The iris is each eye contour's centre, so
    these scores cannot see gaze."""
    import onnxruntime as ort
    session = ort.InferenceSession(os.path.join(models, "face_blendshapes.onnx"))
    here = os.path.dirname(os.path.abspath(__file__))
    ref = np.array(json.load(open(os.path.join(here, "..", "crates/byoc-core/assets/reference_face.json")))["points"], np.float32)

    def scores_of(shape):
        iris = []
        for eye in EYE_CONTOURS:
            c = shape[eye].mean(0)
            iris += [c] + [c + d for d in ([0.09, 0, 0], [0, 0.09, 0], [-0.09, 0, 0], [0, -0.09, 0])]
        pts = np.concatenate([shape, np.array(iris, np.float32)])
        # head frame (y up, one inter-ocular distance) to pixels (y down); the model normalises
        xy = np.stack([pts[:, 0] * 100 + 128, -pts[:, 1] * 100 + 128], 1)[BLENDSHAPE_SUBSET].astype(np.float32)
        return session.run(None, {session.get_inputs()[0].name: xy[None]})[0]

    rest = scores_of(ref)
    names = ["_neutral"] + MEDIAPIPE_NAMES
    print("the reference face's own strongest scores: " + ", ".join(f"{names[i]} {rest[i]:.2f}" for i in np.argsort(-rest)[:4]))

    def canonical(rows, topology):
        s = np.array([scores_of(ref + r[:468 * 3].reshape(468, 3)) - rest for r in rows], np.float32)
        out = np.full((len(rows), len(topology)), np.nan, np.float32)
        for j, t in enumerate(topology):
            if t in names:
                out[:, j] = np.clip(s[:, names.index(t)], 0, 1)
        return out

    s = Setup(data, library=True)
    top = s.sets["astronaut"]["topology"]
    tests = {"own": ("astronaut", "test", None)} | {f: (f, "train", 1500) for f in OTHER_FACES}
    tests = {k: (s.sets[f]["x"][s.sets[f]["split"][sp][:cap]], s.sets[f]["y"][s.sets[f]["split"][sp][:cap]], s.sets[f]["scores"][s.sets[f]["split"][sp][:cap]]) for k, (f, sp, cap) in tests.items()}
    moved = {k: canonical(x, top) for k, (x, _, _) in tests.items()}
    alone = lambda sc, y: ratio_and_r(np.nan_to_num(sc), y)
    print("rendered faces, MediaPipe alone: its own scores against the reference face moved")
    for k, (x, y, sc) in tests.items():
        a, b = alone(sc, y), alone(moved[k], y)
        print(f"  {k:8}: {a[0]:.2f} r {a[1]:.2f} | {b[0]:.2f} r {b[1]:.2f}", flush=True)
    global PRIOR
    layers = train(s.x, s.y, s.xv, s.yv, epochs=40)
    print("one adapter (with the library), the prior from its own scores / from the reference face moved")
    for w in (0.25, 0.5):
        PRIOR = w
        cells = []
        for k, (x, y, sc) in tests.items():
            a, b = figures(layers, s.pca(x), y, sc), figures(layers, s.pca(x), y, moved[k])
            cells.append(f"{k} {a[0]:.2f}/{b[0]:.2f} r {a[1]:.2f}/{b[1]:.2f}")
        print(f"  prior {w}: " + " | ".join(cells), flush=True)
    for name, t in s.takes.items():
        f = t["found"]
        m = np.full_like(t["scores"], np.nan)
        m[f] = canonical(t["x"][f], top)
        cells = []
        for label, sc in (("own scores", t["scores"]), ("reference moved", m)):
            p = np.zeros((len(t["y"]), len(t["cols"])), np.float32)
            p[f] = np.nan_to_num(sc[f])[:, t["cols"]]
            a = ratio_and_r(p, t["y"])
            PRIOR = 0.5
            p[f] = predict(layers, s.pca(t["x"][f]), sc[f])[:, t["cols"]]
            b = ratio_and_r(p, t["y"])
            cells.append(f"{label}: alone {a[0]:.2f} r {a[1]:.2f}, prior 0.5 {b[0]:.2f} r {b[1]:.2f}")
        print(f"  the take, {name:6}: " + " | ".join(cells), flush=True)


def autoturns_experiment(data, raw):
    """Could a clip's own frames stand in for a head-turn take? The captured take as read
    with no head turns (`raw`: `byoc transfer ... --no-head-turns --save-playbacks
    RAW/playbacks`), its turns fitted on its own frames (an intercept and slopes, as
    `PoseCalibration::fit`, or slopes alone), against the take read after a head-turn take
    (`data`'s playbacks) and the take as read."""
    shape_len = 468 * 3

    def fit(x, pose, intercept):
        pm, vm = (pose.mean(0), x.mean(0)) if intercept else (np.zeros(3), np.zeros(x.shape[1]))
        pc = pose - pm
        b = np.linalg.solve(pc.T @ pc + len(x) * np.eye(3), pc.T @ (x - vm))  # the 1-degree ridge
        return vm - pm @ b, b

    def corrected(t, b0, b):
        x = t["x"].copy()
        pose = np.clip(x[:, shape_len:shape_len + 3] * POSE_DEGREES, -30, 30)
        x[:, :shape_len] -= b0 + pose @ b
        return dict(t, x=x)

    s = Setup(data, library=True)
    top = s.sets["astronaut"]["topology"]
    layers = train(s.x, s.y, s.xv, s.yv, epochs=40)
    global PRIOR
    print("one adapter (with the library); the take on each face: as read, after a head-turn take, its turns fitted on its own frames")
    for prior in (0.0, 0.5):
        PRIOR = prior
        for face in ["astronaut_arkit52", "facecap_head"] + [f + "_arkit52" for f in OTHER_FACES]:
            t, cal = load_take(raw, face, top), load_take(data, face, top)
            if t is None or cal is None:
                continue
            f = t["found"]
            x, pose = t["x"][f][:, :shape_len], t["x"][f][:, shape_len:shape_len + 3] * POSE_DEGREES
            arms = [("as read", t), ("head-turn take", cal), ("own frames", corrected(t, *fit(x, pose, True))), ("own frames, slopes only", corrected(t, 0, fit(x, pose, False)[1]))]
            cells = [f"{name} {r[0]:.2f} r {r[1]:.2f}" for name, r in ((n, take_figures(layers, s.pca, a)) for n, a in arms)]
            print(f"  prior {prior}, on {face:18} (pose spread {', '.join(f'{v:.1f}' for v in pose.std(0))}): " + " | ".join(cells), flush=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("experiment", choices=["base", "curve", "epochs", "depth", "pca", "loss", "forward", "regions", "mix", "align", "turns", "canonical", "library", "autoturns"])
    ap.add_argument("--data", default="out/transfer")
    ap.add_argument("--models", default=".cache/byoc/models", help="the provisioned models (canonical)")
    ap.add_argument("--raw", default="out/transfer_raw", help="a folder whose playbacks/ hold the take read with --no-head-turns (autoturns)")
    ap.add_argument("--prior", type=float, default=0.0)
    a = ap.parse_args()
    global PRIOR, MIX
    PRIOR = a.prior
    if a.experiment == "base":
        for library in [False, True]:
            s = Setup(a.data, library=library)
            layers = train(s.x, s.y, s.xv, s.yv, epochs=60 if not library else 40)
            print(f"{'with the library' if library else 'alone':16}: {s.line(layers)} | gaze on other faces {s.gaze(layers):.2f}", flush=True)
    elif a.experiment == "curve":
        print("the astronaut alone: own and other faces against the number of its training renders (equal steps)")
        full = None
        for rows in [1000, 2000, 4000, None]:
            s = Setup(a.data, library=False, rows=rows)
            full = full or len(s.sets["astronaut"]["split"]["train"])
            epochs = min(240, 60 * full // len(s.x))
            print(f"{len(s.x):5} renders, {epochs:3} epochs: {s.line(train(s.x, s.y, s.xv, s.yv, epochs=epochs))}", flush=True)
    elif a.experiment == "epochs":
        s = Setup(a.data, library=True)
        print("the astronaut and the three library faces (10,000 renders each, no identity warp), 60 epochs: the figures after each")
        train(s.x, s.y, s.xv, s.yv, epochs=60, on_epoch=lambda e, l: (e < 3 or e % 5 == 4) and print(f"epoch {e + 1:2}: {s.line(l)}", flush=True))
    elif a.experiment == "depth":
        for library in [False, True]:
            s = Setup(a.data, library=library)
            for hidden in [(256,), (256, 256), (512, 256)]:
                print(f"{'with the library' if library else 'alone':16} hidden {str(hidden):10}: {s.line(train(s.x, s.y, s.xv, s.yv, hidden=hidden, epochs=60 if not library else 40))}", flush=True)
    elif a.experiment == "loss":
        s = Setup(a.data, library=True)
        for name, loss in [("L1 (the trainer's)", surrogate_loss), ("MSE", mse_through_clamp), ("quantile 0.6", quantile_loss(0.6)), ("quantile 0.7", quantile_loss(0.7))]:
            print(f"with the library, {name:18}: {s.line(train(s.x, s.y, s.xv, s.yv, epochs=40, loss=loss))}", flush=True)
    elif a.experiment == "regions":
        s = Setup(a.data, library=True)
        groups = [region(n) for n in s.sets["astronaut"]["topology"]]
        layers = train(s.x, s.y, s.xv, s.yv, epochs=40)
        print("one adapter (with the library), the prior's weight per group of channels, 0.5 elsewhere")
        for group, w in [(None, 0.5), ("mouth", 0.25), ("mouth", 0.75), ("lids", 0.25), ("lids", 0.75), ("gaze", 0.25), ("gaze", 0.75), ("brows", 0.25), ("brows", 0.75)]:
            weight = np.array([w if g == group else 0.5 for g in groups], np.float32)
            MIX = lambda p, q, weight=weight: (1 - weight) * p + weight * q
            print(f"{(group or 'every group') + f' {w}':16}: {s.line(layers)}", flush=True)
        MIX = None
    elif a.experiment == "forward":
        forward_experiment(a.data)
    elif a.experiment == "mix":
        s = Setup(a.data, library=True)
        layers = train(s.x, s.y, s.xv, s.yv, epochs=40)
        print("one adapter (with the library); a: its output, s: MediaPipe's score of the same name")
        for name, rule in [("0.5 a + 0.5 s (now)", lambda p, q: 0.5 * p + 0.5 * q), ("a + 0.5 max(s - a, 0)", lambda p, q: p + 0.5 * np.maximum(q - p, 0)), ("a - 0.5 max(a - s, 0)", lambda p, q: p - 0.5 * np.maximum(p - q, 0)), ("max(a, s)", np.maximum), ("min(a, s)", np.minimum)]:
            MIX = rule
            print(f"{name:22}: {s.line(layers)}", flush=True)
        print("the two halves weighted apart: a + up max(s - a, 0) - down max(a - s, 0)")
        for up in (0.25, 0.5, 0.75):
            for down in (0.25, 0.5, 0.75):
                MIX = lambda p, q, up=up, down=down: p + up * np.maximum(q - p, 0) - down * np.maximum(p - q, 0)
                print(f"{f'up {up}, down {down}':22}: {s.line(layers)}", flush=True)
        MIX = None
    elif a.experiment == "align":
        align_experiment(a.data)
    elif a.experiment == "turns":
        turns_experiment(a.data)
    elif a.experiment == "library":
        print("the astronaut and the three library faces, fewer or more of each library face's renders")
        for rows in [2000, 4000, 8000]:
            s = Setup(a.data, library=True, library_rows=rows)
            layers = train(s.x, s.y, s.xv, s.yv, epochs=40)
            print(f"{rows:5} renders of each library face: {s.line(layers)}", flush=True)
    elif a.experiment == "canonical":
        canonical_experiment(a.data, a.models)
    elif a.experiment == "autoturns":
        autoturns_experiment(a.data, a.raw)
    else:
        for k in [40, 80, 160, 320]:
            s = Setup(a.data, library=False, k=k)
            print(f"alone, PCA {k:3}: {s.line(train(s.x, s.y, s.xv, s.yv, epochs=60))}", flush=True)


if __name__ == "__main__":
    main()
