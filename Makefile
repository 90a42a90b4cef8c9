# The two commands of the README: `make demo` and `make test`. Both provision what they
# need first (idempotent: seconds once done).
CARGO    ?= cargo
BYOC_HOME ?= $(CURDIR)/.cache/byoc
export BYOC_HOME
BIN      := target/release/byoc
OUT      := out/demo

.PHONY: demo test models build bench clean

models:
	@bash tools/provision.sh

build:
	@command -v $(CARGO) >/dev/null || { echo "make: FAILED: cargo (Rust) is not installed"; exit 1; }
	$(CARGO) build --release --locked

demo: models build
	@rm -rf $(OUT) && mkdir -p $(OUT)
	$(BIN) track $(BYOC_HOME)/samples/sequence --out $(OUT)/track.jsonl --overlay $(OUT)/overlay
	@echo
	@echo "demo: tracked the sample sequence ($(BYOC_HOME)/samples/sequence)"
	@echo "  per-frame JSON (pose, 468 landmarks, expression features): $(OUT)/track.jsonl"
	@echo "  overlays (landmarks, contours, head axes):                 $(OUT)/overlay/"

test: models
	$(CARGO) test --release --locked

bench: models build
	$(BIN) bench

clean:
	rm -rf target out
