#!/usr/bin/env bash
# Prepare, on the development machine (x86-64, which has Rust), what a GPU device check
# needs: the device machines have no Rust toolchain and no network, so the binaries are
# built here and carried, with the Vulkan loader packages (see the device tool's README).
#
#   bash scripts/device-prepare.sh
#   then run scripts/device-check.sh there, carrying .device-bin and .gl.
set -euo pipefail
cd "$(dirname "$0")/.."
grep -qxF '/.device-bin/' .git/info/exclude || echo '/.device-bin/' >> .git/info/exclude
grep -qxF '/.gl/' .git/info/exclude || echo '/.gl/' >> .git/info/exclude

# Vulkan loader and GL dispatch packages, unpacked on the device before each run.
if ! ls .gl/*.deb >/dev/null 2>&1; then
  mkdir -p .gl /tmp/amd64/partial
  o='-oAPT::Architecture=amd64 -oAPT::Architectures=amd64 -oDir::State::Lists=/tmp/amd64'
  # shellcheck disable=SC2086
  apt-get $o update -qq
  # shellcheck disable=SC2086
  (cd .gl && apt-get $o download libvulkan1 libegl1 libglvnd0 libopengl0 libgl1 libglx0 libgles2)
fi

# The release binary, the unit tests (lib test binary: the kernel's validation, layout and
# mirror), the GPU tests on the adapter (tests/gpu.rs), the oracle and behaviour test
# binaries and the suite generator; stripped to fit the 64 MiB carry limit. (The CLI tests
# find the binary by a path compiled in, so they stay here.)
cargo build --release --bin quakespec --example make_suite
rm -rf .device-bin && mkdir -p .device-bin
cp target/release/quakespec target/release/examples/make_suite .device-bin/
for t in lib gpu oracles spectra; do
  if [ "$t" = lib ]; then sel=(--lib); else sel=(--test "$t"); fi
  exe=$(cargo test --release "${sel[@]}" --no-run --message-format=json 2>/dev/null \
    | grep -o '"executable":"[^"]*"' | tail -1 | cut -d'"' -f4)
  cp "$exe" ".device-bin/test-$t"
done
strip .device-bin/*
du -sh .device-bin .gl
