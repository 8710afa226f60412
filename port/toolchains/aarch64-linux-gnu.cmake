# Cross-compilation for 64-bit ARM Linux (the RT box) with Debian's g++-aarch64-linux-gnu;
# tests run under qemu-aarch64 (Debian qemu-user) through CMAKE_CROSSCOMPILING_EMULATOR, so
# ctest works unchanged:
#   cmake -S . -B build-aarch64 --toolchain port/toolchains/aarch64-linux-gnu.cmake \
#         -DHITFLUX_BUILD_CODEGEN=OFF -DHITFLUX_BUILD_SIM=OFF -DHITFLUX_BUILD_BENCHMARKS=OFF \
#         -DHITFLUX_TEST_REFERENCES=OFF
# (.ci/cross-aarch64 does this, builds and runs ctest.) An install of that build carries this file
# as share/hitflux/toolchains/aarch64-linux-gnu.cmake, for projects that use it (docs/new-robot.md).
#
# Libraries come from the target sysroot only (/usr/aarch64-linux-gnu). Eigen and doctest are
# header-only, and Debian installs them for the host only: Eigen's package is used as it is
# (its include directory /usr/include/eigen3 holds nothing else), doctest's through
# header-only/doctestConfig.cmake, because its own config exports the host's whole /usr/include.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)

set(HITFLUX_CROSS_TRIPLE aarch64-linux-gnu)
set(HITFLUX_CROSS_SYSROOT /usr/${HITFLUX_CROSS_TRIPLE})
set(CMAKE_C_COMPILER ${HITFLUX_CROSS_TRIPLE}-gcc)
set(CMAKE_CXX_COMPILER ${HITFLUX_CROSS_TRIPLE}-g++)

# GCC contracts a * b + c into fused multiply-adds by default on aarch64 (never on baseline
# x86-64). Off, the arithmetic rounds as in the x86-64 build the tests' tolerances were set on:
# with contraction, the fourth-order difference check of dLambda/dq on testarm6 reached a worst
# relative error of 1.18e-6 (3.0e-7 on x86-64, bound 1e-6).
set(CMAKE_C_FLAGS_INIT -ffp-contract=off)
set(CMAKE_CXX_FLAGS_INIT -ffp-contract=off)

set(CMAKE_FIND_ROOT_PATH ${HITFLUX_CROSS_SYSROOT})
# Packages built with this file and installed outside the sysroot, e.g. hitflux for the RT box:
# -DHITFLUX_AARCH64_PREFIX=dir[;dir...] (or the environment variable of that name). The find root
# rules below search the sysroot only, which would hide such a prefix even when it is in
# CMAKE_PREFIX_PATH; each of these directories becomes a find root and a package prefix.
if(NOT DEFINED HITFLUX_AARCH64_PREFIX AND DEFINED ENV{HITFLUX_AARCH64_PREFIX})
  set(HITFLUX_AARCH64_PREFIX "$ENV{HITFLUX_AARCH64_PREFIX}")
endif()
if(HITFLUX_AARCH64_PREFIX)
  list(APPEND CMAKE_FIND_ROOT_PATH ${HITFLUX_AARCH64_PREFIX})
  list(APPEND CMAKE_PREFIX_PATH ${HITFLUX_AARCH64_PREFIX})
endif()
list(APPEND CMAKE_TRY_COMPILE_PLATFORM_VARIABLES HITFLUX_AARCH64_PREFIX)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)

# Explicit package directories are used as given (not re-rooted).
set(Eigen3_DIR /usr/share/eigen3/cmake CACHE PATH "Eigen3Config.cmake (host, header-only)")
set(doctest_DIR ${CMAKE_CURRENT_LIST_DIR}/header-only CACHE PATH
    "doctestConfig.cmake for the cross build (host headers, header-only)")

set(CMAKE_CROSSCOMPILING_EMULATOR qemu-aarch64 -L ${HITFLUX_CROSS_SYSROOT})
