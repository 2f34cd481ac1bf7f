# rollcage: the two set-up commands are `make run` and `make test` (see README.md).
CARGO ?= cargo

.PHONY: all run view tour test lint rust-test golden cross-test validate validate-quick setup-rust ffi-test wasm viewer wasm-test viewer-typecheck browser-test bench-viewer fuzz soak miri bench bench-quick python-setup python-test python-typecheck wheel bench-python
CC ?= cc
# Where cargo builds: $CARGO_TARGET_DIR when it is set (cargo reads it too), else target/.
TARGET_DIR := $(or $(CARGO_TARGET_DIR),target)
WASM := $(TARGET_DIR)/wasm32-unknown-unknown/wasm-release/rollcage_ffi.wasm

all: test

setup-rust:
	@./scripts/setup-rust.sh

## run: build the wasm and the browser viewer and serve it on http://127.0.0.1:8080
## (another port: make run PORT=8081)
PORT ?= 8080
run: viewer
	node viewer/serve.mjs $(PORT)

## view: a scenario file in the viewer: make view SCENARIO=scenarios/rollover.toml, then
## open http://127.0.0.1:8080/?scenario=scenario.json (another port: PORT=N)
view: viewer
	@test -n "$(SCENARIO)" || { echo "usage: make view SCENARIO=path/to/scenario.toml"; exit 2; }
	$(CARGO) run -q --release -p rollcage-cli -- view $(SCENARIO) --out viewer/dist/scenario.json --port $(PORT)
	node viewer/serve.mjs $(PORT)

## tour: drive the default car over the built-in scenes in the terminal
tour: setup-rust
	$(CARGO) run --release -p rollcage --example tour

## ffi-test: the C example against the static library (bad input + determinism scenario)
ffi-test: setup-rust
	$(CARGO) build --release -p rollcage-ffi
	@mkdir -p $(TARGET_DIR)/ffi
	$(CC) -std=c99 -Wall -Wextra -Werror -O2 -Icrates/rollcage-ffi/include \
		crates/rollcage-ffi/examples/c/drive.c $(TARGET_DIR)/release/librollcage_ffi.a \
		-lm -lpthread -ldl -o $(TARGET_DIR)/ffi/drive
	$(TARGET_DIR)/ffi/drive > $(TARGET_DIR)/ffi/native.json

## wasm: the C ABI built for the browser
wasm: setup-rust
	./scripts/build-wasm.sh

## viewer: the page (viewer/dist) and its Node-side tests (viewer/dist-test)
viewer: wasm
	./scripts/setup-viewer.sh
	cd viewer && node build.mjs

viewer-typecheck: viewer
	cd viewer && npx --no-install tsc --noEmit -p .

## wasm-test: the determinism scenario in wasm (Node) equals the native one, bit for bit,
## and the wasm build reproduces the golden hashes of the canonical runs; and the page's
## server (`make run`) refuses a taken or bad port with one line, not a stack trace, and
## the page builds from the wasm under $CARGO_TARGET_DIR when that is set
wasm-test: ffi-test viewer
	node viewer/test/serve_cli.mjs
	node viewer/test/build_target_dir.mjs $(WASM)
	node viewer/dist-test/determinism.mjs $(WASM) $(TARGET_DIR)/ffi/native.json
	node viewer/dist-test/golden.mjs $(WASM) crates/rollcage/tests/golden.json

## browser-test: the viewer in real (Debian) Chromium through playwright-core
browser-test: viewer
	./scripts/setup-chromium.sh
	$(CARGO) run -q -p rollcage-cli -- view scenarios/parking_slope.toml --out viewer/dist/test-scenario.json > /dev/null
	$(CARGO) run -q -p rollcage-cli -- view viewer/test/mixed_fleet.toml --out viewer/dist/test-mixed.json > /dev/null
	$(CARGO) run -q -p rollcage-cli -- view scenarios/bridge.toml --out viewer/dist/test-bridge.json > /dev/null
	$(CARGO) run -q -p rollcage-cli -- view viewer/test/mesh_ice.toml --out viewer/dist/test-mesh-ice.json > /dev/null
	$(CARGO) run -q -p rollcage-cli -- view viewer/test/paper_readings.toml --out viewer/dist/test-paper.json > /dev/null
	$(CARGO) run -q -p rollcage-cli -- view viewer/test/stiff_springs.toml --out viewer/dist/test-stiff.json > /dev/null
	$(CARGO) run -q -p rollcage-cli -- view viewer/test/big_grid.toml --out viewer/dist/test-big.json > /dev/null
	$(CARGO) run -q -p rollcage-cli -- view viewer/test/crash.toml --out viewer/dist/test-crash.json > /dev/null
	$(CARGO) run -q -p rollcage-cli -- view scenarios/kerb.toml --out viewer/dist/test-kerb.json > /dev/null
	node viewer/dist-test/browser.mjs

