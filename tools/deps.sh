#!/bin/sh
# Installs what marie needs to build, test and run, from Debian 12's packages.
# clang, libclang-rt-14-dev (libFuzzer and clang's sanitizer runtimes) and
# llvm (llvm-symbolizer, for the stacks of a crash) build and run the fuzz
# targets (docs/fuzzing.md). libzmq and jansson carry the protocol of
# `marie serve`; python3-zmq, python3-numpy, python3-setuptools and
# python3-pip build and run the Python client (python/) with no network
# beyond Debian's (python3-mypy checks its types); libedit is the line
# editor of `marie repl`; libdeflate
# compresses frames; GNU parallel runs sweeps in the suite; nettle hashes
# a run's input files (SHA-256, summary.json). tools/slurm-one-node.sh
# installs Slurm itself.
set -eu
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends \
    build-essential cmake pkg-config \
    libode-dev libembree-dev \
    libosmesa6-dev libegl1-mesa-dev libgl-dev libglu1-mesa-dev libgl1-mesa-dri \
    libpng-dev libcairo2-dev fonts-dejavu-core \
    libfyaml-dev libjansson-dev libcmocka-dev nettle-dev \
    valgrind \
    clang libclang-rt-14-dev llvm \
    libzmq3-dev libedit-dev libdeflate-dev \
    python3 python3-zmq python3-numpy python3-setuptools python3-pip python3-wheel python3-mypy \
    parallel
