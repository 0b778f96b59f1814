#!/usr/bin/env bash
# Puts MuJoCo 3.17.0's shared library into .mujoco/lib (or the folder given as $1), taken from
# the PyPI wheel `mujoco==3.17.0`, which carries mujoco/libmujoco.so.3.17.0. Needs python3 with
# pip. Does nothing when the library is already there. The folder is git-ignored.
set -euo pipefail

version=3.17.0
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
dest="${1:-$root/.mujoco/lib}"
lib="libmujoco.so.$version"

if [ -f "$dest/$lib" ] && [ -e "$dest/libmujoco.so" ]; then
  exit 0
fi

python="$(command -v python3 || command -v python || true)"
if [ -z "$python" ]; then
  echo "fetch-mujoco: python3 with pip is needed to download the mujoco==$version wheel" >&2
  exit 1
fi

tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
echo "fetch-mujoco: downloading the mujoco==$version wheel from PyPI" >&2
"$python" -m pip download --no-deps --only-binary=:all: --disable-pip-version-check -q \
  "mujoco==$version" -d "$tmp"
wheel="$(ls "$tmp"/mujoco-"$version"-*.whl | head -n 1)"

# Extract the one member we need (no unzip needed), then move it into place atomically.
mkdir -p "$dest"
"$python" - "$wheel" "mujoco/$lib" "$dest/.$lib.partial" <<'PY'
import shutil, sys, zipfile
wheel, member, out = sys.argv[1:]
with zipfile.ZipFile(wheel) as z, z.open(member) as src, open(out, "wb") as dst:
    shutil.copyfileobj(src, dst)
PY
chmod 755 "$dest/.$lib.partial"
mv -f "$dest/.$lib.partial" "$dest/$lib"
ln -sfn "$lib" "$dest/libmujoco.so"
echo "fetch-mujoco: MuJoCo $version is in $dest" >&2
