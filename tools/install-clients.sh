#!/usr/bin/env bash
# Installs the real clients the tests check exported files against:
#   - Blender (Debian package `blender`) with python3-numpy, for its glTF importer;
#   - the Khronos glTF-Validator (npm `gltf-validator`) and three.js (npm
#     `three`, which plays walk cycles in Node) in tools/validator, with Node
#     and npm (Debian packages `nodejs`, `npm`) when they are missing;
#   - Chromium (Debian package `chromium`) and npm `playwright-core` in
#     tools/pad-browser, which drive the pad server's page for its browser
#     test (no browser download: playwright-core uses /usr/bin/chromium).
# Idempotent: does nothing that is already done. Needs no stdin.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"

# shellcheck source=tools/lib.sh
. "$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)/lib.sh"

# Blender uses the system Python (not any pyenv or venv on PATH), so ask dpkg.
have_numpy() {
    dpkg -s python3-numpy >/dev/null 2>&1
}

if ! command -v blender >/dev/null 2>&1 || ! have_numpy; then
    export DEBIAN_FRONTEND=noninteractive
    echo "install-clients: installing blender and python3-numpy with apt-get"
    sudo_if_needed apt-get update </dev/null
    sudo_if_needed apt-get install -y --no-install-recommends blender python3-numpy </dev/null
else
    echo "install-clients: blender and python3-numpy already installed"
fi

if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
    export DEBIAN_FRONTEND=noninteractive
    echo "install-clients: installing nodejs and npm with apt-get (for the glTF validator)"
    sudo_if_needed apt-get update </dev/null
    sudo_if_needed apt-get install -y --no-install-recommends nodejs npm </dev/null
else
    echo "install-clients: node and npm already installed"
fi

if [ ! -d "$here/validator/node_modules/gltf-validator" ] || [ ! -d "$here/validator/node_modules/three" ]; then
    echo "install-clients: installing the glTF validator and three.js in tools/validator"
    cd "$here/validator"
    if [ -f package-lock.json ]; then
        npm ci --no-audit --no-fund
    else
        npm install --no-audit --no-fund
    fi
else
    echo "install-clients: tools/validator/node_modules already installed"
fi

if ! command -v chromium >/dev/null 2>&1; then
    export DEBIAN_FRONTEND=noninteractive
    echo "install-clients: installing chromium with apt-get (for the pad-server browser test)"
    sudo_if_needed apt-get update </dev/null
    sudo_if_needed apt-get install -y --no-install-recommends chromium </dev/null
else
    echo "install-clients: chromium already installed"
fi

if [ ! -d "$here/pad-browser/node_modules/playwright-core" ]; then
    echo "install-clients: installing playwright-core in tools/pad-browser"
    (cd "$here/pad-browser" && npm ci --no-audit --no-fund)
else
    echo "install-clients: tools/pad-browser/node_modules already installed"
fi
