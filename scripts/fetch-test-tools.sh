#!/usr/bin/env bash
# Puts what the Foxglove tests and examples/read_log.py need into .tools (git-ignored):
# - .tools/python: the Python packages mcap, mcap-protobuf-support, jsonschema, numpy and
#   matplotlib (pip --target; use it as PYTHONPATH);
# - .tools/node_modules/@foxglove/schemas: Foxglove's official JSON schemas (npm);
# - .tools/bin/ffmpeg: a static ffmpeg (with libx264) from the PyPI wheel imageio-ffmpeg, for
#   `wbc play --record x.mp4` and the video tests; the Makefile points WBC_FFMPEG at it. No
#   system ffmpeg (apt) is needed.
# Needs python3 with pip, and node with npm. Does nothing when they are already there.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
dest="$root/.tools"
stamp="$dest/.complete-2"
if [ -f "$stamp" ]; then
  exit 0
fi
for tool in python3 node npm; do
  command -v "$tool" >/dev/null || { echo "fetch-test-tools: $tool is needed" >&2; exit 1; }
done
mkdir -p "$dest"
echo "fetch-test-tools: Python packages into $dest/python" >&2
python3 -m pip install --disable-pip-version-check --no-warn-script-location -q \
  --upgrade --target "$dest/python" \
  "mcap==1.6.0" "mcap-protobuf-support==0.6.0" "protobuf>=5,<8" "jsonschema==4.26.0" \
  "numpy>=2,<3" "matplotlib>=3.8,<4"
echo "fetch-test-tools: @foxglove/schemas into $dest/node_modules" >&2
npm install --silent --no-audit --no-fund --no-save --prefix "$dest" "@foxglove/schemas@2.1.0"
ffmpeg_version=0.8.2
echo "fetch-test-tools: ffmpeg (imageio-ffmpeg==$ffmpeg_version) into $dest/bin" >&2
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
python3 -m pip download --no-deps --only-binary=:all: --disable-pip-version-check -q \
  "imageio-ffmpeg==$ffmpeg_version" -d "$tmp"
mkdir -p "$dest/bin"
python3 - "$tmp" "$dest/bin/.ffmpeg.partial" <<'PY'
import glob, shutil, sys, zipfile
tmp, out = sys.argv[1:]
wheel = glob.glob(f"{tmp}/imageio_ffmpeg-*.whl")[0]
with zipfile.ZipFile(wheel) as z:
    member = next(n for n in z.namelist() if n.startswith("imageio_ffmpeg/binaries/ffmpeg-"))
    with z.open(member) as src, open(out, "wb") as dst:
        shutil.copyfileobj(src, dst)
PY
chmod 755 "$dest/bin/.ffmpeg.partial"
mv -f "$dest/bin/.ffmpeg.partial" "$dest/bin/ffmpeg"
"$dest/bin/ffmpeg" -hide_banner -version > /dev/null
touch "$stamp"
