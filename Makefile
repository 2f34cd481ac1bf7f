# rollcage: the two set-up commands are `make run` and `make test` (see README.md).
CARGO ?= cargo

.PHONY: all run test lint rust-test setup-rust fuzz soak bench bench-quick

all: test

setup-rust:
	@./scripts/setup-rust.sh

## run: build and run the default scene (drives the default car over the built-in scenes)
run: setup-rust
	$(CARGO) run --release -p rollcage --example tour

## test: build and run every test, with formatting and lint checks
test: lint rust-test

lint: setup-rust
	$(CARGO) fmt --all -- --check
	$(CARGO) clippy --workspace --all-targets -- -D warnings

rust-test: setup-rust
	$(CARGO) test --workspace --all-targets
	$(CARGO) test --workspace --doc

## fuzz: the property tests with many more random cases (ROLLCAGE_FUZZ_CASES, default 5000)
FUZZ_CASES ?= 5000
fuzz: setup-rust
	ROLLCAGE_FUZZ_CASES=$(FUZZ_CASES) $(CARGO) test --release -p rollcage --test property

## soak: ten million vehicle-steps of random driving (no NaN, no tunnelling, passivity)
soak: setup-rust
	$(CARGO) test --release -p rollcage --test soak -- --ignored --nocapture

## bench: rollcage vs rapier3d side by side (bench/, its own workspace; ~10 min on 2 cores),
## writes bench/results/latest.json and bench/results/latest.md
bench: setup-rust
	cd bench && $(CARGO) run --release -- --out results

## bench-quick: the same at N = 1 and 1024 with short runs (~1 min), to bench/results/quick.*
bench-quick: setup-rust
	cd bench && $(CARGO) run --release -- --quick --out results/quick
