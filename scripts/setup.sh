#!/usr/bin/env bash
# Installs every Debian package the DriveMoE toolkit needs. Idempotent and
# non-interactive: a rerun with everything present only checks, installs nothing.
# Package list and pitfalls: ../shared/reference/cpp-stack.md.
set -euo pipefail

PKGS=(
  # toolchain
  cmake ninja-build g++ pkg-config git ca-certificates
  # core libraries
  zlib1g-dev libdeflate-dev libzstd-dev libarchive-dev libssl-dev libjemalloc-dev
  nlohmann-json3-dev libcli11-dev libfmt-dev libspdlog-dev libtbb-dev libyaml-cpp-dev
  libeigen3-dev libnanoflann-dev libpugixml-dev
  # images
  libopencv-core-dev libopencv-imgproc-dev libturbojpeg0-dev libjpeg62-turbo-dev libpng-dev
  # training (LibTorch). libopenblas0-openmp keeps torch off the reference BLAS
  # (20-30x slower; cpp-stack.md "Verdict" item 1).
  libtorch-dev libopenblas0-openmp
  # 3D export for audits
  libassimp-dev
  # the libFuzzer targets (fuzz/, scripts/fuzz.sh): clang and its sanitizer/fuzzer runtimes
  clang-14 libclang-rt-14-dev
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev python3 python3-numpy python3-yaml
  # the PyTorch reference of the model parity tests and benchmarks (same 1.13 build as libtorch)
  python3-torch
  # the Python side of the training benchmark (scripts/bench/train.py: JPEG decode)
  python3-pil
  # c10d's Gloo backend headers for distributed training (training-reference.md §5)
  libgloo-dev
)

missing=()
for p in "${PKGS[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi

if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${#missing[@]} package(s): ${missing[*]}" >&2
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
else
  echo "setup: all ${#PKGS[@]} packages present" >&2
fi

# libtorch must resolve libblas.so.3 to OpenBLAS (OpenMP flavour), never the reference BLAS.
blas=$(readlink -f /usr/lib/x86_64-linux-gnu/libblas.so.3 || true)
if ! echo "$blas" | grep -q openblas-openmp; then
  $SUDO update-alternatives --set libblas.so.3-x86_64-linux-gnu \
    /usr/lib/x86_64-linux-gnu/openblas-openmp/libblas.so.3 >/dev/null
  $SUDO update-alternatives --set liblapack.so.3-x86_64-linux-gnu \
    /usr/lib/x86_64-linux-gnu/openblas-openmp/liblapack.so.3 >/dev/null
fi
echo "setup: ok (BLAS: $(readlink -f /usr/lib/x86_64-linux-gnu/libblas.so.3))" >&2
