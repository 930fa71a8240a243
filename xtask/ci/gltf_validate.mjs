// Validate glTF files with the Khronos glTF-Validator (npm `gltf-validator`): prints one JSON
// line per file (errors, warnings, infos, hints and the messages) and exits 1 if any file has
// an error or a warning. Usage: node gltf_validate.mjs FILE.glb [FILE.glb …]
// (run from a folder where `npm install gltf-validator` was done, or with NODE_PATH set).
import fs from 'fs';
import { createRequire } from 'module';
const require = createRequire(process.cwd() + '/');
const validator = require('gltf-validator');

let failed = false;
for (const path of process.argv.slice(2)) {
    const data = new Uint8Array(fs.readFileSync(path));
    const report = await validator.validateBytes(data, { uri: path, maxIssues: 100 });
    const i = report.issues;
    console.log(JSON.stringify({
        file: path,
        errors: i.numErrors,
        warnings: i.numWarnings,
        infos: i.numInfos,
        hints: i.numHints,
        messages: i.messages.map((m) => `${m.code} ${m.message} ${m.pointer || ''}`),
    }));
    if (i.numErrors > 0 || i.numWarnings > 0) {
        failed = true;
    }
}
process.exit(failed ? 1 : 0);
