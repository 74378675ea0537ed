#!/usr/bin/env node
// Plays a glTF animation with three.js (npm `three`: GLTFLoader and
// AnimationMixer, as a web page would) and prints the world position of
// every node at the times asked for, as JSON on stdout.
//
//   node tools/validator/sample_three.mjs [--meshes] [--once] FILE.glb CLIP T1 T2 ...
//
// With --meshes, mesh nodes are reported too (a character's meshes
// parented to its bones), not only bones and groups. With --once the clip
// plays once (LoopOnce, held at its end), so that its duration shows the
// last key rather than the first again.
// The clip (by name) is played with LoopRepeat (unless --once), so a time
// past the clip's duration wraps the way a looping game or web player
// wraps it. Output:
//   {"clip": NAME, "duration": SECONDS, "tracks": N,
//    "samples": [{"time": T, "positions": {"node": [x, y, z], ...}}, ...]}
// Exit status 2 on a usage error, an unreadable file or a missing clip.

import { readFile } from 'node:fs/promises';
import path from 'node:path';
import * as THREE from 'three';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';

// GLTFLoader reads a file's embedded images through the browser's `self.URL`
// and image decoders. Node has neither: `self` stands in for the first, and
// a texture that cannot be decoded is left out (the loader says so and goes
// on), which changes no node's position.
globalThis.self ??= globalThis;

function parse(loader, data, dir) {
  return new Promise((resolve, reject) => loader.parse(data, dir, resolve, reject));
}

async function main(args) {
  const flags = new Set();
  while (args.length > 0 && (args[0] === '--meshes' || args[0] === '--once')) {
    flags.add(args[0]);
    args = args.slice(1);
  }
  const meshes = flags.has('--meshes');
  if (args.length < 3) {
    console.error('usage: node tools/validator/sample_three.mjs [--meshes] [--once] FILE.glb CLIP T...');
    return 2;
  }
  const [file, clipName, ...timeArgs] = args;
  const times = timeArgs.map(Number);
  if (times.some((t) => !Number.isFinite(t))) {
    console.error(`sample_three: times must be numbers, got ${timeArgs.join(' ')}`);
    return 2;
  }
  const full = path.resolve(file);
  const bytes = await readFile(full);
  const data = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
  const gltf = await parse(new GLTFLoader(), data, path.dirname(full) + '/');
  const clip = gltf.animations.find((a) => a.name === clipName);
  if (!clip) {
    console.error(
      `sample_three: no clip ${JSON.stringify(clipName)} (clips: ${gltf.animations.map((a) => a.name).join(', ')})`,
    );
    return 2;
  }
  const scene = gltf.scene;
  const mixer = new THREE.AnimationMixer(scene);
  const action = mixer.clipAction(clip);
  if (flags.has('--once')) {
    action.setLoop(THREE.LoopOnce, 1);
    action.clampWhenFinished = true;
  } else {
    action.setLoop(THREE.LoopRepeat, Infinity);
  }
  action.play();
  const nodes = [];
  scene.traverse((o) => {
    if (o.isBone || o.type === 'Object3D' || o.isObject3D) nodes.push(o);
  });
  const samples = [];
  const v = new THREE.Vector3();
  for (const t of times) {
    mixer.setTime(t);
    scene.updateMatrixWorld(true);
    const positions = {};
    for (const o of nodes) {
      if (!o.name || ((o.isMesh || o.isSkinnedMesh) && !meshes)) continue;
      o.getWorldPosition(v);
      positions[o.name] = [v.x, v.y, v.z];
    }
    samples.push({ time: t, positions });
  }
  console.log(
    JSON.stringify({ clip: clip.name, duration: clip.duration, tracks: clip.tracks.length, samples }),
  );
  return 0;
}

process.exitCode = await main(process.argv.slice(2));
