#!/usr/bin/env bash
# Regenerates the meshopt-compressed fixtures of tests/test_io_meshopt.py from the Khronos
# sample RiggedFigure.glb (CC-BY 4.0 © Cesium, ../khronos/) with the pinned tools:
# gltfpack 1.3.0 (tools/gltfpack) and @gltf-transform/cli 4.5.1 (tools/gltf-transform), each
# installed by `npm ci` in its folder. Run once; the outputs are committed.
set -euo pipefail
cd "$(dirname "$0")"
root=../../../..
src=../khronos/RiggedFigure.glb
for t in gltfpack gltf-transform; do
  [ -d "$root/tools/$t/node_modules" ] || (cd "$root/tools/$t" && npm ci --no-audit --no-fund)
done
pack="node $root/tools/gltfpack/node_modules/gltfpack/cli.js"
# -c: EXT_meshopt_compression, required (a fallback buffer without data); -kn: keep the named
# nodes (the joints); -cf: compressed with a fallback buffer holding the plain data (the
# extension used, not required); -ce khr: KHR_meshopt_compression
$pack -i "$src" -o RiggedFigure.gltfpack.glb -c -kn
$pack -i "$src" -o RiggedFigure.gltfpack-fallback.glb -cf -kn
$pack -i "$src" -o RiggedFigure.gltfpack-khr.glb -c -kn -ce khr
node "$root/tools/gltf-transform/node_modules/@gltf-transform/cli/bin/cli.js" \
  meshopt "$src" RiggedFigure.gltf-transform.glb
ls -l ./*.glb
