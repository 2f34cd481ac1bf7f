#!/usr/bin/env bash
# Installs what `make cross-test` needs, idempotently: for each Rust target named in the
# arguments (default: aarch64-unknown-linux-gnu s390x-unknown-linux-gnu), Debian's cross
# linker (gcc-TRIPLE with its C library, libc6-dev-ARCH-cross), qemu-user to run the
# foreign test binaries, and the Rust target itself (rustup). Does nothing for what is
# already there; apt-get runs only when a package is missing.
set -euo pipefail
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  targets=(aarch64-unknown-linux-gnu s390x-unknown-linux-gnu)
fi

packages=()
for t in "${targets[@]}"; do
  case "$t" in
    aarch64-unknown-linux-gnu) gnu=aarch64-linux-gnu deb=arm64 qemu=qemu-aarch64 ;;
    s390x-unknown-linux-gnu) gnu=s390x-linux-gnu deb=s390x qemu=qemu-s390x ;;
    *) echo "setup-cross: no recipe for target $t" >&2; exit 1 ;;
  esac
  if ! command -v "$gnu-gcc" >/dev/null 2>&1 || [ ! -e "/usr/$gnu/lib/libc.so" ]; then
    packages+=("gcc-$gnu" "libc6-dev-$deb-cross")
  fi
  if ! command -v "$qemu" >/dev/null 2>&1; then
    packages+=(qemu-user)
  fi
done

if [ ${#packages[@]} -gt 0 ]; then
  if ! command -v apt-get >/dev/null 2>&1; then
    echo "setup-cross: apt-get not found; install by hand: ${packages[*]}" >&2
    exit 1
  fi
  SUDO=""
  if [ "$(id -u)" != 0 ]; then SUDO="sudo"; fi
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update
  # The package list may name qemu-user once per target: sort -u.
  mapfile -t packages < <(printf '%s\n' "${packages[@]}" | sort -u)
  $SUDO apt-get install -y --no-install-recommends "${packages[@]}"
fi

if command -v rustup >/dev/null 2>&1; then
  installed=$(rustup target list --installed)
  for t in "${targets[@]}"; do
    if ! grep -qx "$t" <<<"$installed"; then
      rustup target add "$t"
    fi
  done
else
  for t in "${targets[@]}"; do
    if [ ! -d "$(rustc --print sysroot)/lib/rustlib/$t" ]; then
      echo "setup-cross: rustup not found; install the $t target by hand" >&2
      exit 1
    fi
  done
fi
