# Release: one abi3 wheel per platform (pyo3's abi3-py310: every CPython >= 3.10; the stable ABI
# has no free-threaded builds) and the sdist; each wheel installed into a fresh virtualenv with no
# Rust on PATH and run for a short episode on CPython 3.10 and 3.13; then published to the package
# index by trusted publishing (OIDC: the index trusts this workflow, no token is stored).
#
#   a tag v* (its version must be pyproject's)  -> the package index, and a GitHub release
#   workflow_dispatch (the dry run)             -> the index's test instance only
#
# Set up once on the index (and on its test instance): a trusted publisher for this repository,
# workflow release.yml, environment "pypi" (test instance: "testpypi"). The test instance's
# upload URL is the repository variable TEST_INDEX_UPLOAD_URL (Settings > Variables).
name: release

on:
  push:
    tags:
      - "v*"
  workflow_dispatch:

permissions:
  contents: read

jobs:
  linux:
    runs-on: ${{ matrix.runner }}
    strategy:
      matrix:
        include:
          - runner: ubuntu-22.04
            target: x86_64
          - runner: ubuntu-24.04-arm # native aarch64: its wheel is tested on its own machine
            target: aarch64
    steps:
      - uses: actions/checkout@v6
      - uses: actions/setup-python@v6
        with:
          python-version: "3.10"
      - name: Build the wheel (manylinux_2_17, checked by maturin)
        uses: PyO3/maturin-action@v1
        with:
          target: ${{ matrix.target }}
          args: --release --out dist --compatibility manylinux_2_17
          manylinux: "2_17"
      - uses: actions/upload-artifact@v6
        with:
          name: wheels-linux-${{ matrix.target }}
          path: dist

  macos:
    runs-on: ${{ matrix.runner }}
    strategy:
      matrix:
        include:
          - runner: macos-15-intel
            target: x86_64
          - runner: macos-latest
            target: aarch64
    steps:
      - uses: actions/checkout@v6
      - uses: actions/setup-python@v6
        with:
          python-version: "3.10"
      - name: Build the wheel
        uses: PyO3/maturin-action@v1
        with:
          target: ${{ matrix.target }}
          args: --release --out dist
      - uses: actions/upload-artifact@v6
        with:
          name: wheels-macos-${{ matrix.target }}
          path: dist

  windows:
    runs-on: windows-latest
    steps:
      - uses: actions/checkout@v6
      - uses: actions/setup-python@v6
        with:
          python-version: "3.10"
          architecture: x64
      - name: Build the wheel
        uses: PyO3/maturin-action@v1
        with:
          target: x64
          args: --release --out dist
      - uses: actions/upload-artifact@v6
        with:
          name: wheels-windows-x64
          path: dist

  sdist:
    runs-on: ubuntu-latest
    steps:
      - uses: actions/checkout@v6
      - name: Build the sdist
        uses: PyO3/maturin-action@v1
        with:
          command: sdist
          args: --out dist
      - uses: actions/setup-python@v6
        with:
          python-version: "3.12"
      - name: Build and install from the sdist (Rust is on this runner), run an episode
        shell: bash
        run: |
          python -m venv "$RUNNER_TEMP/venv"
          "$RUNNER_TEMP/venv/bin/python" -m pip install dist/*.tar.gz
          cd "$RUNNER_TEMP" && "$RUNNER_TEMP/venv/bin/python" "$GITHUB_WORKSPACE/.github/wheel_smoke.py"
      - uses: actions/upload-artifact@v6
        with:
          name: wheels-sdist
          path: dist

  # Each wheel on its own platform, in a fresh virtualenv, with cargo and rustc off PATH (pip
  # installs the wheel file; its dependencies come from the index as wheels).
  test-wheels:
    needs: [linux, macos, windows]
    runs-on: ${{ matrix.runner }}
    strategy:
      fail-fast: false
      matrix:
        python: ["3.10", "3.13"]
        include:
          - { runner: ubuntu-22.04, artifact: wheels-linux-x86_64 }
          - { runner: ubuntu-24.04-arm, artifact: wheels-linux-aarch64 }
          - { runner: macos-15-intel, artifact: wheels-macos-x86_64 }
          - { runner: macos-latest, artifact: wheels-macos-aarch64 }
          - { runner: windows-latest, artifact: wheels-windows-x64 }
        runner: [ubuntu-22.04, ubuntu-24.04-arm, macos-15-intel, macos-latest, windows-latest]
    steps:
      - uses: actions/checkout@v6
        with:
          sparse-checkout: .github
      - uses: actions/setup-python@v6
        with:
          python-version: ${{ matrix.python }}
      - uses: actions/download-artifact@v7
        with:
          name: ${{ matrix.artifact }}
          path: dist
      - name: Install the wheel without Rust and run an episode
        shell: bash
        run: |
          PATH=$(echo "$PATH" | tr ':' '\n' | grep -v -e '\.cargo' -e rustup | paste -sd: -)
          export PATH
          if command -v cargo || command -v rustc; then echo "Rust is still on PATH"; exit 1; fi
          python -m venv "$RUNNER_TEMP/venv"
          if [ -d "$RUNNER_TEMP/venv/Scripts" ]; then py="$RUNNER_TEMP/venv/Scripts/python"; else py="$RUNNER_TEMP/venv/bin/python"; fi
          wheel=$(ls dist/*.whl)
          "$py" -m pip install "$wheel"
          cd "$RUNNER_TEMP" && "$py" "$GITHUB_WORKSPACE/.github/wheel_smoke.py"

  # The tag's version is the package's: a mismatch would publish files under another version.
  check-version:
    runs-on: ubuntu-latest
    if: startsWith(github.ref, 'refs/tags/v')
    steps:
      - uses: actions/checkout@v6
      - name: The tag is v<pyproject's version>
        run: |
          version=$(python3 -c "import tomllib; print(tomllib.load(open('pyproject.toml', 'rb'))['project']['version'])")
          test "${GITHUB_REF_NAME}" = "v${version}" || { echo "tag ${GITHUB_REF_NAME} is not v${version}"; exit 1; }

  publish:
    name: Publish to the package index (tag)
    if: startsWith(github.ref, 'refs/tags/v')
    needs: [test-wheels, sdist, check-version]
    runs-on: ubuntu-latest
    environment:
      name: pypi
    permissions:
      id-token: write # trusted publishing: the index exchanges this job's OIDC token
    steps:
      - uses: actions/download-artifact@v7
        with:
          pattern: wheels-*
          merge-multiple: true
          path: dist
      - uses: pypa/gh-action-pypi-publish@release/v1
        with:
          packages-dir: dist

  publish-test:
    name: Dry run to the index's test instance (manual)
    if: github.event_name == 'workflow_dispatch'
    needs: [test-wheels, sdist]
    runs-on: ubuntu-latest
    environment:
      name: testpypi
    permissions:
      id-token: write
    steps:
      - uses: actions/download-artifact@v7
        with:
          pattern: wheels-*
          merge-multiple: true
          path: dist
      - uses: pypa/gh-action-pypi-publish@release/v1
        with:
          packages-dir: dist
          repository-url: ${{ vars.TEST_INDEX_UPLOAD_URL }}
          skip-existing: true # a second dry run of one version uploads nothing new

  github-release:
    runs-on: ubuntu-latest
    if: startsWith(github.ref, 'refs/tags/v')
    needs: [publish]
    permissions:
      contents: write
    steps:
      - uses: actions/download-artifact@v7
        with:
          pattern: wheels-*
          merge-multiple: true
          path: dist
      - name: Attach the wheels and the sdist to the GitHub release of the tag
        env:
          GH_TOKEN: ${{ github.token }}
        run: gh release create "${GITHUB_REF_NAME}" dist/* --repo "${GITHUB_REPOSITORY}" --generate-notes
