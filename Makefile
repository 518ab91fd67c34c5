# gyrokit — the user's verbs. Each target installs what it lacks and skips what is already there,
# so that `make demo` and `make test` work on a fresh machine with nothing installed by hand.
#   make demo    build www/pkg/ and serve www/ at http://127.0.0.1:$(PORT)/
#   make build   build www/pkg/ only (wasm-pack --target web, release, wasm-opt)
#   make dist    dist/gyrokit.html: one self-contained file that works opened from disk
#   make test    format, lints, native + doc tests, browser tests, end-to-end page test
#   make bench   gyrokit (wasm under node) against the Python tools, side by side
SHELL := /bin/bash
.SHELLFLAGS := -eu -o pipefail -c
PORT ?= 8000
CHROMEDRIVER ?= /usr/bin/chromedriver
export PATH := $(HOME)/.cargo/bin:$(PATH)

# The wasm-bindgen CLI must be exactly the version of the wasm-bindgen crate in Cargo.lock.
WASM_BINDGEN_VERSION = $(shell awk '/^name = "wasm-bindgen"$$/ { getline; gsub(/[^0-9.]/, ""); print }' Cargo.lock)
SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)

.PHONY: demo build dist test bench tools browser-tools bench-tools clean

BENCH := target/bench
PYTHON := $(BENCH)/venv/bin/python

demo: build
	node tools/serve.mjs www $(PORT)

build: tools
	wasm-pack build --release --target web --out-dir www/pkg

dist: build
	node tools/dist.mjs

test: tools browser-tools
	cargo fmt --check
	cargo clippy --all-targets -- -D warnings
	cargo clippy --target wasm32-unknown-unknown --all-targets -- -D warnings
	cargo test
	CHROMEDRIVER=$(CHROMEDRIVER) wasm-pack test --headless --chrome -- --test web
	$(MAKE) --no-print-directory dist
	node --test tests/e2e/
	node --test tests/imu.test.mjs tests/format.test.mjs tests/identity.test.mjs tests/csv_time.test.mjs
	node --test tests/hostile.test.mjs
	node --test tests/report_cases.test.mjs

bench: tools bench-tools browser-tools
	wasm-pack build --release --target nodejs --out-dir target/pkg-node
	$(PYTHON) benches/make_inputs.py $(BENCH)/gyro-100mb.csv
	node benches/csv_read.mjs $(BENCH)/gyro-100mb.csv $(PYTHON) | tee $(BENCH)/csv.txt
	node benches/arma.mjs $(PYTHON) | tee $(BENCH)/arma.txt
	node benches/allan.mjs $(PYTHON) | tee $(BENCH)/allan.txt
	node benches/kalman.mjs $(PYTHON) | tee $(BENCH)/kalman.txt
	node benches/analyze.mjs | tee $(BENCH)/analyze.txt
	node benches/memory.mjs | tee $(BENCH)/memory.txt
	node benches/gmwm.mjs | tee $(BENCH)/gmwm.txt
	cargo bench --quiet --manifest-path benches/native/Cargo.toml --bench core 2>/dev/null | \
	  awk '/time:/ { sub(/^core\//, ""); print "    " $$0 }' | tee $(BENCH)/criterion.txt
	$(MAKE) --no-print-directory build
	node benches/page.mjs | tee $(BENCH)/page.txt
	node benches/imu_page.mjs $(PYTHON) | tee $(BENCH)/imu_page.txt
	@[ -s $(BENCH)/imu-400hz.mcap ] || $(PYTHON) tests/data/logs/make_logs.py --big $(BENCH)/imu-400hz.mcap 1000 zstd
	@for c in lz4 none; do [ -s $(BENCH)/imu-400hz-$$c.mcap ] || $(PYTHON) tests/data/logs/make_logs.py --big $(BENCH)/imu-400hz-$$c.mcap 1000 $$c; done
	node benches/logs.mjs $(PYTHON) $(BENCH)/imu-400hz.mcap $(BENCH)/imu-400hz-lz4.mcap $(BENCH)/imu-400hz-none.mcap \
	  $(BENCH)/gyro-100mb.csv $(BENCH)/imu-4400000.csv | tee $(BENCH)/logs.txt
	node benches/logs_page.mjs $(BENCH)/imu-400hz.mcap $(BENCH)/imu-400hz-lz4.mcap $(BENCH)/imu-4400000.csv | tee $(BENCH)/logs_page.txt
	{ echo "# make bench, $$(date -u +%F), $$(nproc) cores, $$(free -g | awk '/Mem/ {print $$2}') GiB"; \
	  for f in csv arma allan kalman analyze memory gmwm page imu_page logs logs_page; do echo; cat $(BENCH)/$$f.txt; done; \
	  echo; echo "Native core (criterion, [low median high] of 10 samples):"; echo; cat $(BENCH)/criterion.txt; } > $(BENCH)/latest.md
	@echo "wrote $(BENCH)/latest.md"

# The Python reference tools for the benchmarks, in a virtual environment of their own.
bench-tools:
	@[ -x $(PYTHON) ] || python3 -m venv $(BENCH)/venv
	@$(PYTHON) -c 'import numpy, pandas, statsmodels, allantools, rosbags, mcap, mcap_ros2, zstandard, lz4, pyulog' 2>/dev/null || \
	  $(PYTHON) -m pip install --quiet numpy pandas statsmodels allantools rosbags mcap mcap-ros2-support zstandard lz4 pyulog

# The Rust side: rustfmt, clippy, the wasm32 target, wasm-pack, the wasm-bindgen CLI, wasm-opt.
tools:
	@rustup component list --installed | grep -q '^rustfmt' || rustup component add rustfmt
	@rustup component list --installed | grep -q '^clippy' || rustup component add clippy
	@rustup target list --installed | grep -qx wasm32-unknown-unknown || rustup target add wasm32-unknown-unknown
	@command -v wasm-pack >/dev/null || cargo install wasm-pack --locked
	@[ "$$(wasm-bindgen --version 2>/dev/null)" = "wasm-bindgen $(WASM_BINDGEN_VERSION)" ] || \
	  cargo install wasm-bindgen-cli --version $(WASM_BINDGEN_VERSION) --locked --force || \
	  cargo install wasm-bindgen-cli --version $(WASM_BINDGEN_VERSION) --force
	@command -v wasm-opt >/dev/null || npm install -g binaryen

# The browser side: Debian's Chromium and ChromeDriver, playwright-core (no browser download) and
# axe-core (the accessibility audit of the e2e tests).
browser-tools:
	@{ command -v chromium && command -v chromedriver; } >/dev/null || \
	  { $(SUDO) apt-get update && $(SUDO) apt-get install -y chromium chromium-driver; }
	@[ -d node_modules/playwright-core ] && [ -d node_modules/axe-core ] || npm ci

clean:
	cargo clean
	rm -rf www/pkg node_modules