## bench-viewer: step cost per vehicle, native vs wasm, and 200-car frame time in Chromium
bench-viewer: viewer
	$(CARGO) run --release -q -p rollcage-ffi --example bench_step
	node viewer/dist-test/bench.mjs $(WASM)
	./scripts/setup-chromium.sh
	node viewer/dist-test/browser.mjs

## test: build and run every test, with formatting and lint checks
test: lint rust-test golden cross-test validate-quick ffi-test wasm-test viewer-typecheck browser-test python-test

lint: setup-rust
	$(CARGO) fmt --all -- --check
	rustfmt --check --edition 2021 bench/src/main.rs
	$(CARGO) clippy --workspace --all-targets -- -D warnings

rust-test: setup-rust
	$(CARGO) test --workspace --all-targets
	$(CARGO) test --workspace --doc

## golden: the golden hashes of the canonical runs (tests/golden.json) with the core at
## opt-level 0 (profile golden-debug) and in release; rust-test covers the dev profile
## and wasm-test the wasm build
golden: setup-rust
	$(CARGO) test -p rollcage --test golden --profile golden-debug
	$(CARGO) test --release -p rollcage --test golden

## cross-test: the core's golden hashes, snapshot byte format and determinism rules on
## other CPUs: built for aarch64 and big-endian s390x Linux (Debian's cross linkers) and
## run under qemu-user; scripts/setup-cross.sh installs both and the Rust targets (part
## of `make test`, about 3 min from nothing; CROSS_TARGETS=aarch64-unknown-linux-gnu picks fewer)
CROSS_TARGETS ?= aarch64-unknown-linux-gnu s390x-unknown-linux-gnu
CROSS_TESTS := --test golden --test snapshot --test determinism_rules
cross-test: export CARGO_TARGET_AARCH64_UNKNOWN_LINUX_GNU_LINKER ?= aarch64-linux-gnu-gcc
cross-test: export CARGO_TARGET_AARCH64_UNKNOWN_LINUX_GNU_RUNNER ?= qemu-aarch64 -L /usr/aarch64-linux-gnu
cross-test: export CARGO_TARGET_S390X_UNKNOWN_LINUX_GNU_LINKER ?= s390x-linux-gnu-gcc
cross-test: export CARGO_TARGET_S390X_UNKNOWN_LINUX_GNU_RUNNER ?= qemu-s390x -L /usr/s390x-linux-gnu
cross-test: setup-rust
	./scripts/setup-cross.sh $(CROSS_TARGETS)
	@fail=0; for t in $(CROSS_TARGETS); do \
		echo "cross-test: $$t"; \
		$(CARGO) test -p rollcage --target $$t $(CROSS_TESTS) || { echo "cross-test: $$t FAILED"; fail=1; }; \
	done; exit $$fail

## python-setup: .venv with the pinned Python tools, and the rollcage package built (release)
python-setup: setup-rust
	./scripts/setup-python.sh

## python-test: mypy --strict over the package and examples (a second or two with its
## cache in .mypy_cache), then the Python package's tests (numpy API, bad input, golden
## hashes, gymnasium, the examples)
python-test: python-setup
	.venv/bin/python -m mypy --config-file crates/rollcage-py/mypy.ini crates/rollcage-py/python/rollcage examples/python
	.venv/bin/python -m pytest -q crates/rollcage-py/tests

## python-typecheck: stubtest of _rollcage.pyi against the built module, plus the mypy
## run of python-test (~20 s of CPU, ~1-1.5 min on the loaded 2-core machine: not in `make test`)
python-typecheck: python-setup
	./scripts/typecheck-python.sh

## wheel: a wheel of the Python package (abi3, CPython >= 3.9) in target/wheels
wheel: python-setup
	.venv/bin/maturin build --release --strip -m crates/rollcage-py/Cargo.toml -o target/wheels

