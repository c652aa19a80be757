# The two commands of the README: `make demo` (the main job) and `make test` (the suite).
# Both install the system packages a fresh Debian/Ubuntu machine lacks, then build in release.

CARGO ?= cargo
OUT ?= out/demo
SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)
APT_PACKAGES := libopencv-dev clang libclang-dev pkg-config chromium chromium-driver

.PHONY: deps build demo test bench lint

# OpenCV 4.6 (Debian) and clang for the opencv crate's bindings generator; Chromium and
# its WebDriver for the studio's browser test (tests/studio/browser.rs).
deps:
	@if pkg-config --exists opencv4 2>/dev/null && command -v clang >/dev/null \
	    && ls /usr/lib/llvm-*/lib/libclang*.so* >/dev/null 2>&1 \
	    && command -v chromium >/dev/null && command -v chromedriver >/dev/null; then \
	  echo "system packages: present"; \
	else \
	  echo "installing $(APT_PACKAGES)"; \
	  $(SUDO) apt-get update -qq && \
	  DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -qq $(APT_PACKAGES); \
	fi

build: deps
	$(CARGO) build --release

demo: build
	$(CARGO) run --release --quiet -- demo --out $(OUT)

# Numeric code is 50-70x slower in debug, so the suite runs in release.
test: deps
	$(CARGO) test --release --workspace

bench: deps
	$(CARGO) bench

lint: deps
	$(CARGO) fmt --check
	$(CARGO) clippy --workspace --all-targets -- -D warnings
	$(CARGO) check --no-default-features
