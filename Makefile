# The README's two commands. Both do their whole set-up (virtualenv, Python deps, the Rust
# extension built in release) on a fresh machine, then run.
#   make demo   - the main job: the APF planner on paper_heterogeneous, a summary and plots
#   make test   - cargo fmt/clippy/test for the workspace, ruff and the stub check (make lint), pytest, the docs site (strict), then
#                 BenchMARL's tests in its own virtualenv (benchmarl-test)
#   make docs   - the MkDocs site into site/, strict (a broken link fails)
#   make benchmarl-test - BenchMARL's runner on the env, in a virtualenv of its own (.venv-benchmarl)
#   make wheel  - the abi3 wheel (CPython >= 3.10, manylinux_2_17, checked by maturin and auditwheel)
#                 into dist/ (the release workflow, .github/workflows/release.yml, builds every
#                 platform's and publishes them)
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
DEPS_STAMP := $(VENV)/.deps-stamp
export CARGO_TERM_COLOR ?= never

.PHONY: demo test build docs lint rust-test py-test bench clean wheel benchmarl-test

# What `build` installs besides the runtime dependencies: everything the tests need by default.
EXTRAS ?= test

# TORCH_INDEX=<PyTorch's CPU wheel index> (its URL: pytorch.org, "Get started", compute platform
# CPU): every pip install of these targets also looks there, and pip takes its X.Y.Z+cpu torch
# builds (no CUDA libraries, 4.2 GB fewer in the test virtualenv) over the default index's X.Y.Z.
TORCH_INDEX ?=
ifneq ($(strip $(TORCH_INDEX)),)
export PIP_EXTRA_INDEX_URL := $(TORCH_INDEX)
endif

$(PY):
	$(PYTHON) -m venv $(VENV)

# The build tool, re-installed when pyproject.toml changes.
$(DEPS_STAMP): pyproject.toml | $(PY)
	$(PY) -m pip install --quiet --upgrade pip "maturin>=1.9,<2"
	touch $@

# The cargo profile of the extension and the wheel: release (fat LTO) for users, benches and
# published wheels. `make test` exports test-release (release code generation without the fat-LTO
# link, the profile `rust-test` has just built the engine in; float results are the same), so its
# extension and its wheel reuse that build instead of two more fat-LTO links.
BUILD_PROFILE ?= release

# The extension, built in $(BUILD_PROFILE) and installed (editable) into the virtualenv together with
# the package's runtime dependencies and $(EXTRAS) from pyproject.toml; cargo keeps it incremental.
build: $(DEPS_STAMP)
	rm -f uav_info_env/_core.cpython-*.so  # a pre-abi3 build, which Python would load first
	VIRTUAL_ENV=$(abspath $(VENV)) $(VENV)/bin/maturin develop --profile $(BUILD_PROFILE) --quiet --extras $(EXTRAS)

# The demo installs only what it imports (the plot extra: matplotlib, plotly), not the test
# extra's torch.
demo: EXTRAS = plot
demo: build
	$(PY) examples/paper_cooperation.py

# One wheel for every CPython >= 3.10 (pyo3's abi3-py310), tagged manylinux_2_17 (glibc >= 2.17):
# zig (the ziglang package, installed into the virtualenv) links the extension against glibc
# 2.17's symbol versions whatever the glibc of this machine, with no container. maturin checks the
# extension against the policy and fails if it does not fit, then auditwheel reports the tag the
# wheel is consistent with. tests/project/test_packaging.py installs the wheel into a clean virtualenv
# without Rust and runs an episode.
WHEEL_POLICY ?= manylinux_2_17
WHEEL_STAMP := $(VENV)/.wheel-tools-stamp
$(WHEEL_STAMP): $(DEPS_STAMP)
	$(PY) -m pip install --quiet "ziglang>=0.13,<0.18" "auditwheel>=6,<7"
	touch $@

wheel: $(WHEEL_STAMP)
	rm -f dist/uav_info_env-*.whl
	PATH="$(abspath $(VENV))/bin:$$PATH" $(VENV)/bin/maturin build --profile $(BUILD_PROFILE) --quiet --zig \
		--compatibility $(WHEEL_POLICY) --out dist
	$(VENV)/bin/auditwheel show dist/uav_info_env-*.whl

# BenchMARL 1.5 pins torchrl<0.12 and the torchrl extra is 0.15: BenchMARL gets a virtualenv of
# its own with this package's wheel and the benchmarl extra; its tests (tests/benchmarl_venv/) run
# there, against the installed wheel (-o pythonpath= keeps the checkout off sys.path), among them a
# MAPPO run from BenchMARL's Hydra command line (the wheel's plugin finds the tasks; an editable
# install's would not be found).
BENCHMARL_VENV := .venv-benchmarl
benchmarl-test: wheel
	test -x $(BENCHMARL_VENV)/bin/python || $(PYTHON) -m venv $(BENCHMARL_VENV)
	$(BENCHMARL_VENV)/bin/pip install --quiet --force-reinstall --no-deps dist/uav_info_env-*.whl
	$(BENCHMARL_VENV)/bin/pip install --quiet "$$(ls dist/uav_info_env-*.whl)[benchmarl]" "pytest>=8,<10"
	$(BENCHMARL_VENV)/bin/pytest -q -p no:cacheprovider -o pythonpath= tests/benchmarl_venv

# Tests and clippy in the test-release profile (release without fat LTO, see Cargo.toml): the
# release code paths, built in minutes; the wheel and `make build` keep fat LTO. rustdoc's broken
# and private links are errors too.
rust-test:
	cargo fmt --all --check
	cargo clippy --workspace --all-targets --profile test-release -- -D warnings
	RUSTDOCFLAGS="-D warnings" cargo doc --workspace --no-deps --profile test-release
	cargo test --workspace --profile test-release

# BenchMARL's tests run in their own virtualenv (benchmarl-test), not here. Skipped browser tests
# (no Chromium) leave a note that `test` prints last. pytest-xdist runs the tests on every core
# (PYTEST_WORKERS=0 runs them in this process); tests that share a resource (the wheel's dist/)
# carry one xdist_group and run on one worker.
BROWSER_NOTE := $(abspath $(VENV))/browser-tests-skipped.txt
PYTEST_WORKERS ?= auto
py-test: build
	UAV_INFO_ENV_BROWSER_NOTE=$(BROWSER_NOTE) $(PY) -m pytest -n $(PYTEST_WORKERS) --dist loadgroup \
		--ignore=tests/benchmarl_venv

# The site, with the example episode's video, frame and embedded 3-D replay generated into
# docs/generated/ first.
docs: build
	$(PY) examples/record_videos.py --out docs/generated --steps 150 --quiet
	$(VENV)/bin/mkdocs build --strict --quiet

# ruff's lint and formatting (configured in pyproject.toml), and the compiled module's stub
# (uav_info_env/_core.pyi) against the module itself (mypy's stubtest).
lint: build
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .
	$(PY) -m mypy.stubtest uav_info_env._core

test: export BUILD_PROFILE = test-release
test: rust-test lint py-test docs benchmarl-test
	@if [ -f $(BROWSER_NOTE) ]; then echo; cat $(BROWSER_NOTE); fi

bench:
	cargo bench -p rust_core

clean:
	rm -rf $(VENV) $(BENCHMARL_VENV) target out site docs/generated dist
