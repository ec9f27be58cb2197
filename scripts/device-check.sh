#!/usr/bin/env bash
# The GPU device check, run on the device machine from the repository root, with
# `.device-bin` and `.gl` carried (made by scripts/device-prepare.sh). One run: the GPU
# tests on the real adapter, the benchmark side by side with the CPU, and the end-to-end
# 10,000-record suite (8000 samples, 111 periods x 3 dampings, parsing included).
set -uo pipefail
for f in .gl/*.deb; do dpkg -x "$f" /; done; ldconfig
export XDG_RUNTIME_DIR=/tmp QUAKESPEC_REQUIRE_GPU=1
if ! ls /usr/share/vulkan/icd.d/*nvidia* /etc/vulkan/icd.d/*nvidia* >/dev/null 2>&1; then
  export VK_DRIVER_FILES=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json
  export __EGL_VENDOR_LIBRARY_FILENAMES=/usr/local/nvidia/share/glvnd/egl_vendor.d/10_nvidia.json
fi
B=.device-bin
OUT=${OUT:-/tmp/out}
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader
# CARGO_MANIFEST_DIR is compiled in as this machine's path; the tests find data/ through it.
mkdir -p /work && ln -sfn "$PWD" /work/main
echo "== GPU tests: no adapter needed (lib: response::gpu), then on the adapter"
$B/test-lib response::gpu 2>&1 | tail -3; $B/test-gpu 2>&1 | tail -25
echo "== oracle and behaviour tests, every backend"; $B/test-oracles 2>&1 | tail -3; $B/test-spectra 2>&1 | tail -3
echo "== bench"; $B/quakespec bench --backend cpu,gpu 2>&1 | tee "$OUT/bench.txt"
$B/quakespec bench --backend gpu --precision f64 2>&1 | tee -a "$OUT/bench.txt"
echo "== end to end, 10,000 records"
$B/make_suite /tmp/suite 10000 8000
/usr/bin/time -v $B/quakespec compute /tmp/suite --out /tmp/e2e --damping 0.02,0.05,0.1 --plots none --backend gpu 2>&1 \
  | grep -E "records done|Elapsed|Maximum resident" | tee "$OUT/e2e.txt"
