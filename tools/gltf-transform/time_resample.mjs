// The time of gltf-transform's resample transform alone: what the CLI's `resample` command
// runs (@gltf-transform/functions' resample with keyframe-resample's WebAssembly), without
// node's start and the file's reading and writing. bench/simplify.py runs it beside the CLI.
// Usage: node time_resample.mjs FILE TOLERANCE [REPEATS]
// Prints one JSON line: {"seconds": the best of REPEATS (default 5) runs, each on a fresh read}
import { NodeIO } from "@gltf-transform/core";
import { ALL_EXTENSIONS } from "@gltf-transform/extensions";
import { resample } from "@gltf-transform/functions";
import { ready, resample as resampleWASM } from "keyframe-resample";

const [file, tolerance, repeats = "5"] = process.argv.slice(2);
if (!file || !Number.isFinite(Number(tolerance))) {
  console.error("usage: node time_resample.mjs FILE TOLERANCE [REPEATS]");
  process.exit(2);
}
const io = new NodeIO().registerExtensions(ALL_EXTENSIONS);
let best = Infinity;
for (let i = 0; i < Number(repeats); i++) {
  const doc = await io.read(file);
  const t0 = performance.now();
  await doc.transform(resample({ ready, resample: resampleWASM, tolerance: Number(tolerance) }));
  best = Math.min(best, (performance.now() - t0) / 1000);
}
console.log(JSON.stringify({ seconds: best, repeats: Number(repeats) }));
