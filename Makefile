# rollcage: the two set-up commands are `make run` and `make test` (see README.md).
CARGO ?= cargo

.PHONY: all run test lint rust-test setup-rust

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
