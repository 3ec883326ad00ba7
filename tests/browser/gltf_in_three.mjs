// SPDX-License-Identifier: MIT
// The .glb files open in three.js as a three.js user loads them: its own GLTFLoader (three r170, the
// viewer's npm package) in headless Chromium parses each file; the clip's duration and key count, the
// skeleton's bones and their parents, and the skinned mesh's size must be the motion's.
import { writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { pathToFileURL } from 'node:url';
import { Browser } from './chromium_pipe.mjs';
import { SOURCE } from './vmp_outputs.mjs';

// SMPL's kinematic tree by joint name (vmp/motion/smpl_bvh.cpp's names).
const SMPL_PARENT = {
  pelvis: null, left_hip: 'pelvis', right_hip: 'pelvis', spine1: 'pelvis', left_knee: 'left_hip',
  right_knee: 'right_hip', spine2: 'spine1', left_ankle: 'left_knee', right_ankle: 'right_knee',
  spine3: 'spine2', left_foot: 'left_ankle', right_foot: 'right_ankle', neck: 'spine3',
  left_collar: 'spine3', right_collar: 'spine3', head: 'neck', left_shoulder: 'left_collar',
  right_shoulder: 'right_collar', left_elbow: 'left_shoulder', right_elbow: 'right_shoulder',
  left_wrist: 'left_elbow', right_wrist: 'right_elbow', left_hand: 'left_wrist', right_hand: 'right_wrist',
};

const LOADER_PAGE = `<!DOCTYPE html><html><head><meta charset="utf-8"><title>GLTFLoader</title>
<script type="importmap">{"imports": {"three": "${pathToFileURL(join(SOURCE, 'vmp/view/node_modules/three/build/three.module.js')).href}",
  "three/addons/": "${pathToFileURL(join(SOURCE, 'vmp/view/node_modules/three/examples/jsm')).href}/"}}</script>
<script type="module">
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
window.summarise = async (url) => {
  const bytes = await (await fetch(url)).arrayBuffer();
  const gltf = await new GLTFLoader().parseAsync(bytes, '');
  let mesh = null;
  gltf.scene.traverse((o) => { if (o.isSkinnedMesh) mesh = o; });
  const clip = gltf.animations[0];
  return {
    animations: gltf.animations.length,
    duration: clip ? clip.duration : null,
    tracks: clip ? clip.tracks.map((t) => ({ name: t.name, keys: t.times.length })) : [],
    bones: mesh ? mesh.skeleton.bones.map((b) => ({ name: b.name, parent: b.parent && b.parent.isBone ? b.parent.name : null })) : [],
    vertices: mesh ? mesh.geometry.attributes.position.count : 0,
    skinned: !!(mesh && mesh.geometry.attributes.skinIndex && mesh.geometry.attributes.skinWeight),
  };
};
window.ready = true;
</script></head><body></body></html>`;

// files: [{path, frames, fps}]; returns the failed checks.
export async function checkInThree(files, workDir) {
  const page = join(workDir, 'gltf_loader.html');
  writeFileSync(page, LOADER_PAGE);
  const failures = [];
  const check = (ok, what) => { console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`); if (!ok) failures.push(what); };
  // Module scripts and fetch() from file:// need this flag (the files are the test's own).
  const browser = await Browser.launch({ extraArgs: ['--allow-file-access-from-files'] });
  try {
    const tab = await browser.newPage();
    await tab.goto(pathToFileURL(page).href);
    let ready = false;
    for (let i = 0; i < 100 && !ready; ++i) {
      ready = await tab.evaluate('!!window.ready');
      if (!ready) await new Promise((r) => setTimeout(r, 100));
    }
    check(ready, 'three.js GLTFLoader page ready');
    if (!ready) { console.log(tab.messages); return failures; }
    for (const f of files) {
      const s = await tab.evaluate(`window.summarise(${JSON.stringify(pathToFileURL(f.path).href)})`);
      const name = f.path.split('/').slice(-2).join('/');
      const want = (f.frames - 1) / f.fps;
      check(s.animations === 1 && Math.abs(s.duration - want) < 1e-3,
            `${name} in three.js: ${s.animations} clip of ${s.duration.toFixed(3)} s (want ${want.toFixed(3)} s: ${f.frames} frames at ${f.fps} fps)`);
      check(s.tracks.length === 25 && s.tracks.every((t) => t.keys === f.frames),
            `${name} in three.js: ${s.tracks.length} tracks (24 rotations, the root's translation) of ${f.frames} keys each`);
      const parentsRight = s.bones.length === 24 && s.bones.every((b) => b.name in SMPL_PARENT && SMPL_PARENT[b.name] === b.parent);
      check(parentsRight, `${name} in three.js: ${s.bones.length} bones, each under its SMPL parent`);
      check(s.skinned && s.vertices === 6890, `${name} in three.js: a skinned mesh of ${s.vertices} vertices`);
    }
    const bad = tab.messages.filter((m) => m.level === 'error');
    for (const m of tab.messages) console.log(`  console ${m.level}: ${m.text}`);
    check(bad.length === 0, `GLTFLoader page: no console errors (${bad.length})`);
  } finally {
    await browser.close();
  }
  return failures;
}
