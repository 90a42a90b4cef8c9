# The two commands of the README: `make demo` and `make test`. Both provision what they
# need first (idempotent: seconds once done).
CARGO     ?= cargo
BYOC_HOME ?= $(CURDIR)/.cache/byoc
export BYOC_HOME
BIN       := target/release/byoc
OUT       := out/demo
CHARS     := Samples~/Characters
ADAPTER   := .cache/adapters/astronaut_arkit52.byoc
# a sample photo as raw RGB (uint32 LE width, height, stride; rows): the C# tests' input
PHOTO_RGB := .cache/unity/obama.rgb

# Provisioning (mostly downloads), the system tools and the cargo build do not depend on
# each other: they run side by side (what waits for them says so in its prerequisites).
MAKEFLAGS += --jobs=2
# not passed on: cargo would try make's job server (and warn) instead of using every core
unexport MAKEFLAGS

# FORCE: a prerequisite that is always remade (see LIBRARY)
.PHONY: FORCE demo test test-rust test-header test-unity fuzz models tools build library bench experiments transfer unity-check unity-package clean

models:
	@bash tools/provision.sh

# cc, c++, valgrind, mcs, mono (the ABI and C# tests)
tools:
	@bash tools/provision_system.sh

build:
	@command -v $(CARGO) >/dev/null || { echo "make: FAILED: cargo (Rust) is not installed"; exit 1; }
	$(CARGO) build --release --locked

# The face library every `byoc adapt` trains with (crates/byoc-core/src/synth/library.rs):
# the sample astronaut and three faces made from the provisioned group portraits, rendered
# once. Not the faces the demo drives the astronaut with (obama, obama2, biden).
# The faces are made again on every run (a fifth of a second each; `character make` leaves
# a file that would come out the same untouched), so a changed recipe reaches them.
# `byoc faces` runs every time (a second when every entry is up to date) and renders again
# only what a new build reads differently; the stamp (the faces it holds) moves only then
# or when a face was added or removed by hand, so the adapter below is retrained exactly
# when its library changed.
LIBRARY_CHARS := .cache/faces
LIBRARY       := $(BYOC_HOME)/faces/.built
$(LIBRARY): FORCE | models build
	@mkdir -p $(LIBRARY_CHARS)
	@for p in $(BYOC_HOME)/samples/portraits/*.png; do n=$$(basename $${p%.*})_arkit52; \
	  $(BIN) character make --photo $$p --topology arkit52 --name $$n --out $(LIBRARY_CHARS)/$$n.glb || exit 1; done
	@out=$$($(BIN) faces $(CHARS)/astronaut_arkit52.glb $(LIBRARY_CHARS)/*_arkit52.glb) || exit 1; echo "$$out"; \
	  held=$$(cd $(BYOC_HOME)/faces && ls -d */); \
	  if [ ! -f $@ ] || echo "$$out" | grep -qv "up to date" || [ "$$held" != "$$(cat $@)" ]; then echo "$$held" > $@; fi
FORCE:
library: $(LIBRARY)

# The sample character's adapter: trained when absent or older than the character.
$(ADAPTER): $(CHARS)/astronaut_arkit52.glb $(LIBRARY) | models build
	@mkdir -p $(dir $@)
	$(BIN) adapt --character $< --out $@

demo: models build $(ADAPTER)
	@rm -rf $(OUT) && mkdir -p $(OUT)
	$(BIN) track $(BYOC_HOME)/samples/sequence --out $(OUT)/track.jsonl --overlay $(OUT)/overlay
	$(BIN) perform --character $(CHARS)/obama_arkit52.glb --out $(OUT)/input_clip
	$(BIN) animate --adapter $(ADAPTER) --character $(CHARS)/astronaut_arkit52.glb --neutral 0 --every 5 \
	  $(OUT)/input_clip --out $(OUT)/animated
	$(BIN) animate --adapter $(ADAPTER) --character $(CHARS)/astronaut_arkit52.glb --still --neutral none \
	  $(BYOC_HOME)/samples/photos/obama.jpg $(BYOC_HOME)/samples/photos/obama2.jpg $(BYOC_HOME)/samples/photos/biden.jpg \
	  --out $(OUT)/real_faces
	@echo
	@echo "demo outputs:"
	@echo "  $(OUT)/track.jsonl    the base model on the sample sequence: pose, 468 landmarks, expression features per frame"
	@echo "  $(OUT)/overlay/       the same, drawn on the frames"
	@echo "  $(OUT)/input_clip/    a sample character performing scripted expressions (the input)"
	@echo "  $(OUT)/animated/      another character driven by it: side-by-side previews (input | character),"
	@echo "                        results.json (re-importable), live_link_face.csv, animated.glb (plays in Blender/three.js)"
	@echo "  $(OUT)/real_faces/    the same character driven by real photos (generic neutral)"
	@echo "  $(ADAPTER)   the adapter used (trained once, then cached)"