## bench-python: vector env (1024 copies) vs a loop over single envs vs the Rust batch,
## then one env's and a 1024-copy vector env's microseconds per step, the latter also
## with an autoreset per row every 50 steps (bench_env_step.py; --before REV compares)
bench-python: python-setup
	$(CARGO) run --release -q -p rollcage-py --example bench_batch
	.venv/bin/python crates/rollcage-py/bench/bench_envs.py
	.venv/bin/python crates/rollcage-py/bench/bench_env_step.py
	.venv/bin/python crates/rollcage-py/bench/bench_env_step.py --num-envs 1024
	.venv/bin/python crates/rollcage-py/bench/bench_env_step.py --num-envs 1024 --max-steps 50

## fuzz: the property tests, the C ABI bad-input test and the Python random call
## sequences and terrains with many more random cases (ROLLCAGE_FUZZ_CASES, default 5000
## property cases, 500000 C ABI calls, 10000 C ABI terrains and meshes, 4 x 20000 Python
## calls and 5000 Python terrains)
FUZZ_CASES ?= 5000
FFI_FUZZ_CASES ?= 500000
PY_FUZZ_CASES ?= 20000
fuzz: setup-rust python-setup
	ROLLCAGE_FUZZ_CASES=$(FUZZ_CASES) $(CARGO) test --release -p rollcage --test property
	ROLLCAGE_FUZZ_CASES=$(FFI_FUZZ_CASES) $(CARGO) test --release -p rollcage-ffi --test bad_inputs -- --nocapture
	ROLLCAGE_FUZZ_CASES=$(FFI_FUZZ_CASES) $(CARGO) test --release -p rollcage-ffi --test user_terrain -- --nocapture
	ROLLCAGE_FUZZ_CASES=$(FFI_FUZZ_CASES) $(CARGO) test --release -p rollcage-ffi --test mesh_terrain -- --nocapture
	ROLLCAGE_FUZZ_CASES=$(PY_FUZZ_CASES) .venv/bin/python -m pytest -q crates/rollcage-py/tests/test_no_crash.py -k random

## miri: the batch's thread pool (src/workers.rs) and its row slicing under Miri, which
## reports data races and undefined behaviour in the unsafe code (installs a nightly
## toolchain with miri and rust-src the first time; about a minute)
miri: setup-rust
	./scripts/setup-miri.sh
	MIRIFLAGS="-Zmiri-disable-isolation" cargo +nightly miri test -p rollcage --lib -- workers batch::tests

## soak: ten million vehicle-steps of random driving on each of four seeds (no NaN, no
## tunnelling, passivity; about 30 s a seed)
soak: setup-rust
	for seed in stated 1 2 3; do \
	  if [ $$seed = stated ]; then unset ROLLCAGE_SOAK_SEED; else export ROLLCAGE_SOAK_SEED=$$seed; fi; \
	  echo "soak seed $$seed"; \
	  $(CARGO) test --release -p rollcage --test soak -- --ignored --nocapture || exit 1; \
	done

## bench: rollcage vs rapier3d side by side (bench/, its own workspace; 2.5-7.5 min on 2 cores
## once built, docs/performance.md),
## writes bench/results/latest.json and bench/results/latest.md
bench: setup-rust
	cd bench && $(CARGO) run --release -- --out results

## bench-quick: the same at N = 1 and 1024 with short runs (about 30 s once built), to bench/results/quick.*
bench-quick: setup-rust
	cd bench && $(CARGO) run --release -- --quick --out results/quick

## validate-quick: the closed-form validation checks (Rust only, a few seconds), part of `make test`
validate-quick: setup-rust
	$(CARGO) run -q -p rollcage-validate -- --out $(TARGET_DIR)/validation-quick

## validate: closed forms plus the CommonRoad KS/ST/MB comparison (Python venv in
## .venv-validate, created from validation/requirements.txt); writes docs/validation.md
## and docs/validation/*.png, exits non-zero on any failed check
VALIDATE_VENV ?= .venv-validate
validate: setup-rust
	./scripts/setup-validate.sh $(VALIDATE_VENV)
	$(CARGO) build -q -p rollcage-validate
	$(VALIDATE_VENV)/bin/python validation/validate.py --bin $(TARGET_DIR)/debug/rollcage-validate
