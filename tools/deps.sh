#!/bin/sh
# Installs what marie needs to build, test and run, from Debian 12's packages.
# clang, libclang-rt-14-dev (libFuzzer and clang's sanitizer runtimes) and
# llvm (llvm-symbolizer, for the stacks of a crash) build and run the fuzz
# targets (docs/fuzzing.md).
set -eu
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends \
    build-essential cmake pkg-config \
    libode-dev libembree-dev \
    libosmesa6-dev libegl1-mesa-dev libgl-dev libglu1-mesa-dev libgl1-mesa-dri \
    libpng-dev libcairo2-dev fonts-dejavu-core \
    libfyaml-dev libjansson-dev libcmocka-dev \
    valgrind \
    clang libclang-rt-14-dev llvm
