// Runs the Khronos glTF validator on one file and prints a one-line JSON summary.
// usage: node validate_gltf.js <node_modules folder> <model.glb>
const fs = require('fs');
const path = require('path');
const validator = require(path.join(process.argv[2], 'gltf-validator'));
const bytes = new Uint8Array(fs.readFileSync(process.argv[3]));
validator.validateBytes(bytes, { maxIssues: 200 }).then((r) => {
  const severity = ['error', 'warning', 'info', 'hint'];
  console.log(JSON.stringify({
    errors: r.issues.numErrors,
    warnings: r.issues.numWarnings,
    infos: r.issues.numInfos,
    hints: r.issues.numHints,
    messages: r.issues.messages.map((m) => `${severity[m.severity]} ${m.code} ${m.pointer || ''}: ${m.message}`),
  }));
}).catch((e) => {
  console.error('validation failed: ' + e);
  process.exit(3);
});
