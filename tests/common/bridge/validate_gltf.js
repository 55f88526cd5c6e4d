// SPDX-License-Identifier: MIT
// node validate_gltf.js NODE_MODULES_PARENT FILE: the Khronos glTF validator's report on FILE as
// one JSON line {"errors", "warnings", "infos", "messages"}; exit 0 when it ran.
const validator = require(process.argv[2] + '/node_modules/gltf-validator');
const fs = require('fs');
const bytes = new Uint8Array(fs.readFileSync(process.argv[3]));
validator.validateBytes(bytes)
    .then((r) => {
      console.log(JSON.stringify({
        errors: r.issues.numErrors,
        warnings: r.issues.numWarnings,
        infos: r.issues.numInfos,
        messages: r.issues.messages,
      }));
    })
    .catch((e) => {
      console.error(e);
      process.exit(1);
    });
