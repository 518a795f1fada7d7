#!/usr/bin/env bash
# Refreshes the viewer's vendored JavaScript (coordinator/web/assets/vendor/) from the npm
# registry: three.js (ES module build, OrbitControls) and urdf-loader, with their licence files.
# urdf-loader's mesh loaders (STL, Collada) are not vendored: the HOAP-1 URDF has boxes only, and
# the page maps those imports to a stub (assets/js/no-mesh-loader.js).
# Needs npm only here; building and running hoap-evo needs no Node.js.
# Usage: scripts/vendor_web.sh [THREE_VERSION] [URDF_LOADER_VERSION]
set -euo pipefail
cd "$(dirname "$0")/.."
three_version=${1:-0.187.0}
urdf_version=${2:-0.13.1}
dest=coordinator/web/assets/vendor
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
(cd "$tmp" && npm pack --silent "three@$three_version" "urdf-loader@$urdf_version" >/dev/null)
mkdir -p "$tmp/three" "$tmp/urdf"
tar -xzf "$tmp"/three-*.tgz -C "$tmp/three"
tar -xzf "$tmp"/urdf-loader-*.tgz -C "$tmp/urdf"
rm -rf "$dest"
mkdir -p "$dest/three" "$dest/urdf-loader"
t="$tmp/three/package"
cp "$t/LICENSE" "$dest/three/LICENSE"
cp "$t/build/three.module.js" "$dest/three/"
if [ -f "$t/build/three.core.js" ]; then cp "$t/build/three.core.js" "$dest/three/"; fi
cp "$t/examples/jsm/controls/OrbitControls.js" "$dest/three/"
u="$tmp/urdf/package"
if [ -f "$u/LICENSE" ]; then
  cp "$u/LICENSE" "$dest/urdf-loader/LICENSE"
else
  # The npm package ships no LICENSE file; its package.json says Apache-2.0, and the upstream
  # repository's LICENSE is the Apache License 2.0 text with the notice below.
  grep -q '"license": "Apache-2.0"' "$u/package.json"
  {
    echo "urdf-loader (https://github.com/gkjohnson/urdf-loaders), licensed Apache-2.0 (package.json)."
    echo "Upstream notice: Copyright 2019 California Institute of Technology"
    echo
    cat /usr/share/common-licenses/Apache-2.0
  } > "$dest/urdf-loader/LICENSE"
fi
cp "$u/src/URDFLoader.js" "$u/src/URDFClasses.js" "$dest/urdf-loader/"
cat > "$dest/VERSIONS" <<END
three $three_version (npm, MIT): build/three.module.js, build/three.core.js, examples/jsm/controls/OrbitControls.js
urdf-loader $urdf_version (npm, Apache-2.0): src/URDFLoader.js, src/URDFClasses.js
Refreshed by scripts/vendor_web.sh; the files are unmodified.
END
echo "vendored three $three_version and urdf-loader $urdf_version into $dest"
