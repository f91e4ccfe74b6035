// SPDX-License-Identifier: MIT
// node check_plod_mutants.mjs DIR
// The viewer's JavaScript .plod reader (tools/viewer/src/plod.js) on corrupted streams whose
// checksums and frames are valid (tests/fuzz/make_plod_mutants.cpp wrote them to DIR with the C++
// decoder's verdicts): it must never throw anything but a PlodError, and must accept, refuse and
// call complete exactly the streams the C++ decoder does. Exit code 0 and "agree" when all hold.
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { parsePlod, PlodError } from '../../tools/viewer/src/plod.js';

const dir = process.argv[2];
if (!dir) {
  console.error('usage: node check_plod_mutants.mjs DIR');
  process.exit(2);
}
const lines = readFileSync(join(dir, 'verdicts.txt'), 'utf8').trim().split('\n');
let failures = 0, refused = 0;
for (const line of lines) {
  const [name, accepted, complete] = line.split(' ');
  let jsAccepted = true, jsComplete = false;
  try {
    jsComplete = parsePlod(readFileSync(join(dir, name))).complete;
  } catch (e) {
    jsAccepted = false;
    if (!(e instanceof PlodError)) {
      console.error(`FAIL: ${name}: ${e.constructor.name}: ${e.message}`);
      ++failures;
    }
  }
  refused += jsAccepted ? 0 : 1;
  if ((accepted === '1') !== jsAccepted || (complete === '1') !== jsComplete) {
    console.error(`FAIL: ${name}: C++ accepted ${accepted} complete ${complete}, JavaScript accepted ${jsAccepted} complete ${jsComplete}`);
    ++failures;
  }
}
if (failures === 0) console.log(`${lines.length} mutants (${refused} refused): the JavaScript reader and the C++ decoder agree`);
process.exit(failures ? 1 : 0);
