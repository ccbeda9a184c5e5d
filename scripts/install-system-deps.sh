#!/usr/bin/env bash
# System packages mpcgen needs beyond Python: a C compiler, make, valgrind (memcheck in
# the tests), cmocka (the C unit-test framework of tests/c) and an offscreen GL for
# MuJoCo videos; clang + libFuzzer (the fuzz targets), cmake (the generated folders'
# CMakeLists.txt), the Arm bare-metal toolchain and QEMU (the Cortex-M builds and the
# emulated-board runs). Installs only what is missing; needs root (or sudo) for apt-get.
# Safe to run repeatedly.
set -euo pipefail
need=()
command -v cc >/dev/null 2>&1 || need+=(gcc)
command -v make >/dev/null 2>&1 || need+=(make)
command -v valgrind >/dev/null 2>&1 || need+=(valgrind)
[ -e /usr/include/cmocka.h ] || need+=(libcmocka-dev)
[ -e /usr/lib/x86_64-linux-gnu/libOSMesa.so.8 ] || [ -e /usr/lib/aarch64-linux-gnu/libOSMesa.so.8 ] || need+=(libosmesa6)
command -v clang >/dev/null 2>&1 || need+=(clang)
[ -e /usr/lib/llvm-14/lib/libFuzzer.a ] || need+=(libfuzzer-14-dev)
# -fsanitize=fuzzer links clang's own runtime, which is a separate package
ls /usr/lib/llvm-14/lib/clang/*/lib/linux/libclang_rt.fuzzer-x86_64.a >/dev/null 2>&1 || need+=(libclang-rt-14-dev)
command -v cmake >/dev/null 2>&1 || need+=(cmake)
command -v arm-none-eabi-gcc >/dev/null 2>&1 || need+=(gcc-arm-none-eabi libnewlib-arm-none-eabi)
command -v qemu-system-arm >/dev/null 2>&1 || need+=(qemu-system-arm)
python3 -c 'import venv, ensurepip' >/dev/null 2>&1 || need+=(python3-venv)
if [ ${#need[@]} -eq 0 ]; then
  echo "system dependencies: all present"
  exit 0
fi
echo "system dependencies: installing ${need[*]}"
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${need[@]}"