$(PHOTO_RGB): | models
	@mkdir -p $(dir $@)
	.cache/venv/bin/python -c "import struct,sys;from PIL import Image;im=Image.open(sys.argv[1]).convert('RGB');w,h=im.size;open(sys.argv[2],'wb').write(struct.pack('<III',w,h,w*3)+im.tobytes())" $(BYOC_HOME)/samples/photos/obama.jpg $@

# One release build serves the product and the tests: `cargo build` at the top builds the
# workspace's default members (the C ABI, the core, the command line), and `cargo test`
# reuses them with the same features. The Unity package's checks run on the
# library as the package ships it (target/release/libbyoc.so: its export table must match
# every DllImport); only the panic-boundary test runs on crates/byoc-test-exports, the same
# library linked with one deliberately panicking export (target/release/libbyoc_test_exports.so).
# crates/byoc-header holds cbindgen and checks that include/byoc.h is fresh; it builds in its
# own target folder (its cbindgen must not change the features the library is built with,
# and cargo test holds target/ while it runs). The three run side by side; the Unity and
# header checks write their logs to out/test/ and print them when they fail.
TEST_LOGS := out/test
TEST_EXPORTS := target/release/libbyoc_test_exports.so

test: test-rust test-header test-unity
	@echo "make test: all tests passed (cargo test, the header check, the Unity package's checks)"

# Built with the default members in one selection, not alone (-p byoc-test-exports): cargo
# unifies the features of shared dependencies over the packages selected, and without the
# command line's (clap's syn features) it would rebuild serde, gltf, the core and the library.
$(TEST_EXPORTS): build
	$(CARGO) build --release --locked --workspace --exclude byoc-header

# BYOC_REQUIRE_MODELS=1: a test whose models, adapter or tools are missing fails (by
# hand, `cargo test` without them runs the model-free tier and says what it skipped)
test-rust: models tools build $(ADAPTER) $(PHOTO_RGB) $(TEST_EXPORTS)
	BYOC_REQUIRE_MODELS=1 $(CARGO) test --release --locked

test-header:
	@command -v $(CARGO) >/dev/null || { echo "make: FAILED: cargo (Rust) is not installed"; exit 1; }
	@mkdir -p $(TEST_LOGS)
	@echo "test-header: cargo test -p byoc-header (log: $(TEST_LOGS)/header.log)"
	@CARGO_TARGET_DIR=target/header $(CARGO) test --release --locked -p byoc-header > $(TEST_LOGS)/header.log 2>&1 \
	  && echo "test-header: include/byoc.h is what the sources generate" \
	  || { cat $(TEST_LOGS)/header.log; echo "make: FAILED: the header check (above; log: $(TEST_LOGS)/header.log)"; exit 1; }

test-unity: models tools build $(ADAPTER) $(PHOTO_RGB) $(TEST_EXPORTS)
	@mkdir -p $(TEST_LOGS)
	@echo "test-unity: tools/unity_check.sh (log: $(TEST_LOGS)/unity_check.log)"
	@bash tools/unity_check.sh target/release/libbyoc.so $(BYOC_HOME) $(ADAPTER) $(PHOTO_RGB) $(TEST_EXPORTS) > $(TEST_LOGS)/unity_check.log 2>&1 \
	  && grep -E "^interop tests|^runtime logic tests|^unity_check: OK" $(TEST_LOGS)/unity_check.log | sed 's/^/test-unity: /' \
	  || { cat $(TEST_LOGS)/unity_check.log; echo "make: FAILED: tools/unity_check.sh (above; log: $(TEST_LOGS)/unity_check.log)"; exit 1; }

