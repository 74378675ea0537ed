#!/usr/bin/env bash
# Smoke test of the real editor window: runs `fingerwalk` (the README's run
# command) under Xvfb with Mesa's software OpenGL. The editor replays a
# scripted finger-walk as touch events on its pad, records the take, waits
# for the synthesis, saves a screenshot and quits
# (FINGERWALK_SMOKE_SCREENSHOT). This script then checks that the viewport
# and the timeline drew something (several colours; the foot colours in the
# timeline), not a blank or error screen.
#
#   tools/editor-smoke.sh [SCREENSHOT.png]     (default target/editor-smoke.png)
#
# Installs (idempotently, apt) xvfb, xauth, Mesa and the X libraries winit
# loads. Builds the debug binary unless FINGERWALK_BIN points at one.
# Frame times are printed (FINGERWALK_STATS=1).
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
shot="${1:-$root/target/editor-smoke.png}"
mkdir -p "$(dirname "$shot")"
rm -f "$shot"

# shellcheck source=tools/lib.sh
. "$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)/lib.sh"

packages=(xvfb xauth libgl1 libegl1 libgl1-mesa-dri libglx-mesa0 libxkbcommon-x11-0 libxcursor1 libxrandr2 libxi6 libx11-xcb1)
missing=()
for p in "${packages[@]}"; do
    dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p")
done
if [ "${#missing[@]}" -gt 0 ]; then
    export DEBIAN_FRONTEND=noninteractive
    echo "editor-smoke: installing ${missing[*]} with apt-get"
    sudo_if_needed apt-get update </dev/null
    sudo_if_needed apt-get install -y --no-install-recommends "${missing[@]}" </dev/null
fi

bin="${FINGERWALK_BIN:-}"
if [ -z "$bin" ]; then
    (cd "$root" && cargo build -p fingerwalk --bin fingerwalk)
    bin="${CARGO_TARGET_DIR:-$root/target}/debug/fingerwalk"
fi

# A fresh data folder: no remembered window state, no recovery prompt.
data="$(mktemp -d)"
trap 'rm -rf "$data"' EXIT

echo "editor-smoke: running $bin under xvfb-run"
(
    cd "$root"
    XDG_DATA_HOME="$data" \
    LIBGL_ALWAYS_SOFTWARE=1 \
    FINGERWALK_STATS=1 \
    FINGERWALK_SMOKE_SCREENSHOT="$shot" \
    timeout 600 xvfb-run -a -s "-screen 0 1600x1000x24" "$bin"
)

if [ ! -s "$shot" ]; then
    echo "editor-smoke: FAILED: no screenshot at $shot" >&2
    exit 1
fi

# Check the picture with the Python standard library only (zlib PNG decode).
python3 - "$shot" <<'PY'
import struct, sys, zlib

path = sys.argv[1]
data = open(path, "rb").read()
assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
pos, idat, w = 8, b"", None
while pos < len(data):
    n, kind = struct.unpack(">I4s", data[pos:pos + 8])
    body = data[pos + 8:pos + 8 + n]
    if kind == b"IHDR":
        w, h, depth, ctype, _, _, interlace = struct.unpack(">IIBBBBB", body)
        assert depth == 8 and ctype in (2, 6) and interlace == 0, "unexpected PNG format"
        bpp = 4 if ctype == 6 else 3
    elif kind == b"IDAT":
        idat += body
    pos += 12 + n
raw = zlib.decompress(idat)
stride = w * bpp
rows, prev, i = [], bytearray(stride), 0
for _ in range(h):
    f = raw[i]; line = bytearray(raw[i + 1:i + 1 + stride]); i += 1 + stride
    for x in range(stride):
        a = line[x - bpp] if x >= bpp else 0
        b = prev[x]
        c = prev[x - bpp] if x >= bpp else 0
        if f == 1: line[x] = (line[x] + a) & 255
        elif f == 2: line[x] = (line[x] + b) & 255
        elif f == 3: line[x] = (line[x] + (a + b) // 2) & 255
        elif f == 4:
            p = a + b - c; pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
            line[x] = (line[x] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
    rows.append(bytes(line)); prev = line

def region(x0, x1, y0, y1):
    colours, green, red = {}, 0, 0
    for y in range(int(y0 * h), int(y1 * h)):
        r = rows[y]
        for x in range(int(x0 * w), int(x1 * w), 2):
            px = r[x * bpp:x * bpp + 3]
            q = (px[0] >> 3, px[1] >> 3, px[2] >> 3)
            colours[q] = colours.get(q, 0) + 1
            if px[1] > 150 and px[0] < 120 and px[2] < 140: green += 1
            if px[0] > 180 and px[1] < 110 and px[2] < 110: red += 1
    top = max(colours.values()) / max(1, sum(colours.values()))
    return len(colours), top, green, red

vc, vtop, _, _ = region(0.30, 0.78, 0.12, 0.62)
tc, ttop, tg, tr = region(0.25, 0.98, 0.72, 0.95)
print(f"editor-smoke: {w}x{h}; viewport {vc} colours (largest {vtop:.0%}); "
      f"timeline {tc} colours, {tg} green and {tr} red samples")
ok = vc >= 40 and vtop < 0.9 and tc >= 8 and tg > 20 and tr > 20
if not ok:
    print("editor-smoke: FAILED: the viewport or the timeline looks blank", file=sys.stderr)
    sys.exit(1)
print("editor-smoke: OK")
PY
