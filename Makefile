# offroad — developer commands. `make help` lists them.
PYTHON ?= python3
PIP := $(PYTHON) -m pip
export PIP_DISABLE_PIP_VERSION_CHECK := 1

.DEFAULT_GOAL := help

.PHONY: help
help: ## List the targets
	@grep -E '^[a-z-]+:.*## ' $(MAKEFILE_LIST) | awk 'BEGIN {FS = ":.*## "}; {printf "  make %-10s %s\n", $$1, $$2}'

.PHONY: install
install: ## Install offroad (editable, release build) with its test dependencies and the vector and dask extras
	$(PIP) install --quiet -e '.[test,vector,dask]'

.PHONY: dev
dev: ## Rebuild the native module in place after a Rust change (fast, no dependency check)
	$(PIP) install --quiet --no-build-isolation --no-deps -e .

.PHONY: demo
demo: install ## Install, then run the main job on the built-in paper scenario (writes ./offroad-demo/)
	offroad demo --out offroad-demo

.PHONY: test
test: install ## Install, then run the whole test suite (cargo test, pytest, a short fuzz smoke run)
	cargo test --quiet
	$(PYTHON) -m pytest -q
	$(MAKE) --no-print-directory fuzz-smoke

.PHONY: lint
lint: ## cargo fmt --check, clippy -D warnings, ruff, mypy
	cargo fmt --all --check
	cargo clippy --workspace --all-targets --quiet -- -D warnings
	$(PYTHON) -m ruff check python tests benchmarks
	$(PYTHON) -m ruff format --check python tests benchmarks
	$(PYTHON) -m mypy

.PHONY: bench
bench: install ## Run the benchmarks (measure and print; results under benchmarks/results/)
	$(PYTHON) benchmarks/bench_layers.py
	$(PYTHON) benchmarks/bench_planners.py

# Maps (seeds) per size of `make paper`; the first is timed 30 times, every other 3 times.
PAPER_MAPS ?= 30

.PHONY: paper
paper: install ## Regenerate docs/paper/ (Tables 2-4 and ablations over PAPER_MAPS maps per size, the paper's claims, Fig. 5-12)
	offroad paper --maps $(PAPER_MAPS) --out docs/paper

.PHONY: clean
clean: ## Remove build artefacts
	cargo clean
	rm -rf offroad-demo .pytest_cache python/offroad/*.so

FUZZ_TARGETS := asc_parse terrain_build plan_grid smooth_polyline
FUZZ_SECONDS ?= 60
# libFuzzer's seed: 0 = a random one; the smoke run fixes it so CI tries the same inputs every time.
FUZZ_SEED ?= 0
# cargo-fuzz needs nightly flags: RUSTC_BOOTSTRAP=1 lets the stable toolchain accept them.
FUZZ_ENV := RUSTC_BOOTSTRAP=1

.PHONY: fuzz-tool
fuzz-tool:
	@command -v cargo-fuzz >/dev/null 2>&1 || $(FUZZ_ENV) cargo install cargo-fuzz --locked --quiet \
		|| { echo "note: cargo-fuzz could not be installed (offline?): fuzzing skipped"; exit 0; }

.PHONY: fuzz
fuzz: fuzz-tool ## Run every fuzz target for FUZZ_SECONDS (default 60 s each)
	@if ! command -v cargo-fuzz >/dev/null 2>&1; then echo "note: no cargo-fuzz: fuzzing skipped"; exit 0; fi; \
	cd fuzz && for t in $(FUZZ_TARGETS); do \
		$(FUZZ_ENV) cargo fuzz run -O $$t -- -max_total_time=$(FUZZ_SECONDS) -seed=$(FUZZ_SEED) -max_len=512 -timeout=10 -rss_limit_mb=1536 || exit 1; \
	done

.PHONY: fuzz-smoke
fuzz-smoke: ## Run every fuzz target for ~15 s with a fixed seed (part of make test)
	$(MAKE) --no-print-directory fuzz FUZZ_SECONDS=15 FUZZ_SEED=1