# The seeded random-sequence ABI test of `make test` (tests/abi_fuzz.rs), as long as asked:
# FUZZ_CALLS calls in all (or FUZZ_SECONDS seconds) on FUZZ_THREADS threads from FUZZ_SEED.
# It prints the count, calls/s and every failing seed (BYOC_FUZZ_STRICT=1: no known-bug
# exemptions).
FUZZ_CALLS   ?= 1000000
FUZZ_THREADS ?= 4
FUZZ_SEED    ?= 14000
FUZZ_SECONDS ?=
fuzz: models build $(ADAPTER)
	BYOC_FUZZ_CALLS=$(if $(FUZZ_SECONDS),,$(FUZZ_CALLS)) BYOC_FUZZ_SECONDS=$(FUZZ_SECONDS) BYOC_FUZZ_THREADS=$(FUZZ_THREADS) \
	  BYOC_FUZZ_SEED=$(FUZZ_SEED) $(CARGO) test --release --locked --test abi_fuzz -- --nocapture

# The Unity package's checks alone (Mono: compile, interop tests, compile check of the rest).
unity-check: models tools build $(ADAPTER) $(PHOTO_RGB)
	bash tools/unity_check.sh target/release/libbyoc.so $(BYOC_HOME) $(ADAPTER) $(PHOTO_RGB)

# A distributable package: out/unity/com.byoc.facial-animation/ and its .tgz, assembled from
# the per-platform builds in $(NATIVE) (out/native/<platform>/, see unity/Plugins/README.md);
# this machine's Linux x86_64 build is staged there first. Missing platforms are listed (and
# left out); REQUIRE_PLATFORMS=all makes them an error.
NATIVE ?= out/native
# The package carries its own, smaller face library (1,000 renders of each face: the wizard's
# 3,000 samples take at most 750 of each), rendered from the library's faces.
PKG_FACES := out/unity_faces
unity-package: models build $(ADAPTER) $(LIBRARY)
	$(BIN) faces --n 1000 --out $(PKG_FACES) $(CHARS)/astronaut_arkit52.glb $(LIBRARY_CHARS)/*_arkit52.glb
	FACES_DIR=$(PKG_FACES) bash tools/unity_package.sh --linux-lib target/release/libbyoc.so out/unity $(NATIVE) $(BYOC_HOME) $(ADAPTER)

bench: models build $(ADAPTER)
	$(BIN) bench
	$(BIN) bench-adapter --adapter $(ADAPTER)

# the paper's tables on our characters, and what transfers between faces, with the face
# library as `byoc adapt` trains with it: docs/experiments.md
experiments: models build $(LIBRARY)
	$(BIN) experiments

# The cross-face matrix over every ARKit-52 face we have: the three sample characters, four
# more made from other portraits (biden.jpg and the three faces cut from the group photo,
# the library's) and the VRoid's ARKit set, each adapter trained as `byoc adapt` trains it (TRANSFER_N
# renders, default 10,000), then the captured take played on each and on its own head, read
# by its own adapter and by every other face's; then the same with the face library (every
# cell leaves out the two faces it is about); both sets of adapters are also scored with the
# MediaPipe prior at 0, 0.25 and 0.75.
# Datasets are cached in out/transfer; the run's JSON goes to out/transfer/run.json and its
# plot to docs/experiments/face_library.png (the README's); the take as the base model read
# it on each face to out/transfer/playbacks (tools/adapter_probe.py scores on it).
TRANSFER_N ?= 10000
FACES      := out/transfer/faces
# the VRoid's ARKit set too, where ../shared is beside the checkout (read by the first face's names)
VROID      := $(wildcard ../shared/characters/vroid.glb)
transfer: models build $(LIBRARY)
	@mkdir -p $(FACES)
	@$(BIN) character make --photo $(BYOC_HOME)/samples/photos/biden.jpg --topology arkit52 --name biden_arkit52 --out $(FACES)/biden_arkit52.glb
	$(BIN) transfer $(CHARS)/astronaut_arkit52.glb $(CHARS)/obama_arkit52.glb $(CHARS)/obama2_arkit52.glb \
	  $(FACES)/biden_arkit52.glb $$(ls $(LIBRARY_CHARS)/*_arkit52.glb) $(VROID) --n $(TRANSFER_N) \
	  --faces $(BYOC_HOME)/faces --priors 0,0.25,0.75 --performance $(BYOC_HOME)/samples/performance/facecap.glb \
	  --save-playbacks out/transfer/playbacks \
	  --json > out/transfer/run.log || { cat out/transfer/run.log; exit 1; }
	@grep -v '^{' out/transfer/run.log
	@tail -n 1 out/transfer/run.log > out/transfer/run.json
	.cache/venv/bin/python tools/plot_transfer.py out/transfer/run.json docs/experiments/face_library.png

clean:
	rm -rf target out
