# CI: the README's test command (`make test`, through .ci/run) on every pull request and every push
# to main, on a clean runner: Rust, the Python extras, pytest, the docs site, the wheel and
# BenchMARL's virtualenv, all installed by the project's own files. The runner's user is not root,
# so .ci/run does not install Chromium: the browser tests then skip, and `make test` says so in
# its last line.
name: ci

on:
  pull_request:
  push:
    branches: [main]

permissions:
  contents: read

concurrency:
  group: ci-${{ github.ref }}
  cancel-in-progress: true

jobs:
  make-test:
    runs-on: ubuntu-24.04
    timeout-minutes: 90
    steps:
      - uses: actions/checkout@v6
      - uses: actions/setup-python@v6
        with:
          python-version: "3.11"
      - uses: dtolnay/rust-toolchain@stable
        with:
          components: rustfmt, clippy
      - uses: actions/cache@v5
        with:
          path: |
            ~/.cache/pip
            ~/.cargo/registry
          key: ci-${{ runner.os }}-${{ hashFiles('pyproject.toml', 'Cargo.lock') }}
      - name: make test
        run: bash .ci/run
        env:
          CI: "true"
