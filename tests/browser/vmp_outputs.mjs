// SPDX-License-Identifier: MIT
// The motions the Node.js tests look at, made with the real `vmp` command: the bundled walk, a noisy
// copy of it (vmp/reference/noisy_motion.py), that copy rectified by the shipped prior, and a capture
// of a short rendered clip of the walk (random-init tiny model: the motion is not meaningful, the
// files are real). Each step's command is printed, so a failure shows how to reproduce it.
import { execFileSync } from 'node:child_process';
import { mkdirSync, rmSync } from 'node:fs';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

export const SOURCE = resolve(dirname(fileURLToPath(import.meta.url)), '..', '..');
export const WALK = join(SOURCE, 'vmp', 'data', 'walk_131_01.npz');

export function run(command, args) {
  console.log('$ ' + [command, ...args].join(' '));
  try {
    return execFileSync(command, args, { encoding: 'utf8', stdio: ['ignore', 'pipe', 'pipe'] });
  } catch (e) {
    throw new Error(`${command} ${args.join(' ')} failed (${e.status}):\n${e.stdout}\n${e.stderr}`);
  }
}

// Arguments: --vmp BINARY --out DIR (both required).
export function parseArgs(argv) {
  const a = {};
  for (let i = 0; i < argv.length; i += 2) a[argv[i].replace(/^--/, '')] = argv[i + 1];
  if (!a.vmp || !a.out) throw new Error('usage: SCRIPT --vmp VMP_BINARY --out WORK_DIR');
  a.vmp = resolve(a.vmp);
  a.out = resolve(a.out);
  rmSync(a.out, { recursive: true, force: true });
  mkdirSync(a.out, { recursive: true });
  return a;
}

// {noisy, rectified, rectifiedGlb, captureDir}: files in `out` (the capture's folder has motion.npz,
// and motion.glb / view.html as `captureFlags` asks).
export function makeMotions(vmp, out, captureFlags = []) {
  const noisy = join(out, 'noisy.npz'), rectified = join(out, 'rectified.npz'), rectifiedGlb = join(out, 'rectified.glb');
  run('/usr/bin/python3', [join(SOURCE, 'vmp', 'reference', 'noisy_motion.py'), WALK, noisy]);
  run(vmp, ['rectify', noisy, '-o', rectified, '--gltf', rectifiedGlb, '-q']);
  const model = join(out, 'tiny-model'), clip = join(out, 'walk.avi'), captureDir = join(out, 'capture');
  run(vmp, ['init-model', '-o', model, '--config', 'tiny']);
  run(vmp, ['render', WALK, '-o', clip, '--seconds', '1.2', '--width', '320', '--height', '240', '-q']);
  run(vmp, ['capture', clip, '-o', captureDir, '--model', model, '-q', ...captureFlags]);
  return { noisy, rectified, rectifiedGlb, captureDir };
}
