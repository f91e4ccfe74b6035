// SPDX-License-Identifier: MIT
// Runs the Khronos glTF-Validator (npm gltf-validator) on glTF files and fails on any error.
//
//   node validate.mjs FILE.glb|FILE.gltf ...
//
// Prints one line per file (errors, warnings, infos, hints, the extensions it used) and every
// error with its code, message and JSON pointer. Exit code: 0 when no file has an error, 1
// otherwise, 2 on bad usage or a file that cannot be read. External resources are read from the
// file's folder only.
import { readFile } from 'node:fs/promises';
import path from 'node:path';
import validator from 'gltf-validator';

const files = process.argv.slice(2);
if (files.length === 0) {
  console.error('usage: node validate.mjs FILE.glb|FILE.gltf ...');
  process.exit(2);
}

let failed = false;
for (const file of files) {
  let bytes;
  try {
    bytes = new Uint8Array(await readFile(file));
  } catch (e) {
    console.error(`${file}: cannot read (${e.message})`);
    process.exit(2);
  }
  const folder = path.dirname(path.resolve(file));
  const report = await validator.validateBytes(bytes, {
    uri: path.basename(file),
    maxIssues: 1000,
    externalResourceFunction: async (uri) => {
      const target = path.resolve(folder, decodeURIComponent(uri));
      if (!target.startsWith(folder + path.sep)) throw new Error(`${uri} is outside the file's folder`);
      return new Uint8Array(await readFile(target));
    },
  });
  const i = report.issues;
  const extensions = (report.info && report.info.extensionsUsed) || [];
  console.log(`${file}: ${i.numErrors} errors, ${i.numWarnings} warnings, ${i.numInfos} infos, ${i.numHints} hints` +
              (extensions.length ? `; extensions ${extensions.join(', ')}` : ''));
  for (const m of i.messages) {
    if (m.severity === 0) console.log(`  error ${m.code}: ${m.message} (${m.pointer || m.offset || ''})`);
    else if (m.severity === 1) console.log(`  warning ${m.code}: ${m.message} (${m.pointer || m.offset || ''})`);
  }
  if (i.numErrors > 0) failed = true;
}
process.exit(failed ? 1 : 0);
