// Validate glTF / GLB files with the Khronos glTF-Validator (the pinned npm package).
// Usage: node validate.js FILE...   Prints one JSON line per file:
//   {"file": ..., "numErrors": n, "numWarnings": n, "errors": [{code, message, pointer}]}
// External resources (buffers, images) are read relative to each file.
"use strict";
const fs = require("fs");
const path = require("path");
const validator = require("gltf-validator");

async function one(file) {
  const bytes = new Uint8Array(fs.readFileSync(file));
  const dir = path.dirname(file);
  const report = await validator.validateBytes(bytes, {
    uri: path.basename(file),
    maxIssues: 0,
    externalResourceFunction: (uri) =>
      new Promise((resolve, reject) => {
        fs.readFile(path.join(dir, decodeURIComponent(uri)), (err, data) =>
          err ? reject(err.toString()) : resolve(new Uint8Array(data)));
      }),
  });
  const issues = report.issues;
  const errors = issues.messages
    .filter((m) => m.severity === 0)
    .map((m) => ({ code: m.code, message: m.message, pointer: m.pointer }));
  return { file, numErrors: issues.numErrors, numWarnings: issues.numWarnings, errors };
}

(async () => {
  let failed = 0;
  for (const f of process.argv.slice(2)) {
    try {
      console.log(JSON.stringify(await one(f)));
    } catch (e) {
      failed = 1;
      console.log(JSON.stringify({ file: f, numErrors: -1, fatal: String(e) }));
    }
  }
  process.exit(failed);
})();
