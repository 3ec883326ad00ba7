// SPDX-License-Identifier: MIT
// Every kind of .glb vmp writes (convert on the bundled walk, rectify, sample, interpolate, capture)
// passes the Khronos glTF validator (npm gltf-validator) with no errors and no warnings, and opens in
// three.js's own GLTFLoader (gltf_in_three.mjs, in headless Chromium) with the motion's frame count,
// duration and SMPL's joint hierarchy.
//   node validate_gltf.mjs --vmp VMP_BINARY --out WORK_DIR
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import validator from 'gltf-validator';
import { checkInThree } from './gltf_in_three.mjs';
import { WALK, makeMotions, parseArgs, run } from './vmp_outputs.mjs';

// "... N frames at F fps" / "N motions of N frames at F fps" in a vmp command's report.
function framesAndRate(stdout) {
  const m = /(\d+) frames at ([\d.]+) fps/.exec(stdout);
  if (!m) throw new Error(`no frame count in: ${stdout}`);
  return { frames: Number(m[1]), fps: Number(m[2]) };
}

const args = parseArgs(process.argv.slice(2));
const motions = makeMotions(args.vmp, args.out, ['--gltf']);
const walkGlb = join(args.out, 'walk.glb');
const walk = framesAndRate(run(args.vmp, ['convert', WALK, '-o', join(args.out, 'walk.npz'), '--gltf', walkGlb]));
const samples = framesAndRate(run(args.vmp, ['sample', '-n', '2', '--frames', '40', '-o', join(args.out, 'samples'), '--gltf', '-q']));
const steps = framesAndRate(run(args.vmp, ['interpolate', WALK, motions.noisy, '--steps', '3', '-o', join(args.out, 'steps'), '--gltf', '-q']));
const captured = JSON.parse(readFileSync(join(motions.captureDir, 'motion.json'), 'utf8'));
const files = [{ path: walkGlb, ...walk }, { path: motions.rectifiedGlb, ...walk },
               { path: join(motions.captureDir, 'motion.glb'), frames: captured.frames, fps: captured.fps },
               { path: join(args.out, 'samples', 'sample_000.glb'), ...samples },
               { path: join(args.out, 'samples', 'sample_001.glb'), ...samples },
               { path: join(args.out, 'steps', 'step_000.glb'), ...steps },
               { path: join(args.out, 'steps', 'step_002.glb'), ...steps }];

let failed = 0;
for (const { path: file } of files) {
  const report = await validator.validateBytes(new Uint8Array(readFileSync(file)), { maxIssues: 100 });
  const { numErrors, numWarnings, numInfos, numHints } = report.issues;
  const info = report.info || {};
  console.log(`${file}: ${numErrors} errors, ${numWarnings} warnings, ${numInfos} infos, ${numHints} hints; ` +
              `${info.animationCount} animation, ${info.totalVertexCount} vertices, ${info.totalTriangleCount} triangles`);
  for (const m of report.issues.messages) {
    if (m.severity <= 1) console.log(`  ${m.severity === 0 ? 'ERROR' : 'WARNING'} ${m.code} at ${m.pointer}: ${m.message}`);
  }
  if (numErrors > 0 || numWarnings > 0) ++failed;
  if (info.animationCount !== 1) { console.log('  FAILED: expected one animation'); ++failed; }
}
// The validator must see a broken file as broken, or the zeros above prove nothing: the walk's file
// cut short by 100 bytes (its binary chunk no longer as long as the header says).
const whole = readFileSync(walkGlb);
const cut = await validator.validateBytes(new Uint8Array(whole.subarray(0, whole.length - 100)));
console.log(`the walk cut short: ${cut.issues.numErrors} errors (must be some)`);
if (cut.issues.numErrors === 0) ++failed;

const inThree = await checkInThree(files, args.out);
failed += inThree.length;
if (failed) {
  console.log(`FAILED: ${failed} problem(s) in ${files.length} files`);
  process.exit(1);
}
console.log(`all ${files.length} glTF files valid (gltf-validator ${validator.version()}) and right in three.js's GLTFLoader`);
