// SPDX-License-Identifier: MIT
// Runs a .tflite model with TensorFlow's own TFLite runtime (@tensorflow/tfjs-tflite, its WASM build,
// one thread) in Node, on raw float32 inputs, and prints every output as JSON. This is the original
// runtime vmp's engine is checked against (tests/test_blazepose.cpp regenerates its goldens with it).
//   node run_tflite.js NODE_MODULES MODEL.tflite INPUT.f32 [INPUT.f32 ...]   (each input one [1, ...] tensor)
// tfjs-tflite is written for browsers and web workers; the shim below gives it what it looks for:
// `self` and its location, importScripts (the WASM loader script, run in this context), fetch of
// local files, and no SharedArrayBuffer, so that it picks the single-threaded SIMD build.
'use strict';
const fs = require('fs');
const path = require('path');
const vm = require('vm');

const [modules, modelPath, ...inputs] = process.argv.slice(2);
if (!modules || !modelPath || inputs.length === 0) {
  console.error('usage: node run_tflite.js NODE_MODULES MODEL.tflite INPUT.f32 [INPUT.f32 ...]');
  process.exit(2);
}
const wasmDir = path.join(modules, '@tensorflow/tfjs-tflite/wasm') + '/';

globalThis.self = globalThis;
globalThis.location = { origin: 'file://', href: 'file://' + wasmDir + 'index.html' };
delete globalThis.SharedArrayBuffer;  // the threaded builds need workers: take the one-thread build
globalThis.importScripts = (url) => vm.runInThisContext(fs.readFileSync(url.replace(/^file:\/\//, ''), 'utf8'), { filename: url });
const nodeFetch = globalThis.fetch;
globalThis.fetch = async (url, options) => {
  const file = String(url).replace(/^file:\/\//, '');
  if (fs.existsSync(file)) {
    const bytes = fs.readFileSync(file);
    return new Response(bytes, { status: 200, headers: { 'Content-Type': file.endsWith('.wasm') ? 'application/wasm' : 'application/octet-stream' } });
  }
  return nodeFetch(url, options);
};

const tf = require(path.join(modules, '@tensorflow/tfjs-core'));
require(path.join(modules, '@tensorflow/tfjs-backend-cpu'));
const tflite = require(path.join(modules, '@tensorflow/tfjs-tflite'));

(async () => {
  await tf.setBackend('cpu');
  tflite.setWasmPath(wasmDir);
  const bytes = fs.readFileSync(modelPath);
  const model = await tflite.loadTFLiteModel(bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.length), { numThreads: 1 });
  const shape = model.inputs[0].shape;
  const results = [];
  let ms = 0;
  for (const file of inputs) {
    const raw = fs.readFileSync(file);
    const values = new Float32Array(raw.buffer.slice(raw.byteOffset, raw.byteOffset + raw.length));
    const x = tf.tensor(values, shape, 'float32');
    const t0 = process.hrtime.bigint();
    const y = model.predict(x);
    const outs = {};
    const named = y instanceof tf.Tensor ? { [model.outputs[0].name]: y } : y;
    for (const [name, t] of Object.entries(named)) outs[name] = { shape: t.shape, values: Array.from(t.dataSync()) };
    ms += Number(process.hrtime.bigint() - t0) / 1e6;
    results.push(outs);
    x.dispose();
  }
  process.stdout.write(JSON.stringify({ model: path.basename(modelPath), inputs: model.inputs.map((i) => ({ name: i.name, shape: i.shape })),
                                        outputs: model.outputs.map((o) => ({ name: o.name, shape: o.shape })), ms_per_input: ms / inputs.length, results }));
})().catch((e) => { console.error('run_tflite.js: ' + (e && e.stack || e)); process.exit(1); });
